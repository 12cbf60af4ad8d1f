#pragma once
// A bounded pool of libpqxx connections to one PostgreSQL database, for PostgresRunStore. A
// pqxx::connection serves one thread at a time, so every store call borrows one for its duration.
// Bound: at most `max_idle` idle connections are kept; more are opened on demand while others are
// busy (their number is bounded by the callers: the store's worker and I/O threads). A connection
// that broke (the server restarted, the network failed) is dropped on return, not reused.
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <pqxx/connection>
#include <pqxx/transaction_base>

namespace rollout::server {

class PostgresConnections {
 public:
  // Connects nothing yet; `uri` is a libpq connection URI.
  PostgresConnections(std::string uri, int max_idle);
  ~PostgresConnections();
  PostgresConnections(const PostgresConnections&) = delete;
  PostgresConnections& operator=(const PostgresConnections&) = delete;

  class Lease {
   public:
    Lease(PostgresConnections* pool, std::unique_ptr<pqxx::connection> connection);
    Lease(Lease&&) noexcept;
    ~Lease();
    pqxx::connection& get() { return *connection_; }

   private:
    PostgresConnections* pool_;
    std::unique_ptr<pqxx::connection> connection_;
  };

  // An idle connection, or a new one (throws pqxx::broken_connection if it cannot connect).
  Lease Acquire();

 private:
  void Release(std::unique_ptr<pqxx::connection> connection);

  std::string uri_;
  int max_idle_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<pqxx::connection>> idle_;
};

}  // namespace rollout::server
