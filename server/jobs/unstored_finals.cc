#include "server/jobs/unstored_finals.h"

#include <vector>

#include <spdlog/spdlog.h>

namespace rollout::server {

void UnstoredFinals::Hold(const RunRecord& final_record) {
  std::lock_guard lock(mutex_);
  held_[final_record.id] = final_record;
  while (held_.size() > capacity_) {
    spdlog::error("run {}: final record given up after the store kept refusing it (more than {} "
                  "held); start-up recovery will mark it interrupted",
                  held_.begin()->first, capacity_);
    held_.erase(held_.begin());
  }
}

std::optional<RunRecord> UnstoredFinals::Find(const std::string& id) const {
  std::lock_guard lock(mutex_);
  auto it = held_.find(id);
  if (it == held_.end()) return std::nullopt;
  return it->second;
}

void UnstoredFinals::Overlay(RunPage& page) const {
  std::lock_guard lock(mutex_);
  if (held_.empty()) return;
  for (RunRecord& r : page.runs) {
    auto it = held_.find(r.id);
    if (it == held_.end()) continue;
    const std::int64_t seq = r.seq;
    r = it->second;
    r.seq = seq;
  }
}

std::size_t UnstoredFinals::RetryAll(RunStore& store) {
  std::vector<RunRecord> pending;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, r] : held_) pending.push_back(r);
  }
  // Written without the lock: a store call may take long, and Find must stay quick meanwhile.
  std::vector<std::string> stored;
  for (const RunRecord& r : pending) {
    auto done = store.Update(r);
    if (done.ok()) {
      spdlog::info("run {}: final record stored on retry", r.id);
      stored.push_back(r.id);
    } else if (done.error().kind == ServiceError::Kind::kNotFound) {
      stored.push_back(r.id);  // the row is gone (its file replaced): nothing left to finish
    }
  }
  std::lock_guard lock(mutex_);
  for (const std::string& id : stored) held_.erase(id);
  return held_.size();
}

std::vector<std::string> UnstoredFinals::Ids() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> ids;
  for (const auto& [id, record] : held_) ids.push_back(id);
  return ids;
}

std::size_t UnstoredFinals::size() const {
  std::lock_guard lock(mutex_);
  return held_.size();
}

}  // namespace rollout::server
