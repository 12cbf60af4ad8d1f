#pragma once
// What a WebSocket session streams from and reports client messages to. The session only moves
// bytes; the handlers adapt a run's Subscription and the RunService to this interface.
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace rollout::server::net {

class WsSource {
 public:
  virtual ~WsSource() = default;
  // Thread-safe wake-up, called when messages become available or the source finishes. The
  // session posts to its own strand from it.
  virtual void SetNotify(std::function<void()> notify) = 0;
  // The next outgoing text message, or null if none is available now.
  virtual std::shared_ptr<const std::string> TryPop() = 0;
  // Nothing more will come (after the last message was popped): the session closes.
  virtual bool finished() = 0;
  // The source gave up on a slow consumer (its final message says so).
  virtual bool dropped() = 0;
  // One client text message; the reply (if any) is sent back. `authorized`: the upgrade
  // request carried the bearer token (or none is configured).
  virtual std::optional<std::string> OnClientMessage(const std::string& text, bool authorized) = 0;
  // One client binary message; the reply (if any, JSON text) is sent back.
  virtual std::optional<std::string> OnClientBinaryMessage(const std::string& /*data*/) {
    return R"({"type":"error","message":"client messages must be JSON text"})";
  }
  // The WebSocket subprotocol the handshake selects (Sec-WebSocket-Protocol), or "" for none.
  virtual std::string subprotocol() const { return {}; }
  // Whether a message TryPop gave is sent as a binary frame (otherwise text).
  virtual bool IsBinary(const std::string& /*message*/) const { return false; }
  // The socket is gone; release the subscription.
  virtual void Close() = 0;
};

}  // namespace rollout::server::net
