#include "server/store/postgres_connections.h"

#include <pqxx/pqxx>

#include <utility>

namespace rollout::server {

PostgresConnections::PostgresConnections(std::string uri, int max_idle)
    : uri_(std::move(uri)), max_idle_(max_idle) {}

PostgresConnections::~PostgresConnections() = default;

PostgresConnections::Lease::Lease(PostgresConnections* pool,
                                  std::unique_ptr<pqxx::connection> connection)
    : pool_(pool), connection_(std::move(connection)) {}

PostgresConnections::Lease::Lease(Lease&&) noexcept = default;

PostgresConnections::Lease::~Lease() {
  if (connection_) pool_->Release(std::move(connection_));
}

PostgresConnections::Lease PostgresConnections::Acquire() {
  {
    std::lock_guard lock(mutex_);
    if (!idle_.empty()) {
      auto connection = std::move(idle_.back());
      idle_.pop_back();
      return Lease(this, std::move(connection));
    }
  }
  return Lease(this, std::make_unique<pqxx::connection>(uri_));
}

void PostgresConnections::Release(std::unique_ptr<pqxx::connection> connection) {
  if (!connection->is_open()) return;
  std::lock_guard lock(mutex_);
  if (idle_.size() < static_cast<std::size_t>(max_idle_)) idle_.push_back(std::move(connection));
}

}  // namespace rollout::server
