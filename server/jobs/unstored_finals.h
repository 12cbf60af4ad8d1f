#pragma once
// Final records the store refused (a full disk, an I/O error, the database gone), held until a
// retry stores them. Without it a finished run would read `running` from the store until the
// next start-up marked it interrupted: its users would wait for an end that already happened.
// While a record is held, Get and List answer with it (the run's true final status) and the
// retry writes it as soon as the store accepts; at most `capacity` are held (beyond that the
// oldest is given up: start-up recovery then marks that run interrupted, as before).
//
// Threads: every member may be called from any thread (one mutex).
#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "server/store/run_store.h"

namespace rollout::server {

// Far above what a store outage of minutes produces (a run takes at least a few ms).
inline constexpr std::size_t kMaxUnstoredFinals = 10000;

class UnstoredFinals {
 public:
  explicit UnstoredFinals(std::size_t capacity) : capacity_(capacity) {}

  void Hold(const RunRecord& final_record);
  std::optional<RunRecord> Find(const std::string& id) const;
  // Replaces the page's records that are held by their final version.
  void Overlay(RunPage& page) const;
  // Tries to store every held record once; returns how many are still held.
  std::size_t RetryAll(RunStore& store);
  std::size_t size() const;
  std::vector<std::string> Ids() const;  // the held runs' ids

 private:
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::map<std::string, RunRecord> held_;  // by run id ("r_" + ms: oldest first)
};

}  // namespace rollout::server
