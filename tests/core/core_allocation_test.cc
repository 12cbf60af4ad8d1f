// No heap allocation inside the stepping loop (STYLE.md 7): a whole run of every built-in scenario
// allocates the same number of blocks for two durations that differ only in the number of steps
// and samples (the same events happen in both), so nothing allocates per step, per right-hand
// side or per sample.
//
// Counting: this binary replaces the global operator new (std::vector, std::string,
// make_unique, ...) and is linked with -Wl,--wrap=malloc,calloc,realloc (tests/CMakeLists.txt), so
// the core's own malloc calls (Eigen's dynamic-size storage) pass through here too. Both forward
// to malloc; they count only while a HeapCounter on the calling thread is active, so every other
// test in the binary runs as before (and under ASan the allocations still reach its allocator).
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <map>
#include <new>
#include <string>

#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"

namespace {

thread_local bool heap_counting_active = false;
std::atomic<long> heap_blocks_counted{0};

void CountHeapBlock() {
  if (heap_counting_active) heap_blocks_counted.fetch_add(1, std::memory_order_relaxed);
}

// Counts the blocks allocated on this thread during its lifetime.
class HeapCounter {
 public:
  HeapCounter() : start_(heap_blocks_counted.load()) { heap_counting_active = true; }
  ~HeapCounter() { heap_counting_active = false; }
  HeapCounter(const HeapCounter&) = delete;
  HeapCounter& operator=(const HeapCounter&) = delete;
  long blocks() const { return heap_blocks_counted.load() - start_; }

 private:
  long start_;
};

// Counts samples and events without allocating.
class SampleAndEventCounter final : public rollout::core::Sink {
 public:
  void OnSample(const Eigen::Ref<const Eigen::VectorXd>& /*row*/) override { ++samples; }
  void OnEvent(const rollout::core::Event& /*event*/) override { ++events; }
  long samples = 0, events = 0;
};

struct RunHeapBlocks {
  long blocks = 0, samples = 0, events = 0;
};

// Builds before counting (the factory's LQ design and parameter maps allocate freely) and counts
// one Simulate call: layout, memory, summarizer, events, summary and the run itself.
RunHeapBlocks HeapBlocksOfRun(const std::string& id, double duration) {
  std::map<std::string, rollout::core::ParamValue> overrides;
  overrides["duration"] = duration;
  auto model = rollout::core::BuildScenario(id, overrides);
  REQUIRE(model.ok());
  SampleAndEventCounter sink;
  HeapCounter counter;
  const rollout::core::SimStatus status = rollout::core::Simulate(*model, sink);
  const long blocks = counter.blocks();
  REQUIRE(status.ok());
  return {blocks, sink.samples, sink.events};
}

}  // namespace

extern "C" {
void* __real_malloc(std::size_t size);
void* __real_calloc(std::size_t n, std::size_t size);
void* __real_realloc(void* p, std::size_t size);
void* __wrap_malloc(std::size_t size) {
  CountHeapBlock();
  return __real_malloc(size);
}
void* __wrap_calloc(std::size_t n, std::size_t size) {
  CountHeapBlock();
  return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, std::size_t size) {
  CountHeapBlock();
  return __real_realloc(p, size);
}
}

// __real_malloc: this file's own malloc calls are wrapped too, and one block counts once.
// None of these is inlined: GCC's -Wmismatched-new-delete would see free() meet a pointer from
// operator new (which this file makes malloc's, so the pair matches).
[[gnu::noinline]] void* operator new(std::size_t size) {
  CountHeapBlock();
  if (void* p = __real_malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new[](std::size_t size) { return ::operator new(size); }
[[gnu::noinline]] void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  CountHeapBlock();
  return __real_malloc(size == 0 ? 1 : size);
}
[[gnu::noinline]] void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return ::operator new(size, tag);
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

TEST_CASE("the heap counter sees operator new and the core's malloc calls") {
  HeapCounter counter;
  auto* boxed = new double(1.0);
  Eigen::VectorXd dynamic = Eigen::VectorXd::Zero(64);  // Eigen's storage comes from malloc
  CHECK(counter.blocks() == 2);
  delete boxed;
  CHECK(dynamic.sum() == 0.0);
}

TEST_CASE("a run allocates the same number of heap blocks whatever its number of steps") {
  // Two durations per scenario with the same events: after the unicycle's t_f = 1 s and the
  // arms' t_f = 5 s (terminal hold and t_f_reached in both), and inside the first forward phase
  // of the ball-plate presets (Th = 2.5 s or 5 s: no reversal yet).
  const std::map<std::string, std::pair<double, double>> durations = {
      {"unicycle.straight", {1.2, 3.0}},       {"unicycle.circle_start", {1.2, 3.0}},
      {"unicycle.tbg_shape", {1.2, 3.0}},      {"unicycle.canudas_de_wit", {1.2, 3.0}},
      {"unicycle.disturbance", {1.2, 3.0}},    {"arm3.no_subtask", {6.0, 9.0}},
      {"arm3.joint1_target", {6.0, 9.0}},      {"arm3.manipulability", {6.0, 9.0}},
      {"arm4.polar_circle", {6.0, 9.0}},       {"ball_plate.position", {1.0, 2.4}},
      {"ball_plate.orientation", {1.0, 2.4}},  {"ball_plate.simultaneous", {1.0, 2.4}},
      {"ball_plate.simultaneous_radius_error", {1.0, 2.4}},
      {"ball_plate.simultaneous_perturbed", {1.0, 2.4}},
  };
  for (const auto& scenario : rollout::core::Scenarios()) {
    const std::string& id = scenario.info.id;
    INFO(id);
    const auto it = durations.find(id);
    REQUIRE(it != durations.end());  // a new scenario gets its two durations here
    const RunHeapBlocks short_run = HeapBlocksOfRun(id, it->second.first);
    const RunHeapBlocks long_run = HeapBlocksOfRun(id, it->second.second);
    REQUIRE(long_run.events == short_run.events);  // the premise: only steps and samples differ
    CHECK(long_run.samples > short_run.samples + 50);
    CHECK(long_run.blocks == short_run.blocks);
    // Set-up only: layout, names, memory, summarizer, the integrator's work vectors, the events
    // and the summary (measured 85-216 blocks).
    CHECK(short_run.blocks < 600);
  }
}
