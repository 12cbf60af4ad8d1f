#pragma once
// Declarations of every built-in scenario factory (one per preset), listed by builtin.cc.
#include "rollout/core/scenario.h"

namespace rollout::core {
// -- BALL-PLATE --
// -- ARM --
// -- UNICYCLE --
}  // namespace rollout::core
