#pragma once
// What replicas on one database tell each other (store/run_claims.h has the replicas' rules):
// every write of a run that others may be showing, and the live commands for a run that another
// replica executes. On PostgreSQL they travel by NOTIFY in the writing transaction, so a notice
// arrives after its write is committed and notices come in commit order (postgres_run_notices.h).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "server/store/run_record.h"
#include "server/store/service_result.h"

namespace rollout::server {

struct RunNotice {
  enum class Kind {
    kStored,   // a run was stored (queued)
    kBatch,    // a batch was stored: `samples` rows and `events` events in all now
    kChanged,  // the run's record changed (status `status`)
    kDeleted,  // the run was deleted
    kCommand,  // for replica `to`: apply `command` (RunService's command text) to the run
    kResync,   // (local) the listener reconnected: notices may have been missed
  };
  Kind kind = Kind::kChanged;
  std::string from;    // the replica that wrote
  std::string run_id;
  RunStatus status = RunStatus::kQueued;
  std::string study;   // kStored, kChanged: the run's study ("" none)
  std::int64_t samples = 0;
  std::int64_t events = 0;
  std::string to;
  std::string command;

  static RunNotice Of(Kind kind, std::string from, std::string run_id,
                      RunStatus status = RunStatus::kQueued, std::string study = {}) {
    RunNotice n;
    n.kind = kind;
    n.from = std::move(from);
    n.run_id = std::move(run_id);
    n.status = status;
    n.study = std::move(study);
    return n;
  }
};

// One line of tab-separated fields (ids and replica names hold no tab: they are refused where
// they are made); at most PostgreSQL's 8000-byte payload for the commands the API accepts.
std::string FormatRunNotice(const RunNotice& notice);
// The notice's text without its `events` field: head + the count + tail is FormatRunNotice's
// text. For a writer that learns the count inside the database (one statement per batch,
// PostgresRunStore::AppendSamplesAlone).
struct RunNoticeAroundEvents {
  std::string head, tail;
};
RunNoticeAroundEvents FormatRunNoticeAroundEvents(const RunNotice& notice);
std::optional<RunNotice> ParseRunNotice(std::string_view text);

// Sends a notice outside a store write (the commands).
class RunNoticeSender {
 public:
  virtual ~RunNoticeSender() = default;
  virtual ServiceResult<Done> Send(const RunNotice& notice) = 0;
};

}  // namespace rollout::server
