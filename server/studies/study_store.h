#pragma once
// The seam between the studies and their storage: the studies table and the study columns of
// `runs` (study_id, member_idx, keep_rows), in the run store's own database. Two
// implementations, each beside the run store of its database: SqliteStudyStore
// (sqlite_study_store.h) and PostgresStudyStore (postgres_study_store.h); one contract suite
// (tests/server/study_store_contract_test.cc) runs against both.
//
// Storage only, like the run store's seam (server/store/run_store.h): it names no request or
// wire format. Failures are ServiceErrors: kNotFound for an unknown id, kUnavailable when the
// database cannot be read or written (busy beyond the timeout, disk full, read-only, the server
// gone), kInternal for a damaged database. Every method may be called from any thread.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rollout/core/channels.h"
#include "server/store/run_record.h"
#include "server/store/service_result.h"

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

// The refusal both stores give a filter they cannot serve (today: a limit outside 1..500).
std::optional<ServiceError> RefusedStudyFilter(const StudyFilter& filter);

class StudyStore {
 public:
  virtual ~StudyStore() = default;

  // Stores a new study; fills `study.seq`.
  virtual ServiceResult<Done> Insert(StudyRecord& study) = 0;
  virtual ServiceResult<Done> UpdateStatus(const std::string& id, StudyStatus status,
                                           std::int64_t finished_ms) = 0;
  virtual ServiceResult<StudyRecord> Get(const std::string& id) = 0;
  // kInvalid (naming `limit`) for a limit outside 1..500.
  virtual ServiceResult<StudyPage> List(const StudyFilter& filter) = 0;
  // Studies still queued or running (start-up recovery), oldest first.
  virtual ServiceResult<std::vector<StudyRecord>> Unfinished() = 0;
  // Every run of the study, by member index.
  virtual ServiceResult<std::vector<StudyMemberRun>> Members(const std::string& id) = 0;
  // The study and every member run with its samples and events, in one transaction.
  virtual ServiceResult<Done> Delete(const std::string& id) = 0;
};

}  // namespace rollout::server
