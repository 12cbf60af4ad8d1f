#pragma once
// A small synchronous HTTP/WebSocket client for the server tests (Boost.Beast), every operation
// bounded by a timeout so a broken server fails a test instead of hanging it.
#include <algorithm>
#include <chrono>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

namespace rollout::testing {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

struct HttpResponse {
  unsigned status = 0;
  std::map<std::string, std::string> headers;  // lower-case names
  std::string body;
  nlohmann::json json() const { return nlohmann::json::parse(body); }
  std::string header(const std::string& name) const {
    auto it = headers.find(name);
    return it == headers.end() ? std::string() : it->second;
  }
};

inline std::string ToLower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Runs the io_context until `done` or the timeout; throws on timeout.
template <class Done>
void RunUntil(asio::io_context& ioc, Done done, std::chrono::milliseconds timeout) {
  ioc.restart();
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) throw std::runtime_error("client timeout");
    ioc.run_one_for(std::chrono::milliseconds(20));
    if (ioc.stopped()) ioc.restart();
  }
}

// One keep-alive connection.
class HttpClient {
 public:
  explicit HttpClient(unsigned short port, std::string host = "127.0.0.1")
      : host_(std::move(host)), port_(port), stream_(ioc_) {
    stream_.connect(tcp::endpoint(asio::ip::make_address(host_), port_));
  }

  HttpResponse Request(http::verb method, const std::string& target, const std::string& body = "",
                       const std::map<std::string, std::string>& headers = {},
                       std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    http::request<http::string_body> req{method, target, 11};
    req.set(http::field::host, host_ + ":" + std::to_string(port_));
    for (const auto& [k, v] : headers) req.set(k, v);
    if (!body.empty() || method == http::verb::post) {
      if (headers.count("Content-Type") == 0) req.set(http::field::content_type, "application/json");
      req.body() = body;
      req.prepare_payload();
    }
    return SendRaw(req, timeout);
  }
  HttpResponse Get(const std::string& target) { return Request(http::verb::get, target); }
  HttpResponse Post(const std::string& target, const std::string& body,
                    const std::map<std::string, std::string>& headers = {}) {
    return Request(http::verb::post, target, body, headers);
  }
  HttpResponse Delete(const std::string& target,
                      const std::map<std::string, std::string>& headers = {}) {
    return Request(http::verb::delete_, target, "", headers);
  }

  template <class Req>
  HttpResponse SendRaw(Req& req, std::chrono::milliseconds timeout) {
    bool done = false;
    beast::error_code error;
    http::async_write(stream_, req, [&](beast::error_code ec, std::size_t) {
      error = ec;
      done = true;
    });
    RunUntil(ioc_, [&] { return done; }, timeout);
    if (error) throw std::runtime_error("write: " + error.message());
    return ReadResponse(timeout);
  }

  // Writes raw bytes (for malformed requests), then reads one response.
  HttpResponse SendBytes(const std::string& bytes,
                         std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    beast::error_code ec;
    asio::write(stream_.socket(), asio::buffer(bytes), ec);
    // A server may answer and close before it read everything: that is fine.
    return ReadResponse(timeout);
  }

  HttpResponse ReadResponse(std::chrono::milliseconds timeout) {
    http::response_parser<http::string_body> parser;
    parser.body_limit(1ull << 31);
    bool done = false;
    beast::error_code error;
    http::async_read(stream_, buffer_, parser, [&](beast::error_code ec, std::size_t) {
      error = ec;
      done = true;
    });
    RunUntil(ioc_, [&] { return done; }, timeout);
    if (error) throw std::runtime_error("read: " + error.message());
    HttpResponse out;
    auto& res = parser.get();
    out.status = res.result_int();
    for (const auto& f : res) out.headers[ToLower(std::string(f.name_string()))] = std::string(f.value());
    out.body = std::move(res.body());
    return out;
  }

  // True if the server closed the connection (reads EOF within the timeout).
  bool ServerClosed(std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    char c;
    bool done = false;
    beast::error_code error;
    stream_.socket().async_read_some(asio::buffer(&c, 1), [&](beast::error_code ec, std::size_t) {
      error = ec;
      done = true;
    });
    try {
      RunUntil(ioc_, [&] { return done; }, timeout);
    } catch (const std::exception&) {
      return false;
    }
    return static_cast<bool>(error);
  }

 private:
  std::string host_;
  unsigned short port_;
  asio::io_context ioc_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
};

