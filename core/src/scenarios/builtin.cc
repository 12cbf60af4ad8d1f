// The registry of built-in scenarios, in the order of ROLLOUT_BUILTIN_SCENARIOS
// (builtin_list.h, the one list a new preset is added to).
#include "rollout/core/scenario.h"
#include "rollout/core/scenarios/builtin_list.h"

namespace rollout::core {

const std::vector<Scenario>& Scenarios() {
  static const std::vector<Scenario> all = [] {
    std::vector<Scenario> list;
#define ROLLOUT_LIST_SCENARIO(ns, factory) list.push_back(ns::factory());
    ROLLOUT_BUILTIN_SCENARIOS(ROLLOUT_LIST_SCENARIO)
#undef ROLLOUT_LIST_SCENARIO
    return list;
  }();
  return all;
}

}  // namespace rollout::core
