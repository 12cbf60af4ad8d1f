#pragma once
// The CONNECTION BOUND of limits.h, for HTTP and WebSocket connections together: admission
// (total and per client address), and which idle connections are closed to admit new ones.
// Thread-safe (one mutex; taken once per accept and twice per request).
#include <chrono>
#include <cstddef>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>

#include "server/net/beast.h"
#include "server/net/limits.h"

namespace rollout::server::net {

class ConnectionRegistry;

// One admitted connection's place in the bound, held by its session (the HTTP session, then the
// WebSocket session it may become); destroying it frees the place.
class ConnectionSlot {
 public:
  ~ConnectionSlot();
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;

  // The connection now waits for a request: it may be closed to admit others. `close` is called
  // under the registry's lock from any thread, so it must only post to the session's strand.
  // False if the place was already given away (the connection must close).
  bool MarkIdle(std::function<void()> close);
  // A request is being read or answered: not closed for others.
  void MarkBusy();
  // The idle timeout to arm now: read_timeout, or pressure_idle_timeout under pressure.
  std::chrono::milliseconds IdleTimeout() const;

 private:
  friend class ConnectionRegistry;
  ConnectionSlot(std::shared_ptr<ConnectionRegistry> registry, asio::ip::address address)
      : registry_(std::move(registry)), address_(std::move(address)) {}

  std::shared_ptr<ConnectionRegistry> registry_;
  const asio::ip::address address_;
  // Guarded by the registry's mutex.
  bool released_ = false;
  bool idle_ = false;
  std::list<ConnectionSlot*>::iterator idle_pos_;
  std::chrono::steady_clock::time_point idle_since_;
  std::function<void()> close_;
};

class ConnectionRegistry : public std::enable_shared_from_this<ConnectionRegistry> {
 public:
  explicit ConnectionRegistry(const HttpLimits& limits);

  // A place for a new connection from `address`, or null if it must be refused (the client is
  // at max_connections_per_client, or max_connections are open and none is idle). Under
  // pressure, idle connections idle for pressure_idle_timeout or longer are closed first; at
  // the bound the connection idle longest is closed to make room.
  std::unique_ptr<ConnectionSlot> Admit(asio::ip::address address);

  // Closes the connection idle longest, if any (the process is out of file descriptors).
  void EvictOldestIdle();

  std::size_t open() const;
  std::size_t idle() const;
  std::size_t open_from(const asio::ip::address& address) const;
  // More than 3/4 of max_connections are open.
  bool under_pressure() const;

 private:
  friend class ConnectionSlot;
  bool UnderPressureLocked() const { return 4 * open_ > 3 * max_; }
  void MakeBusyLocked(ConnectionSlot& slot);
  void ReleaseLocked(ConnectionSlot& slot);
  void EvictLocked(ConnectionSlot& slot);

  const std::size_t max_;
  const std::size_t max_per_client_;
  const std::chrono::milliseconds idle_timeout_;
  const std::chrono::milliseconds pressure_idle_timeout_;
  mutable std::mutex mutex_;
  std::size_t open_ = 0;
  std::map<asio::ip::address, std::size_t> per_client_;
  std::list<ConnectionSlot*> idle_;  // oldest first
};

}  // namespace rollout::server::net