// A WebSocket client. Connect() returns the upgrade refusal (status) if the server refused.
class WsClient {
 public:
  explicit WsClient(unsigned short port) : port_(port), ws_(ioc_) {}

  // 101 on success, else the HTTP status of the refusal.
  unsigned Connect(const std::string& target, const std::map<std::string, std::string>& headers = {},
                   std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    auto& socket = beast::get_lowest_layer(ws_).socket();
    socket.open(tcp::v4());
    if (small_receive_buffer_) socket.set_option(asio::socket_base::receive_buffer_size(4096));
    socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port_));
    ws_.set_option(websocket::stream_base::decorator([headers](websocket::request_type& req) {
      for (const auto& [k, v] : headers) req.set(k, v);
    }));
    ws_.read_message_max(64ull << 20);
    websocket::response_type res;
    bool done = false;
    beast::error_code error;
    ws_.async_handshake(res, "127.0.0.1:" + std::to_string(port_), target,
                        [&](beast::error_code ec) {
                          error = ec;
                          done = true;
                        });
    RunUntil(ioc_, [&] { return done; }, timeout);
    refusal_body_ = res.body();
    if (error) return res.result_int() ? res.result_int() : 0;
    return 101;
  }

  // The next text message, or nullopt if the socket closed (see close_code()). Throws on
  // timeout.
  std::optional<std::string> Read(std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    std::string text;
    if (TryRead(timeout, text)) return text;
    if (closed_) return std::nullopt;
    throw std::runtime_error("ws read timeout");
  }
  // A message within `timeout` (true), or false on timeout (the read stays pending and the next
  // call continues it) or close (closed() is then true).
  bool TryRead(std::chrono::milliseconds timeout, std::string& out) {
    if (closed_) return false;
    if (!read_pending_) {
      read_pending_ = true;
      read_done_ = false;
      read_buffer_.clear();
      ws_.async_read(read_buffer_, [this](beast::error_code ec, std::size_t) {
        read_error_ = ec;
        read_done_ = true;
      });
    }
    try {
      RunUntil(ioc_, [&] { return read_done_; }, timeout);
    } catch (const std::runtime_error&) {
      return false;
    }
    read_pending_ = false;
    if (read_error_) {
      closed_ = true;
      close_code_ = ws_.reason().code;
      return false;
    }
    out = beast::buffers_to_string(read_buffer_.data());
    return true;
  }
  std::optional<nlohmann::json> ReadJson(std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    auto text = Read(timeout);
    if (!text) return std::nullopt;
    return nlohmann::json::parse(*text);
  }

  void Write(const std::string& text, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    bool done = false;
    beast::error_code error;
    ws_.text(true);
    ws_.async_write(asio::buffer(text), [&](beast::error_code ec, std::size_t) {
      error = ec;
      done = true;
    });
    RunUntil(ioc_, [&] { return done; }, timeout);
    if (error) throw std::runtime_error("ws write: " + error.message());
  }

  // Writes one text message as several frames of at most `fragment_bytes` (RFC 6455 5.4).
  void WriteFragmented(const std::string& text, std::size_t fragment_bytes,
                       std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    ws_.text(true);
    for (std::size_t at = 0; at < text.size(); at += fragment_bytes) {
      const std::size_t n = std::min(fragment_bytes, text.size() - at);
      const bool fin = at + n >= text.size();
      bool done = false;
      beast::error_code error;
      ws_.async_write_some(fin, asio::buffer(text.data() + at, n),
                           [&](beast::error_code ec, std::size_t) {
                             error = ec;
                             done = true;
                           });
      RunUntil(ioc_, [&] { return done; }, timeout);
      if (error) throw std::runtime_error("ws write: " + error.message());
    }
  }

  void Close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

  bool closed() const { return closed_; }
  websocket::close_code close_code() const { return static_cast<websocket::close_code>(close_code_); }
  unsigned raw_close_code() const { return close_code_; }
  const std::string& refusal_body() const { return refusal_body_; }
  // For the stalled-subscriber test (call before Connect): a tiny receive buffer so the
  // server's sends back up fast.
  void UseSmallReceiveBuffer() { small_receive_buffer_ = true; }

 private:
  unsigned short port_;
  asio::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_;
  bool closed_ = false;
  bool small_receive_buffer_ = false;
  bool read_pending_ = false;
  bool read_done_ = false;
  beast::error_code read_error_;
  beast::flat_buffer read_buffer_;
  unsigned close_code_ = 0;
  std::string refusal_body_;
};

}  // namespace rollout::testing
