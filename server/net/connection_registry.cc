#include "server/net/connection_registry.h"

#include <algorithm>
#include <utility>

namespace rollout::server::net {
namespace {

// An IPv4 client reaching a dual-stack socket shows as ::ffff:a.b.c.d: the same client.
asio::ip::address Canonical(asio::ip::address address) {
  if (address.is_v6() && address.to_v6().is_v4_mapped()) {
    return asio::ip::make_address_v4(asio::ip::v4_mapped, address.to_v6());
  }
  return address;
}

}  // namespace

ConnectionSlot::~ConnectionSlot() {
  std::lock_guard lock(registry_->mutex_);
  registry_->ReleaseLocked(*this);
}

bool ConnectionSlot::MarkIdle(std::function<void()> close) {
  std::lock_guard lock(registry_->mutex_);
  if (released_) return false;
  registry_->MakeBusyLocked(*this);
  close_ = std::move(close);
  idle_ = true;
  idle_since_ = std::chrono::steady_clock::now();
  idle_pos_ = registry_->idle_.insert(registry_->idle_.end(), this);
  return true;
}

void ConnectionSlot::MarkBusy() {
  std::lock_guard lock(registry_->mutex_);
  registry_->MakeBusyLocked(*this);
}

std::chrono::milliseconds ConnectionSlot::IdleTimeout() const {
  std::lock_guard lock(registry_->mutex_);
  return registry_->UnderPressureLocked() ? registry_->pressure_idle_timeout_
                                          : registry_->idle_timeout_;
}

ConnectionRegistry::ConnectionRegistry(const HttpLimits& limits)
    : max_(limits.max_connections),
      max_per_client_(limits.max_connections_per_client),
      idle_timeout_(limits.read_timeout),
      pressure_idle_timeout_(std::min(limits.pressure_idle_timeout, limits.read_timeout)) {}

std::unique_ptr<ConnectionSlot> ConnectionRegistry::Admit(asio::ip::address address) {
  address = Canonical(std::move(address));
  std::lock_guard lock(mutex_);
  auto client = per_client_.find(address);
  if (client != per_client_.end() && client->second >= max_per_client_) return nullptr;
  if (UnderPressureLocked()) {
    const auto cutoff = std::chrono::steady_clock::now() - pressure_idle_timeout_;
    while (!idle_.empty() && idle_.front()->idle_since_ <= cutoff) EvictLocked(*idle_.front());
  }
  if (open_ >= max_) {
    if (idle_.empty()) return nullptr;
    EvictLocked(*idle_.front());
  }
  ++open_;
  ++per_client_[address];
  return std::unique_ptr<ConnectionSlot>(new ConnectionSlot(shared_from_this(), address));
}

void ConnectionRegistry::EvictOldestIdle() {
  std::lock_guard lock(mutex_);
  if (!idle_.empty()) EvictLocked(*idle_.front());
}

std::size_t ConnectionRegistry::open() const {
  std::lock_guard lock(mutex_);
  return open_;
}

std::size_t ConnectionRegistry::idle() const {
  std::lock_guard lock(mutex_);
  return idle_.size();
}

std::size_t ConnectionRegistry::open_from(const asio::ip::address& address) const {
  std::lock_guard lock(mutex_);
  auto it = per_client_.find(Canonical(address));
  return it == per_client_.end() ? 0 : it->second;
}

bool ConnectionRegistry::under_pressure() const {
  std::lock_guard lock(mutex_);
  return UnderPressureLocked();
}

void ConnectionRegistry::MakeBusyLocked(ConnectionSlot& slot) {
  if (!slot.idle_) return;
  idle_.erase(slot.idle_pos_);
  slot.idle_ = false;
  slot.close_ = nullptr;
}

void ConnectionRegistry::ReleaseLocked(ConnectionSlot& slot) {
  MakeBusyLocked(slot);
  if (slot.released_) return;
  slot.released_ = true;
  --open_;
  auto it = per_client_.find(slot.address_);
  if (it != per_client_.end() && --it->second == 0) per_client_.erase(it);
}

void ConnectionRegistry::EvictLocked(ConnectionSlot& slot) {
  std::function<void()> close = std::move(slot.close_);
  // Its place is free now (the socket closes a moment later on its own strand), so the bound
  // holds exactly for the connections admitted from here on.
  ReleaseLocked(slot);
  if (close) close();
}

}  // namespace rollout::server::net
