// Server-domain benchmarks: the store's ingest of a whole run (target: a 30 s run at 1 kHz in
// < 20 ms), reading it back, and building the WebSocket frames messages.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "server/store/postgres_run_store.h"
#include "server/store/sqlite_run_store.h"
#include "server/stream/stream_messages.h"

namespace {

using namespace rollout::server;

constexpr int kWidth = 16;             // t + 15 channels (a ball-plate run has ~16)
constexpr std::int64_t kRows = 30000;  // 30 s at 1 kHz
constexpr std::int64_t kBatch = 500;   // RunServiceOptions::batch_rows

std::string TempDb(const char* name) {
  std::random_device rd;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("rollout_bench_" + std::to_string(rd()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::vector<double> Rows(std::int64_t n, int width = kWidth) {
  std::vector<double> v(static_cast<size_t>(n * width));
  for (std::int64_t i = 0; i < n; ++i) {
    v[static_cast<size_t>(i * width)] = static_cast<double>(i) * 1e-3;
    for (int c = 1; c < width; ++c) {
      v[static_cast<size_t>(i * width + c)] = std::sin(0.001 * static_cast<double>(i * c));
    }
  }
  return v;
}

RunRecord Run(const std::string& id) {
  RunRecord r;
  r.id = id;
  r.scenario = "bench";
  r.system = "bench";
  r.created_ms = 1;
  return r;
}

// The store of a new file with page size state.range(0) (16384 is the default; 4096 was the
// default before, and is what files created before it keep) and `background` checkpoints (true,
// the default: a store thread checkpoints; false: SQLite's autocheckpoint on the committing
// thread, as before).
std::unique_ptr<SqliteRunStore> OpenWithPageSize(const std::string& path,
                                                 const benchmark::State& state,
                                                 bool background = true) {
  SqliteStoreOptions options;
  options.page_size = static_cast<int>(state.range(0));
  options.background_checkpoints = background;
  return SqliteRunStore::Open(path, options).value();
}

// One whole run: insert, 60 batches of 500 rows (one transaction each), final update.
void IngestOneRun(RunStore& store, const std::vector<double>& all, int width,
                  const std::string& id, const std::string& owner, benchmark::State& state) {
  RunRecord r = Run(id);
  r.owner = owner;
  if (!store.Insert(r).ok()) state.SkipWithError("insert failed");
  for (std::int64_t first = 0; first < kRows; first += kBatch) {
    SampleBatch b;
    b.run_id = r.id;
    b.first_index = first;
    b.width = width;
    b.values.assign(all.begin() + first * width, all.begin() + (first + kBatch) * width);
    b.t = static_cast<double>(first + kBatch - 1) * 1e-3;
    if (auto appended = store.AppendBatch(b); !appended.ok()) {
      state.SkipWithError(appended.error().message.c_str());
      return;
    }
  }
  r.status = RunStatus::kSucceeded;
  if (!store.Update(r).ok()) state.SkipWithError("update failed");
}

void BM_StoreIngest30sAt1kHz(benchmark::State& state) {
  const std::string path = TempDb("ingest.db");
  auto store = OpenWithPageSize(path, state, state.range(1) != 0);
  const std::vector<double> all = Rows(kRows);
  std::int64_t n = 0;
  for (auto _ : state) IngestOneRun(*store, all, kWidth, "r_" + std::to_string(n++), "", state);
  state.counters["rows/s"] =
      benchmark::Counter(static_cast<double>(kRows), benchmark::Counter::kIsIterationInvariantRate);
  store.reset();
  std::filesystem::remove_all(std::filesystem::path(path).parent_path());
}
// Args: page size, background checkpoints. CPU time is the committing (benchmark) thread's,
// i.e. what a simulation worker pays; the process_time variant adds the checkpoint thread.
BENCHMARK(BM_StoreIngest30sAt1kHz)
    ->Args({16384, 1})->Args({16384, 0})->Args({4096, 1})->Args({4096, 0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StoreIngest30sAt1kHz)
    ->Args({16384, 1})->Args({16384, 0})->MeasureProcessCPUTime()->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The same run into PostgreSQL (the database of ROLLOUT_BENCH_PG, a postgresql:// URI, e.g.
// from tests/support/pg_temp.sh). Args: 1 as a replica (an owner: fencing and a notice per
// write) or 0 one server; the row width (16: 3.84 MB per run; 1: the same writes with almost
// no bytes, i.e. their round trips and statements). Real time: the database server's work is in another process.
void BM_PostgresIngest30sAt1kHz(benchmark::State& state) {
  const char* uri = std::getenv("ROLLOUT_BENCH_PG");
  if (uri == nullptr) {
    state.SkipWithError("set ROLLOUT_BENCH_PG to a postgresql:// URI");
    return;
  }
  PostgresStoreOptions options;
  if (state.range(0) != 0) options.owner = "bench";
  auto opened = PostgresRunStore::Open(uri, options);
  if (!opened.ok()) {
    state.SkipWithError(opened.error().message.c_str());
    return;
  }
  auto store = std::move(opened).value();
  const int width = static_cast<int>(state.range(1));
  const std::vector<double> all = Rows(kRows, width);
  const std::string prefix = "r_" + std::to_string(std::random_device{}()) + "_";
  std::int64_t n = 0;
  for (auto _ : state) {
    IngestOneRun(*store, all, width, prefix + std::to_string(n++), options.owner, state);
  }
  state.counters["rows/s"] =
      benchmark::Counter(static_cast<double>(kRows), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PostgresIngest30sAt1kHz)
    ->Args({0, 16})->Args({1, 16})->Args({1, 1})
    ->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_StoreReadAll30sAt1kHz(benchmark::State& state) {
  const std::string path = TempDb("read.db");
  auto store = OpenWithPageSize(path, state);
  IngestOneRun(*store, Rows(kRows), kWidth, "r_read", "", state);
  for (auto _ : state) {
    auto rows = store->ReadSamples("r_read", {});
    benchmark::DoNotOptimize(rows);
  }
  store.reset();
  std::filesystem::remove_all(std::filesystem::path(path).parent_path());
}
BENCHMARK(BM_StoreReadAll30sAt1kHz)->Arg(16384)->Arg(4096)->Unit(benchmark::kMillisecond);

// The text of one live frames message (1/60 s of a 1 kHz run = 17 rows) and one batch message.
void BM_FramesMessage(benchmark::State& state) {
  const auto rows = state.range(0);
  const std::vector<double> v = Rows(rows);
  for (auto _ : state) {
    Message m = MakeFrames(0, kWidth, v.data(), rows);
    benchmark::DoNotOptimize(m);
  }
  state.SetItemsProcessed(state.iterations() * rows);
}
BENCHMARK(BM_FramesMessage)->Arg(17)->Arg(500);

}  // namespace

BENCHMARK_MAIN();
