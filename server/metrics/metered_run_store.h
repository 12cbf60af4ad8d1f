#pragma once
// A RunStore that times the writes of the store it wraps into RunMetrics (GET /metrics:
// rollout_store_write_seconds) and forwards everything else unchanged. RunService wraps its
// store in one, so every write is measured whichever store it is, in one place.
#include <memory>

#include "server/metrics/run_metrics.h"
#include "server/store/run_store.h"

namespace rollout::server {

class MeteredRunStore final : public RunStore {
 public:
  MeteredRunStore(std::shared_ptr<RunStore> store, std::shared_ptr<RunMetrics> metrics)
      : store_(std::move(store)), metrics_(std::move(metrics)) {}

  ServiceResult<Done> Insert(RunRecord& run) override;
  ServiceResult<Done> InsertMany(std::vector<RunRecord>& runs) override;
  ServiceResult<Done> Update(const RunRecord& run) override;
  ServiceResult<Done> Delete(const std::string& id) override;
  ServiceResult<Done> AppendBatch(const SampleBatch& batch) override;
  ServiceResult<Done> Finish(const SampleBatch& last, const RunRecord& final_record) override;

  ServiceResult<RunRecord> Get(const std::string& id) override { return store_->Get(id); }
  ServiceResult<RunPage> List(const RunFilter& filter) override { return store_->List(filter); }
  ServiceResult<SampleRows> ReadSamples(const std::string& id, const SampleRange& range) override {
    return store_->ReadSamples(id, range);
  }
  ServiceResult<std::vector<core::Event>> ReadEvents(const std::string& id, std::int64_t begin,
                                                     std::int64_t end) override {
    return store_->ReadEvents(id, begin, end);
  }
  ServiceResult<std::vector<RunRecord>> Recover(std::int64_t now_ms) override {
    return store_->Recover(now_ms);
  }
  ServiceResult<std::string> IntegrityCheck() override { return store_->IntegrityCheck(); }
  ServiceResult<Done> Ping() override { return store_->Ping(); }
  StoreHealth Health() override { return store_->Health(); }

 private:
  std::shared_ptr<RunStore> store_;
  std::shared_ptr<RunMetrics> metrics_;
};

}  // namespace rollout::server
