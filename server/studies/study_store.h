#pragma once
// The studies table (migration 5 of sqlite_run_store.cc) and the study columns of `runs`
// (study_id, member_idx), on a connection of its own to the run store's file: study writes are
// rare (one per submit and per status change), and WAL lets this connection read while the run
// store's writer writes. Every write is one IMMEDIATE transaction (no lock upgrade, so BUSY only
// waits, up to the busy timeout).
//
// Storage only, like the run store's seam (server/store/run_store.h): it names no request or
// wire format. Failures are ServiceErrors: kNotFound for an unknown id, kUnavailable when the
// database cannot be read or written (busy beyond the timeout, disk full, read-only), kInternal
// for a damaged file.
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rollout/core/channels.h"
#include "server/store/run_record.h"
#include "server/store/service_result.h"

namespace SQLite {
class Database;
}

namespace rollout::server {

// queued -> running -> succeeded (every member succeeded) | failed (at least one did not) |
// cancelled.
enum class StudyStatus { kQueued, kRunning, kSucceeded, kFailed, kCancelled };
const char* ToString(StudyStatus status);  // "queued", "running", ...
std::optional<StudyStatus> ParseStudyStatus(std::string_view text);
bool IsFinished(StudyStatus status);       // succeeded | failed | cancelled

struct StudyRecord {
  std::string id;            // "s_" + 13-digit unix ms + "_" + 6 hex
  std::int64_t seq = 0;      // insertion order; lists are newest first
  std::string scenario;
  std::string label;
  // The study's document as the service wrote it (api::ToJson(StudySpec)): kept as text, read
  // back by the service at recovery. The store does not look inside.
  std::string spec_text;
  StudyStatus status = StudyStatus::kQueued;
  std::int64_t members = 0;
  std::int64_t created_ms = 0;
  std::int64_t finished_ms = 0;  // 0 until finished
};

// One member's run as the runs table holds it.
struct StudyMemberRun {
  std::int64_t member = 0;
  std::string run_id;
  RunStatus status = RunStatus::kQueued;
  std::optional<core::Summary> summary;  // once finished
};

struct StudyFilter {
  std::optional<std::string> scenario;
  std::vector<StudyStatus> statuses;     // any of these (empty: all)
  std::optional<std::string> label;      // exact match
  int limit = 50;                        // 1..500
  std::optional<std::int64_t> before_seq;  // only studies with seq < this (the next page)
};

struct StudyPage {
  std::vector<StudyRecord> studies;             // newest first, at most `limit`
  std::optional<std::int64_t> next_before_seq;  // the next page's before_seq; none: the last
};

class StudyStore {
 public:
  // The file must have been opened (and so migrated) by SqliteRunStore first.
  static ServiceResult<std::unique_ptr<StudyStore>> Open(const std::string& path,
                                                         int busy_timeout_ms = 5000);
  ~StudyStore();

  // Stores a new study; fills `study.seq`.
  ServiceResult<Done> Insert(StudyRecord& study);
  ServiceResult<Done> UpdateStatus(const std::string& id, StudyStatus status,
                                   std::int64_t finished_ms);
  ServiceResult<StudyRecord> Get(const std::string& id);
  ServiceResult<StudyPage> List(const StudyFilter& filter);
  // Studies still queued or running (start-up recovery), oldest first.
  ServiceResult<std::vector<StudyRecord>> Unfinished();
  // Every run of the study, by member index.
  ServiceResult<std::vector<StudyMemberRun>> Members(const std::string& id);
  // The study and every member run with its samples and events, in one transaction.
  ServiceResult<Done> Delete(const std::string& id);

 private:
  StudyStore() = default;
  std::mutex mutex_;
  std::unique_ptr<SQLite::Database> db_;
};

}  // namespace rollout::server
