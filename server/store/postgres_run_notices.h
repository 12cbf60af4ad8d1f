#pragma once
// The replicas' notices (run_notices.h) on PostgreSQL: LISTEN on one connection of its own, on a
// thread of its own, and NOTIFY on the channel `rollout_runs`. The stores send theirs inside the
// writing transaction (PostgresRunStore with an owner); this sends the commands.
//
// A broken connection is opened again every second until it works; then a kResync notice is
// delivered, since NOTIFY does not keep what was sent while nobody listened.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "server/store/db_uri.h"
#include <pqxx/transaction_base>

#include "server/store/postgres_connections.h"
#include "server/store/run_notices.h"

namespace rollout::server {

inline constexpr const char* kRunNoticeChannel = "rollout_runs";

// NOTIFY of one notice in `tx`: delivered to the listeners when it commits, not if it rolls back.
void NotifyRunIn(pqxx::transaction_base& tx, const RunNotice& notice);

class PostgresRunNotices final : public RunNoticeSender {
 public:
  // Connects and listens before returning (notices committed after Open are delivered);
  // `deliver` is called on the listening thread, one notice at a time, in commit order.
  static ServiceResult<std::unique_ptr<PostgresRunNotices>> Open(
      const std::string& uri, std::function<void(const RunNotice&)> deliver);
  ~PostgresRunNotices() override;  // StopListening()
  // Waits for a delivery in progress, then delivers no more. Send still works. Idempotent.
  void StopListening();

  ServiceResult<Done> Send(const RunNotice& notice) override;

 private:
  class Receiver;
  PostgresRunNotices(DbUri uri, std::function<void(const RunNotice&)> deliver);
  void Listen();
  // Connects and LISTENs; false (and the reason logged once) when it cannot.
  bool Connect();

  DbUri uri_;
  std::function<void(const RunNotice&)> deliver_;
  PostgresConnections senders_;
  std::unique_ptr<pqxx::connection> listening_;
  std::unique_ptr<Receiver> receiver_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace rollout::server
