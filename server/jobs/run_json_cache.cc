#include "server/jobs/run_json_cache.h"

#include <algorithm>
#include <utility>

namespace rollout::server {

RunJsonCache::RunJsonCache(std::size_t capacity) : capacity_(std::max<std::size_t>(1, capacity)) {}

RunJsonCache::Body RunJsonCache::Find(const std::string& id) {
  std::lock_guard lock(mutex_);
  auto it = index_.find(id);
  if (it == index_.end()) return nullptr;
  lru_.splice(lru_.begin(), lru_, it->second);
  return it->second->body;
}

std::uint64_t RunJsonCache::generation() {
  std::lock_guard lock(mutex_);
  return generation_;
}

void RunJsonCache::Insert(const std::string& id, Body body, std::uint64_t generation_at_read) {
  if (!body) return;
  std::lock_guard lock(mutex_);
  if (generation_at_read != generation_) return;
  if (auto it = index_.find(id); it != index_.end()) {
    it->second->body = std::move(body);
    lru_.splice(lru_.begin(), lru_, it->second);
    return;
  }
  if (lru_.size() >= capacity_) {
    index_.erase(lru_.back().id);
    lru_.pop_back();
  }
  lru_.push_front(Entry{id, std::move(body)});
  index_[id] = lru_.begin();
}

void RunJsonCache::Invalidate(const std::string& id) {
  std::lock_guard lock(mutex_);
  ++generation_;
  if (auto it = index_.find(id); it != index_.end()) {
    lru_.erase(it->second);
    index_.erase(it);
  }
}

std::size_t RunJsonCache::size() {
  std::lock_guard lock(mutex_);
  return lru_.size();
}

}  // namespace rollout::server
