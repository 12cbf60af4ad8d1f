// The streamed-response primitive (net/chunk_body.h) over real HTTP on 127.0.0.1: the body is
// the concatenation of the source's pieces (chunked for HTTP/1.1, close-delimited for 1.0), a
// failing source truncates the response instead of completing it, HEAD sends headers only and
// the connection stays usable.
#include <catch2/catch.hpp>

#include <thread>

#include "http_client.h"
#include "server/net/chunk_body.h"
#include "server/net/listener.h"

using namespace rollout::testing;
namespace rnet = rollout::server::net;

namespace {

// Pieces "0:<fill>", "1:<fill>", ... of `piece_bytes` each; fails after `fail_after` pieces if
// that is >= 0.
class CountingChunkSource final : public rnet::ChunkSource {
 public:
  CountingChunkSource(int pieces, std::size_t piece_bytes, int fail_after)
      : pieces_(pieces), piece_bytes_(piece_bytes), fail_after_(fail_after) {}
  std::string content_type() const override { return "text/plain"; }
  bool Next(std::string& out) override {
    if (fail_after_ >= 0 && next_ == fail_after_) {
      error_ = "the test source failed";
      return false;
    }
    if (next_ == pieces_) return false;
    out = std::to_string(next_) + ":";
    out.resize(piece_bytes_, static_cast<char>('a' + next_ % 26));
    ++next_;
    // An empty piece in the middle must not end the body (a zero-length chunk would).
    return true;
  }
  std::string error() const override { return error_; }

 private:
  int pieces_;
  std::size_t piece_bytes_;
  int fail_after_;
  int next_ = 0;
  std::string error_;
};

std::string CountingChunkBody(int pieces, std::size_t piece_bytes) {
  std::string all;
  for (int i = 0; i < pieces; ++i) {
    std::string p = std::to_string(i) + ":";
    p.resize(piece_bytes, static_cast<char>('a' + i % 26));
    all += p;
  }
  return all;
}

// An HttpApp with /api/chunks?n=..&fail=.. on a listener of its own io_context thread.
class ChunkServer {
 public:
  ChunkServer() {
    auto app = std::make_shared<rnet::HttpApp>(rnet::AccessPolicy{}, rnet::HttpLimits{},
                                               std::nullopt);
    app->Get("/api/chunks", [](const rnet::RequestContext& ctx) -> rnet::http::message_generator {
      const int n = std::stoi(ctx.target.query.at("n"));
      const int fail = ctx.target.query.count("fail") ? std::stoi(ctx.target.query.at("fail")) : -1;
      return rnet::StreamResponse(ctx.request, rnet::http::status::ok,
                                  std::make_shared<CountingChunkSource>(n, 10'000, fail));
    });
    listener_ = std::make_shared<rnet::Listener>(
        ioc_, rnet::tcp::endpoint(rnet::asio::ip::make_address("127.0.0.1"), 0), app);
    listener_->Start();
    thread_ = std::thread([this] { ioc_.run(); });
  }
  ~ChunkServer() {
    listener_->Stop();
    ioc_.stop();
    thread_.join();
  }
  unsigned short port() const { return listener_->port(); }

 private:
  rnet::asio::io_context ioc_{1};
  std::shared_ptr<rnet::Listener> listener_;
  std::thread thread_;
};

}  // namespace

TEST_CASE("a streamed response is the concatenation of its pieces, chunked", "[http][stream]") {
  ChunkServer server;
  HttpClient client(server.port());
  auto res = client.Get("/api/chunks?n=57");
  REQUIRE(res.status == 200);
  CHECK(res.header("transfer-encoding") == "chunked");
  CHECK(res.header("content-length").empty());
  CHECK(res.header("content-type") == "text/plain");
  CHECK(res.body.size() == 570'000u);
  CHECK(res.body == CountingChunkBody(57, 10'000));
  // Keep-alive: the same connection answers again, an empty body included.
  auto empty = client.Get("/api/chunks?n=0");
  CHECK(empty.status == 200);
  CHECK(empty.body.empty());
}

TEST_CASE("a streamed response whose source fails is truncated, not completed", "[http][stream]") {
  ChunkServer server;
  HttpClient client(server.port());
  // The headers and five pieces went out; then the connection closes without the last chunk,
  // which the client must see as an error (never as a complete body).
  CHECK_THROWS(client.Get("/api/chunks?n=50&fail=5"));
  // The server still answers on a new connection.
  HttpClient again(server.port());
  CHECK(again.Get("/api/chunks?n=2").body == CountingChunkBody(2, 10'000));
}

TEST_CASE("HEAD of a streamed response sends headers only", "[http][stream]") {
  ChunkServer server;
  // Read with a parser told that a HEAD response has no body (RFC 9110, 9.3.2), then read the
  // connection to its end (Connection: close) to count any body bytes sent wrongly.
  asio::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.expires_after(std::chrono::seconds(10));
  stream.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), server.port()));
  http::request<http::empty_body> req{http::verb::head, "/api/chunks?n=3", 11};
  req.set(http::field::host, "127.0.0.1");
  req.set(http::field::connection, "close");
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response_parser<http::empty_body> parser;
  parser.skip(true);
  http::read(stream, buffer, parser);
  CHECK(parser.get().result_int() == 200);
  CHECK(parser.get()[http::field::content_type] == "text/plain");
  std::size_t extra = buffer.size();
  beast::error_code ec;
  char sink[4096];
  for (;;) {
    extra += stream.socket().read_some(asio::buffer(sink), ec);
    if (ec) break;
  }
  CHECK(extra == 0u);
}

TEST_CASE("an HTTP/1.0 client gets a streamed body delimited by the connection's close",
          "[http][stream]") {
  ChunkServer server;
  HttpClient client(server.port());
  auto res = client.SendBytes("GET /api/chunks?n=4 HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n");
  CHECK(res.status == 200);
  CHECK(res.header("transfer-encoding").empty());
  CHECK(res.body == CountingChunkBody(4, 10'000));
}
