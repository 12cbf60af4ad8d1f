// The baseline for the server benchmarks: the smallest Boost.Beast HTTP server we can write
// (keep-alive, the same threads and headers as rollout-server), answering fixed bytes per path.
// rollout-server's GET /api/health and GET /api/runs/{id} are measured against it with wrk
// (target: >= 50 % of its requests/s). Usage:
//   minimal_http_server PORT THREADS PATH=FILE [PATH=FILE...]
// e.g. curl -s localhost:8080/api/runs/ID > run.json; minimal_http_server 8081 2 /api/runs/ID=run.json
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

namespace {

std::map<std::string, std::string> g_routes;

class Session : public std::enable_shared_from_this<Session> {
 public:
  explicit Session(tcp::socket socket) : stream_(std::move(socket)) {}
  void Read() {
    request_ = {};
    http::async_read(stream_, buffer_, request_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       if (ec) return;
                       self->Respond();
                     });
  }

 private:
  void Respond() {
    auto it = g_routes.find(std::string(request_.target()));
    response_ = {};
    response_.version(request_.version());
    response_.result(it == g_routes.end() ? http::status::not_found : http::status::ok);
    response_.set(http::field::content_type, "application/json");
    response_.set(http::field::cache_control, "no-store");
    response_.keep_alive(request_.keep_alive());
    response_.body() = it == g_routes.end() ? std::string("{}") : it->second;
    response_.prepare_payload();
    http::async_write(stream_, response_,
                      [self = shared_from_this()](beast::error_code ec, std::size_t) {
                        if (ec || !self->request_.keep_alive()) return;
                        self->Read();
                      });
  }
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  http::response<http::string_body> response_;
};

void Accept(tcp::acceptor& acceptor, asio::io_context& ioc) {
  acceptor.async_accept(asio::make_strand(ioc), [&](beast::error_code ec, tcp::socket socket) {
    if (!ec) {
      socket.set_option(tcp::no_delay(true));
      std::make_shared<Session>(std::move(socket))->Read();
    }
    Accept(acceptor, ioc);
  });
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::cerr << "usage: minimal_http_server PORT THREADS PATH=FILE [PATH=FILE...]\n";
    return 2;
  }
  const auto port = static_cast<unsigned short>(std::stoi(argv[1]));
  const int threads = std::stoi(argv[2]);
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto eq = arg.find('=');
    std::ifstream in(arg.substr(eq + 1), std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    g_routes[arg.substr(0, eq)] = s.str();
  }
  asio::io_context ioc(threads);
  tcp::acceptor acceptor(ioc, tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  Accept(acceptor, ioc);
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back([&] { ioc.run(); });
  ioc.run();
  for (auto& t : pool) t.join();
}
