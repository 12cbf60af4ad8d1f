#pragma once
// The serialized REST object (DumpRunJson, codec/run_json.h) of runs in a terminal status, so that
// GET /api/runs/{id} of a finished run costs neither a SQLite read nor five JSON parses and a
// dump. A finished run is immutable until it is deleted, so a body stays valid until Invalidate.
// Queued and running runs are never put here (their progress changes with every batch).
//
// BOUND AND OVERFLOW POLICY: at most `capacity` bodies (RunServiceOptions::run_cache_entries,
// default 1024; a run object is ~1-3 KB, so ~3 MB at most). Inserting one more evicts the least
// recently used body; a miss only costs the store read it saves.
//
// Races with a delete: the reader takes generation() BEFORE reading the store and passes it to
// Insert; every Invalidate bumps the generation, so a body built from a read that may predate a
// delete is never inserted after that delete erased the entry.
//
// Threads: every method is thread-safe (one mutex; held for a hash lookup and a list splice).
#include <cstddef>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

namespace rollout::server {

class RunJsonCache {
 public:
  using Body = std::shared_ptr<const std::string>;

  explicit RunJsonCache(std::size_t capacity);

  // The body of run `id`, or null. A hit makes it the most recently used.
  Body Find(const std::string& id);
  // Token to pass to Insert: read it before the store read that builds the body.
  std::uint64_t generation();
  // Stores `body` unless an Invalidate happened since `generation_at_read` (then a no-op).
  void Insert(const std::string& id, Body body, std::uint64_t generation_at_read);
  // The run changed or is gone: forget its body. Call AFTER the store change is committed.
  void Invalidate(const std::string& id);

  std::size_t size();
  std::size_t capacity() const { return capacity_; }

 private:
  struct Entry {
    std::string id;
    Body body;
  };
  const std::size_t capacity_;
  std::mutex mutex_;
  std::uint64_t generation_ = 0;
  std::list<Entry> lru_;  // most recently used first
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
};

}  // namespace rollout::server
