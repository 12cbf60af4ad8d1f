#pragma once
// Replicas on one database (README, "Running on many machines"): any number of identical servers
// share one PostgreSQL store, and this seam is how they share its queue. SQLite has no
// implementation: one server owns a SQLite file (database_lock.h).
//
// THE RULES
// - A replica names itself (its replica id, unique among the running replicas) in the table
//   `replicas` with a LEASE: `lease_until_ms`, which it renews every lease/3 (Renew). A claim's
//   lease is its owner's: every run a replica claimed is held for as long as its lease lasts.
// - A CLAIM makes a replica a queued run's `owner`; only the owner runs it and writes its
//   batches and its end (the store's fencing, PostgresStoreOptions::owner). A replica claims
//   the runs a person submits to it when it stores them (it runs them itself, and their live
//   controls stay in one process), and study members and runs put back in the queue with
//   ClaimNext: the oldest unowned queued run of the mode, person's runs before study members,
//   one per transaction, with FOR UPDATE SKIP LOCKED so that replicas claiming at once never
//   wait for each other or take the same run. Every claim is kept in `run_claims`.
// - A replica whose lease ran out (it died, or was cut off from the database for longer than a
//   lease) is EXPIRED by the next Sweep of any replica that has itself renewed its lease for a
//   whole lease time (after an outage of the database every lease has run out at once, and the
//   replicas renew before any of them sweeps): its live runs that were running are
//   stored `interrupted` (a person was steering them; they cannot resume), its batch runs and
//   study members that were running or claimed go back to the queue unowned with their partial
//   samples and events deleted (they run again from the start, on whichever replica claims them
//   first), its running studies lose their owner (another replica's study service adopts
//   them), and its row is removed. At start-up the runs owned by the replica's own id are
//   treated the same way at once: they belong to its previous life.
// - So a run is never executed by two replicas at once as long as a live replica renews its
//   lease within the lease time; one that fails to (a pause longer than the lease) finds its
//   writes refused once another replica has claimed the run, and its run ends there.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "server/store/run_record.h"
#include "server/store/service_result.h"

namespace rollout::server {

// What a Sweep did.
struct LeaseSweep {
  std::vector<std::string> expired;   // replicas whose lease had run out, now forgotten
  std::vector<RunRecord> interrupted;  // their running live runs, as now stored (interrupted)
  std::int64_t requeued = 0;           // their runs put back in the queue
  std::int64_t orphaned_studies = 0;   // their running studies, now without an owner
};

class RunClaims {
 public:
  virtual ~RunClaims() = default;

  virtual const std::string& replica() const = 0;
  virtual std::int64_t lease_ms() const = 0;

  // Registers this replica, or renews its lease, until now_ms + lease_ms.
  virtual ServiceResult<Done> Renew(std::int64_t now_ms) = 0;
  // Claims the oldest unowned queued run of `mode` (see the rules); nullopt when none is left.
  // The record returned is the stored one, with `owner` this replica.
  virtual ServiceResult<std::optional<RunRecord>> ClaimNext(RunMode mode, std::int64_t now_ms) = 0;
  // Expires the replicas whose lease ran out before now_ms (with `startup`, also this replica's
  // previous life), as the rules say.
  virtual ServiceResult<LeaseSweep> Sweep(std::int64_t now_ms, bool startup) = 0;
  // Runs this replica owns in the store but does not hold (`known`: the ids it does hold),
  // claimed before `claimed_before_ms`, go back to the queue as the sweep hands back an expired
  // replica's: a claim whose commit succeeded while its answer was lost (the connection broke at
  // the commit) is owned by a replica that never ran it. Returns how many.
  virtual ServiceResult<std::int64_t> ReleaseUnknown(const std::vector<std::string>& known,
                                                     std::int64_t claimed_before_ms) = 0;
  // The replicas that have a row (alive, or expired and not yet swept).
  virtual ServiceResult<std::vector<std::string>> Replicas() = 0;
  // Ends a replica's lease now (one known to be dead: the next Sweep takes its runs).
  virtual ServiceResult<Done> Expire(const std::string& replica) = 0;
  // A clean stop: the runs this replica claimed but did not start go back to the queue, its
  // running studies lose their owner, and its row is removed.
  virtual ServiceResult<Done> Leave() = 0;
};

}  // namespace rollout::server
