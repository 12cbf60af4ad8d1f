#pragma once
// RunClaims on the PostgreSQL store's database (run_claims.h has the rules). Its own small pool
// of connections: a claim or a sweep never waits for a sample read.
#include <cstdint>
#include <memory>
#include <string>

#include "server/store/db_uri.h"
#include "server/store/postgres_connections.h"
#include "server/store/run_claims.h"

namespace rollout::server {

class PostgresRunClaims final : public RunClaims {
 public:
  // The database must be migrated already (PostgresRunStore::Open). kInvalid for an empty
  // replica id or a lease outside [100 ms, 1 h].
  static ServiceResult<std::unique_ptr<PostgresRunClaims>> Open(const std::string& uri,
                                                                std::string replica,
                                                                std::int64_t lease_ms);

  const std::string& replica() const override { return replica_; }
  std::int64_t lease_ms() const override { return lease_ms_; }
  ServiceResult<Done> Renew(std::int64_t now_ms) override;
  ServiceResult<std::optional<RunRecord>> ClaimNext(RunMode mode, std::int64_t now_ms) override;
  ServiceResult<LeaseSweep> Sweep(std::int64_t now_ms, bool startup) override;
  ServiceResult<Done> Leave() override;
  ServiceResult<std::int64_t> ReleaseUnknown(const std::vector<std::string>& known,
                                             std::int64_t claimed_before_ms) override;
  ServiceResult<std::vector<std::string>> Replicas() override;
  ServiceResult<Done> Expire(const std::string& replica) override;

 private:
  PostgresRunClaims(DbUri uri, std::string replica, std::int64_t lease_ms);
  template <class F>
  auto Guarded(const std::string& what, F&& f) -> decltype(f());

  DbUri uri_;
  std::string replica_;
  std::int64_t lease_ms_;
  PostgresConnections connections_;
};

}  // namespace rollout::server
