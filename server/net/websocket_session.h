#pragma once
// One WebSocket connection: streams a WsSource's messages to the client and hands client text
// messages to the source. All of it runs on the connection's strand; publishers only wake it.
//
// Flow control: at most one message is being written at a time and the next one is taken from
// the source only when that write completed, so a client that does not read leaves its backlog
// in the source's bounded queue (where the overflow policy drops it), never here. The session's
// own buffers are bounded too: one message in flight, at most ws_max_pending_replies replies,
// the kernel send buffer (ws_send_buffer_bytes, or the OS's autotuning maximum). A write (or the
// closing handshake) that does not complete within ws_write_timeout closes the socket.
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "server/net/beast.h"
#include "server/net/connection_registry.h"
#include "server/net/limits.h"
#include "server/net/ws_source.h"

namespace rollout::server::net {

class WebSocketSession : public std::enable_shared_from_this<WebSocketSession> {
 public:
  // `slot`: the connection's place in the connection bound, held until the socket is gone.
  WebSocketSession(tcp::socket socket, std::shared_ptr<WsSource> source, bool authorized,
                   const HttpLimits& limits, std::unique_ptr<ConnectionSlot> slot);
  ~WebSocketSession();
  // Completes the handshake for the upgrade request already read.
  void Run(Request upgrade);

 private:
  void OnAccept(beast::error_code ec);
  void DoRead();
  void OnRead(beast::error_code ec, std::size_t bytes);
  void Pump();  // write the next reply or source message if idle
  void OnWrite(beast::error_code ec, std::size_t bytes);
  void OnWake();
  void Stop();  // the connection is over: release the source
  void ArmWriteTimer();  // for the write (or close) just started

  websocket::stream<beast::tcp_stream> ws_;
  std::shared_ptr<WsSource> source_;
  const bool authorized_;
  const HttpLimits limits_;
  Request upgrade_;  // kept alive for the handshake
  beast::flat_buffer read_buffer_;
  std::deque<std::string> replies_;  // BOUND: limits_.ws_max_pending_replies (then reads pause)
  std::shared_ptr<const std::string> in_flight_;
  asio::steady_timer drop_timer_;
  asio::steady_timer write_timer_;
  std::uint64_t writes_started_ = 0;  // which write the write timer is for
  std::unique_ptr<ConnectionSlot> slot_;
  bool accepted_ = false;
  bool writing_ = false;
  bool read_paused_ = false;
  bool closing_ = false;
  bool stopped_ = false;
};

}  // namespace rollout::server::net
