#pragma once
// What GET /metrics reports of the runs (handlers/metrics_handlers.cc): counters since start-up
// and the store's write latencies. Every method is thread-safe and lock-free on the recording
// side (atomics), so the workers and the store pay a few atomic adds per event.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "server/store/run_record.h"

namespace rollout::server {

// A latency histogram with fixed bucket bounds (Prometheus' cumulative `le` buckets are formed
// when it is read).
class LatencyHistogram {
 public:
  // Upper bounds [s] of the buckets: 50 us .. 2.5 s, about 2.5x apart, then +Inf.
  static constexpr std::array<double, 12> kBounds = {0.00005, 0.0001, 0.00025, 0.0005, 0.001,
                                                     0.0025,  0.005,  0.01,    0.025,  0.1,
                                                     0.5,     2.5};
  void Record(double seconds);

  struct Snapshot {
    std::array<std::uint64_t, kBounds.size() + 1> counts{};  // per bucket, not cumulative; last: +Inf
    std::uint64_t count = 0;
    double sum_s = 0.0;
  };
  Snapshot Read() const;

 private:
  std::array<std::atomic<std::uint64_t>, kBounds.size() + 1> counts_{};
  std::atomic<std::uint64_t> sum_ns_{0};
};

// The store writes whose latency is measured (store/run_store.h).
enum class StoreWrite { kInsert, kUpdate, kAppendBatch, kFinish, kDelete };
inline constexpr std::array<StoreWrite, 5> kStoreWrites = {
    StoreWrite::kInsert, StoreWrite::kUpdate, StoreWrite::kAppendBatch, StoreWrite::kFinish,
    StoreWrite::kDelete};
// "insert", "update", "append_batch", "finish", "delete"
const char* ToString(StoreWrite write);

// The statuses a run ends in (RunFinished counts them).
inline constexpr std::array<RunStatus, 4> kFinalStatuses = {
    RunStatus::kSucceeded, RunStatus::kFailed, RunStatus::kCancelled, RunStatus::kInterrupted};

class RunMetrics {
 public:
  // A run's final record was stored: its status and the simulated time it reached [s].
  void RunFinished(RunStatus status, double simulated_s);
  // A worker took a queued run to execute it.
  void RunClaimed() { claims_.fetch_add(1, std::memory_order_relaxed); }
  void StoreWriteDone(StoreWrite write, double seconds, bool ok);
  // Replicas (store/run_claims.h): this server's sweep expired n replicas' leases.
  void LeasesExpired(std::uint64_t n) { lease_expiries_.fetch_add(n, std::memory_order_relaxed); }

  std::uint64_t finished(RunStatus status) const;
  std::uint64_t claims() const { return claims_.load(std::memory_order_relaxed); }
  std::uint64_t lease_expiries() const { return lease_expiries_.load(std::memory_order_relaxed); }
  double simulated_seconds() const;
  LatencyHistogram::Snapshot store_latency(StoreWrite write) const;
  std::uint64_t store_failures(StoreWrite write) const;

 private:
  static std::size_t Index(RunStatus status);
  std::array<std::atomic<std::uint64_t>, kFinalStatuses.size()> finished_{};
  std::atomic<std::uint64_t> claims_{0};
  std::atomic<std::uint64_t> lease_expiries_{0};
  std::atomic<std::uint64_t> simulated_ns_{0};
  std::array<LatencyHistogram, kStoreWrites.size()> store_latency_;
  std::array<std::atomic<std::uint64_t>, kStoreWrites.size()> store_failures_{};
};

}  // namespace rollout::server
