// Load drivers for rollout-server (in-process, 127.0.0.1, a temporary SQLite file):
//   1. submit -> first frame latency: POST /api/runs, open its stream, time until the first
//      `frames` message (target < 10 ms median);
//   2. WebSocket fan-out: one live run, N subscribers (default 500) on one client thread; the
//      delivered frame-message rate per subscriber (live runs publish at 60 Hz) and the delivery
//      lag spread, and whether any subscriber was dropped.
// Usage: server_load [subscribers=500] [seconds=5] [scenario=ball_plate.position]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "http_client.h"
#include "server/app/server.h"

using namespace rollout::testing;
using Clock = std::chrono::steady_clock;

namespace {

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(p * static_cast<double>(v.size() - 1))];
}

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

void FirstFrameLatency(unsigned short port, const std::string& scenario) {
  HttpClient client(port);
  std::vector<double> to_accept, to_frame;
  for (int i = 0; i < 40; ++i) {
    const auto t0 = Clock::now();
    auto r = client.Post("/api/runs", "{\"scenario\":\"" + scenario + "\",\"duration\":1}");
    const auto t1 = Clock::now();
    if (r.status != 202) {
      std::cerr << "submit failed: " << r.status << " " << r.body << "\n";
      return;
    }
    WsClient ws(port);
    ws.Connect("/api/runs/" + r.json().at("id").get<std::string>() + "/stream");
    while (auto msg = ws.ReadJson(std::chrono::seconds(30))) {
      if (msg->at("type") == "frames") break;
    }
    const auto t2 = Clock::now();
    to_accept.push_back(Ms(t1 - t0));
    to_frame.push_back(Ms(t2 - t0));
    ws.Close();
  }
  std::printf("submit -> 202:          median %.2f ms, p95 %.2f ms\n", Percentile(to_accept, 0.5),
              Percentile(to_accept, 0.95));
  std::printf("submit -> first frame:  median %.2f ms, p95 %.2f ms (target < 10 ms)\n",
              Percentile(to_frame, 0.5), Percentile(to_frame, 0.95));
}

// One async subscriber of the fan-out.
struct Subscriber : std::enable_shared_from_this<Subscriber> {
  explicit Subscriber(asio::io_context& ioc) : ws(ioc) {}
  websocket::stream<beast::tcp_stream> ws;
  beast::flat_buffer buffer;
  long frames = 0;
  long messages = 0;
  bool dropped = false;
  bool closed = false;
  std::vector<double> lags_ms;  // wall time since start - simulated t of the last row
  Clock::time_point start;

  void Read() {
    ws.async_read(buffer, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->closed = true;
        return;
      }
      const std::string text = beast::buffers_to_string(self->buffer.data());
      self->buffer.consume(self->buffer.size());
      ++self->messages;
      if (text.find("\"type\":\"frames\"") != std::string::npos) {
        ++self->frames;
        const auto j = nlohmann::json::parse(text);
        const double t = j.at("rows").back().at(0).get<double>();
        self->lags_ms.push_back(Ms(Clock::now() - self->start) - 1000.0 * t);
      } else if (text.find("\"type\":\"dropped\"") != std::string::npos) {
        self->dropped = true;
      }
      self->Read();
    });
  }
};

void FanOut(unsigned short port, int subscribers, int seconds, const std::string& scenario) {
  HttpClient client(port);
  auto r = client.Post("/api/runs", "{\"scenario\":\"" + scenario +
                                        "\",\"mode\":\"live\",\"speed\":1,\"duration\":" +
                                        std::to_string(seconds + 30) + "}");
  if (r.status != 202) {
    std::cerr << "submit failed: " << r.status << " " << r.body << "\n";
    return;
  }
  const std::string id = r.json().at("id");
  asio::io_context ioc;
  std::vector<std::shared_ptr<Subscriber>> subs;
  for (int i = 0; i < subscribers; ++i) {
    auto s = std::make_shared<Subscriber>(ioc);
    beast::get_lowest_layer(s->ws).connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    s->ws.handshake("127.0.0.1:" + std::to_string(port), "/api/runs/" + id + "/stream");
    subs.push_back(s);
  }
  // Simulated time 0 is (about) when the run started; lags are compared relative to the
  // smallest, so the offset cancels.
  const auto start = Clock::now();
  for (auto& s : subs) {
    s->start = start;
    s->Read();
  }
  std::thread runner([&] { ioc.run_for(std::chrono::seconds(seconds)); });
  runner.join();
  long frames = 0, dropped = 0;
  std::vector<double> rates, lags;
  double min_lag = 1e300;
  for (auto& s : subs) {
    frames += s->frames;
    dropped += s->dropped ? 1 : 0;
    rates.push_back(static_cast<double>(s->frames) / seconds);
    for (double l : s->lags_ms) min_lag = std::min(min_lag, l);
  }
  for (auto& s : subs) {
    for (double l : s->lags_ms) lags.push_back(l - min_lag);
  }
  std::printf("fan-out: %d subscribers x %d s, %ld frames messages (%.0f/s in total)\n",
              subscribers, seconds, frames, static_cast<double>(frames) / seconds);
  std::printf("  per subscriber: median %.1f frames msgs/s, min %.1f (live publish rate 60 Hz)\n",
              Percentile(rates, 0.5), Percentile(rates, 0.0));
  std::printf("  delivery lag spread over subscribers: median %.1f ms, p99 %.1f ms; dropped: %ld\n",
              Percentile(lags, 0.5), Percentile(lags, 0.99), dropped);
  client.Post("/api/runs/" + id + "/cancel", "");
}

}  // namespace

int main(int argc, char** argv) {
  const int subscribers = argc > 1 ? std::stoi(argv[1]) : 500;
  const int seconds = argc > 2 ? std::stoi(argv[2]) : 5;
  const std::string scenario = argc > 3 ? argv[3] : "ball_plate.position";
  const auto dir = std::filesystem::temp_directory_path() /
                   ("rollout_bench_" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(dir);
  rollout::server::app::Config config;
  config.port = 0;
  config.db = (dir / "bench.db").string();
  config.web = (dir / "web").string();
  config.workers = 2;
  config.io_threads = 2;
  config.max_subscribers_per_run = static_cast<std::size_t>(subscribers) + 16;
  {
    auto server = rollout::server::app::Server::Start(config);
    if (!server.ok()) {
      std::cerr << server.error().message << "\n";
      return 1;
    }
    FirstFrameLatency((*server)->port(), scenario);
    FanOut((*server)->port(), subscribers, seconds, scenario);
    (*server)->Stop();
  }
  std::filesystem::remove_all(dir);
}
