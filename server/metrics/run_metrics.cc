#include "server/metrics/run_metrics.h"

#include <cmath>

namespace rollout::server {
namespace {

// Durations are summed in integer nanoseconds: an atomic double add would need a CAS loop, and
// 2^64 ns is 584 years.
std::uint64_t ToNs(double seconds) {
  if (!(seconds > 0.0)) return 0;
  return static_cast<std::uint64_t>(std::llround(seconds * 1e9));
}

}  // namespace

void LatencyHistogram::Record(double seconds) {
  std::size_t bucket = 0;
  while (bucket < kBounds.size() && seconds > kBounds[bucket]) ++bucket;
  counts_[bucket].fetch_add(1, std::memory_order_relaxed);
  sum_ns_.fetch_add(ToNs(seconds), std::memory_order_relaxed);
}

LatencyHistogram::Snapshot LatencyHistogram::Read() const {
  Snapshot s;
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    s.counts[i] = counts_[i].load(std::memory_order_relaxed);
    s.count += s.counts[i];
  }
  s.sum_s = static_cast<double>(sum_ns_.load(std::memory_order_relaxed)) * 1e-9;
  return s;
}

const char* ToString(StoreWrite write) {
  switch (write) {
    case StoreWrite::kInsert: return "insert";
    case StoreWrite::kUpdate: return "update";
    case StoreWrite::kAppendBatch: return "append_batch";
    case StoreWrite::kFinish: return "finish";
    case StoreWrite::kDelete: return "delete";
  }
  return "update";
}

std::size_t RunMetrics::Index(RunStatus status) {
  for (std::size_t i = 0; i < kFinalStatuses.size(); ++i) {
    if (kFinalStatuses[i] == status) return i;
  }
  return kFinalStatuses.size() - 1;  // not a final status: counted as interrupted
}

void RunMetrics::RunFinished(RunStatus status, double simulated_s) {
  finished_[Index(status)].fetch_add(1, std::memory_order_relaxed);
  simulated_ns_.fetch_add(ToNs(simulated_s), std::memory_order_relaxed);
}

void RunMetrics::StoreWriteDone(StoreWrite write, double seconds, bool ok) {
  const auto i = static_cast<std::size_t>(write);
  store_latency_[i].Record(seconds);
  if (!ok) store_failures_[i].fetch_add(1, std::memory_order_relaxed);
}

std::uint64_t RunMetrics::finished(RunStatus status) const {
  return finished_[Index(status)].load(std::memory_order_relaxed);
}

double RunMetrics::simulated_seconds() const {
  return static_cast<double>(simulated_ns_.load(std::memory_order_relaxed)) * 1e-9;
}

LatencyHistogram::Snapshot RunMetrics::store_latency(StoreWrite write) const {
  return store_latency_[static_cast<std::size_t>(write)].Read();
}

std::uint64_t RunMetrics::store_failures(StoreWrite write) const {
  return store_failures_[static_cast<std::size_t>(write)].load(std::memory_order_relaxed);
}

}  // namespace rollout::server
