#include "server/metrics/metered_run_store.h"

#include <chrono>

namespace rollout::server {
namespace {

template <class F>
auto Timed(RunMetrics& metrics, StoreWrite write, F&& f) -> decltype(f()) {
  const auto start = std::chrono::steady_clock::now();
  auto result = f();
  const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
  // A refusal (unknown id, duplicate, bad argument) is an answer; a failure is the store's.
  const bool failed = !result.ok() && (result.error().kind == ServiceError::Kind::kUnavailable ||
                                       result.error().kind == ServiceError::Kind::kInternal);
  metrics.StoreWriteDone(write, took.count(), !failed);
  return result;
}

}  // namespace

ServiceResult<Done> MeteredRunStore::Insert(RunRecord& run) {
  return Timed(*metrics_, StoreWrite::kInsert, [&] { return store_->Insert(run); });
}

// One write of many runs: timed as one insert.
ServiceResult<Done> MeteredRunStore::InsertMany(std::vector<RunRecord>& runs) {
  return Timed(*metrics_, StoreWrite::kInsert, [&] { return store_->InsertMany(runs); });
}

ServiceResult<Done> MeteredRunStore::Update(const RunRecord& run) {
  return Timed(*metrics_, StoreWrite::kUpdate, [&] { return store_->Update(run); });
}

ServiceResult<Done> MeteredRunStore::Delete(const std::string& id) {
  return Timed(*metrics_, StoreWrite::kDelete, [&] { return store_->Delete(id); });
}

ServiceResult<Done> MeteredRunStore::AppendBatch(const SampleBatch& batch) {
  return Timed(*metrics_, StoreWrite::kAppendBatch, [&] { return store_->AppendBatch(batch); });
}

ServiceResult<Done> MeteredRunStore::Finish(const SampleBatch& last, const RunRecord& final_record) {
  return Timed(*metrics_, StoreWrite::kFinish, [&] { return store_->Finish(last, final_record); });
}

}  // namespace rollout::server
