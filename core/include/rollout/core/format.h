#pragma once
// Number formatting for status messages (std::to_chars: no streams in the core).
#include <string>

namespace rollout::core {

// Shortest round-trip text of v with at most `digits` significant digits ("0.05", "1e-06").
std::string FormatNumber(double v, int digits = 10);

}  // namespace rollout::core
