#pragma once
// Bounds of the HTTP/WebSocket layer (STYLE.md 10): each with its overflow policy.
#include <chrono>
#include <cstddef>
#include <cstdint>

namespace rollout::server::net {

struct HttpLimits {
  // Request body: more -> 413 and the connection is closed.
  std::uint64_t max_body_bytes = 1 << 20;
  // Request line + headers: more -> 431 and the connection is closed.
  std::uint32_t max_header_bytes = 16 * 1024;
  // Time to receive one whole request (also the keep-alive idle time): then the connection is
  // closed.
  std::chrono::milliseconds read_timeout{30'000};
  std::chrono::milliseconds write_timeout{30'000};
  // PIPELINING BOUND: one request is handled at a time per connection; the next request is read
  // only after the response was written. Pipelined bytes wait in the read buffer, which is
  // bounded by header + body limit (beyond: the connection is closed).
  // CONNECTION BOUND: open connections, HTTP and WebSocket together. Policy at the bound: the
  // connection idle longest (an HTTP keep-alive connection waiting for its next request) is
  // closed to admit the new one; if none is idle, the new connection is closed at once.
  // Under pressure (more than 3/4 of the bound open) idle connections get
  // pressure_idle_timeout instead of read_timeout, and those idle longer are closed as new
  // clients arrive, so idle clients cannot lock out new ones.
  std::size_t max_connections = 4096;
  std::chrono::milliseconds pressure_idle_timeout{1'000};
  // Per client address (IPv4-mapped IPv6 counts as IPv4): more are closed at once, so one
  // client cannot take all of max_connections. Every loopback client shares 127.0.0.1.
  std::size_t max_connections_per_client = 1024;
  // WebSocket: a client message larger than this closes the socket with 1009 (message too big).
  std::size_t ws_max_message_bytes = 64 * 1024;
  // WebSocket: no data from the peer for this long (pings are sent at half of it) -> closed.
  std::chrono::milliseconds ws_idle_timeout{60'000};
  // WebSocket: replies to client commands waiting to be sent; at the bound the session stops
  // reading client messages until one is written.
  std::size_t ws_max_pending_replies = 16;
  // WebSocket: the kernel send buffer of each socket (0: the OS default, which autotunes up to
  // megabytes). Small values make a client that stops reading back up into its bounded
  // subscriber queue sooner, so it is dropped sooner and holds less kernel memory.
  int ws_send_buffer_bytes = 0;
  // A dropped (too slow) subscriber whose socket does not take its last message within this
  // time is disconnected.
  std::chrono::milliseconds ws_drop_grace{1'000};
  // WebSocket: one message (or the closing handshake) not taken by the client within this time
  // closes the socket. The idle timeout alone cannot catch a client that sends but never
  // reads: its frames keep the connection "active" while the server's writes wait forever.
  std::chrono::milliseconds ws_write_timeout{30'000};
};

}  // namespace rollout::server::net
