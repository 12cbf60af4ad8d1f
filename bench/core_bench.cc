// Times every built-in scenario end to end at its default parameters (no file output: the samples
// go to a NullSink). One benchmark per registry entry, so a new scenario is timed with no edit.
//   build/release/bench/rollout_bench --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"

namespace {

void RunScenario(benchmark::State& state, const rollout::core::Scenario* scenario) {
  auto model = rollout::core::BuildScenario(scenario->info.id, {});
  if (!model.ok()) {
    state.SkipWithError(model.status().message().c_str());
    return;
  }
  for (auto _ : state) {
    rollout::core::NullSink sink;
    const auto status = rollout::core::Simulate(*model, sink);
    benchmark::DoNotOptimize(status.t);
    if (!status.ok()) {
      state.SkipWithError(status.message.c_str());
      break;
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  for (const auto& s : rollout::core::Scenarios()) {
    benchmark::RegisterBenchmark(s.info.id.c_str(), RunScenario, &s)->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
