// Runs one built-in scenario a fixed number of times at its default parameters (samples go to a
// NullSink) and prints the CPU time per run. Made for instruction counting, where Google
// Benchmark's adaptive iteration count gets in the way:
//   valgrind --tool=callgrind build/release/bench/rollout_core_profile unicycle.straight 20
// The first run (set-up, first-touch of the code) is not timed; under callgrind, compare two run
// counts to separate the per-run instructions from the fixed start-up.
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"

namespace {

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SCENARIO [RUNS]\n", argv[0]);
    return 2;
  }
  const int runs = argc > 2 ? std::atoi(argv[2]) : 100;
  auto model = rollout::core::BuildScenario(argv[1], {});
  if (!model.ok()) {
    std::fprintf(stderr, "%s\n", model.status().message().c_str());
    return 2;
  }
  rollout::core::NullSink warm_sink;
  rollout::core::Simulate(*model, warm_sink);
  const double start = CpuSeconds();
  double end_t = 0.0;
  for (int i = 0; i < runs; ++i) {
    rollout::core::NullSink sink;
    end_t += rollout::core::Simulate(*model, sink).t;
  }
  const double per_run = (CpuSeconds() - start) / (runs > 0 ? runs : 1);
  std::printf("%s: %d runs, %.3f us CPU per run (end_t sum %.6g)\n", argv[1], runs, 1e6 * per_run,
              end_t);
  return 0;
}
