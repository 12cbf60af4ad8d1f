// Load drivers for rollout-server (in-process, 127.0.0.1, a temporary SQLite file):
//   1. submit -> first frame latency: POST /api/runs, open its stream, time until the first
//      `frames` message (target < 10 ms), split into submit -> 202, 202 -> stream open (101),
//      open -> first frames; for a short run (1 s: its whole output is one batch) and a long one
//      (20 s: many batches), each submitted once the previous one ended;
//   2. WebSocket fan-out: one live run, N subscribers (default 500) spread over C client threads
//      (default 2), each with its own io_context; after a 1 s warm-up, the delivered frame-message
//      rate per subscriber (live runs publish at 60 Hz) and the delivery lag spread; rows lost
//      (gaps in first_index), drops, the CPU of the client threads and of the rest of the process
//      (the server), and whether the simulation kept real time (simulated s per wall s at
//      speed 1).
// The client reads only what it measures from each message (type, first_index, row count, last
// t) instead of parsing the whole JSON, so that it costs less than the server it measures.
// Usage: server_load [subscribers=500] [seconds=5] [scenario=ball_plate.position] [threads=2]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>
#include <string>
#include <string_view>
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

double ProcessCpuS() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double ThreadCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void FirstFrameLatency(unsigned short port, const std::string& scenario, double duration,
                       int runs) {
  HttpClient client(port);
  std::vector<double> to_accept, to_open, to_frame;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = Clock::now();
    auto r = client.Post("/api/runs", "{\"scenario\":\"" + scenario + "\",\"duration\":" +
                                          std::to_string(duration) + "}");
    const auto t1 = Clock::now();
    if (r.status != 202) {
      std::cerr << "submit failed: " << r.status << " " << r.body << "\n";
      return;
    }
    WsClient ws(port);
    ws.Connect("/api/runs/" + r.json().at("id").get<std::string>() + "/stream");
    const auto t2 = Clock::now();
    while (auto msg = ws.Read(std::chrono::seconds(30))) {
      if (msg->find("\"type\":\"frames\"") != std::string::npos) break;
    }
    const auto t3 = Clock::now();
    to_accept.push_back(Ms(t1 - t0));
    to_open.push_back(Ms(t2 - t0));
    to_frame.push_back(Ms(t3 - t0));
    // Read to the end, so that the next run is submitted to an idle service (this measures
    // latency, not the queueing of overlapping runs behind the two workers).
    while (ws.Read(std::chrono::seconds(30))) {
    }
    ws.Close();
  }
  std::printf("%s, duration %.0f s, %d runs (cumulative times from the POST):\n",
              scenario.c_str(), duration, runs);
  std::printf("  submit -> 202:          median %.2f ms, p95 %.2f ms\n",
              Percentile(to_accept, 0.5), Percentile(to_accept, 0.95));
  std::printf("  submit -> stream open:  median %.2f ms, p95 %.2f ms\n", Percentile(to_open, 0.5),
              Percentile(to_open, 0.95));
  std::printf("  submit -> first frame:  median %.2f ms, p95 %.2f ms (target < 10 ms)\n",
              Percentile(to_frame, 0.5), Percentile(to_frame, 0.95));
}

// The number after `key` in `text` (0 if absent).
double NumberAfter(std::string_view text, std::string_view key) {
  const size_t at = text.find(key);
  if (at == std::string_view::npos) return 0;
  return std::strtod(text.data() + at + key.size(), nullptr);
}

// One async subscriber of the fan-out.
struct Subscriber : std::enable_shared_from_this<Subscriber> {
  explicit Subscriber(asio::io_context& ioc) : ws(ioc) {}
  websocket::stream<beast::tcp_stream> ws;
  beast::flat_buffer buffer;
  long frames = 0;
  long rows = 0;
  long gaps = 0;               // frames messages whose first_index is not the next row
  long long next_index = -1;   // expected first_index (-1: none seen yet)
  bool dropped = false;
  long live_frames = 0;          // frames messages after the warm-up (see FanOut)
  std::vector<double> lags_ms;  // after the warm-up: wall time since start - t of the last row
  Clock::time_point start;
  Clock::time_point warm;       // start + 1 s

  void Read() {
    ws.async_read(buffer, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return;
      const auto data = self->buffer.cdata();
      self->OnMessage(std::string_view(static_cast<const char*>(data.data()), data.size()));
      self->buffer.consume(self->buffer.size());
      self->Read();
    });
  }

  void OnMessage(std::string_view text) {
    if (text.find("\"type\":\"frames\"") != std::string_view::npos) {
      ++frames;
      const auto first = static_cast<long long>(NumberAfter(text, "\"first_index\":"));
      const size_t rows_at = text.find("\"rows\":[");
      // Every row is one '[' after "rows":[ (numbers never contain one).
      const long n = static_cast<long>(std::count(text.begin() + static_cast<long>(rows_at) + 8,
                                                  text.end(), '['));
      if (next_index >= 0 && first != next_index) ++gaps;
      next_index = first + n;
      rows += n;
      const Clock::time_point now = Clock::now();
      if (now < warm) return;
      ++live_frames;
      const size_t last_row = text.rfind('[');
      const double t = std::strtod(text.data() + last_row + 1, nullptr);
      lags_ms.push_back(Ms(now - start) - 1000.0 * t);
    } else if (text.find("\"type\":\"dropped\"") != std::string_view::npos) {
      dropped = true;
    }
  }
};

void FanOut(unsigned short port, int subscribers, int seconds, const std::string& scenario,
            int threads) {
  HttpClient client(port);
  auto r = client.Post("/api/runs", "{\"scenario\":\"" + scenario +
                                        "\",\"mode\":\"live\",\"speed\":1,\"duration\":" +
                                        std::to_string(seconds + 60) + "}");
  if (r.status != 202) {
    std::cerr << "submit failed: " << r.status << " " << r.body << "\n";
    return;
  }
  const std::string id = r.json().at("id");
  std::vector<std::unique_ptr<asio::io_context>> iocs;
  for (int i = 0; i < threads; ++i) iocs.push_back(std::make_unique<asio::io_context>());
  std::vector<std::shared_ptr<Subscriber>> subs;
  for (int i = 0; i < subscribers; ++i) {
    auto s = std::make_shared<Subscriber>(*iocs[static_cast<size_t>(i % threads)]);
    beast::get_lowest_layer(s->ws).connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    s->ws.handshake("127.0.0.1:" + std::to_string(port), "/api/runs/" + id + "/stream");
    subs.push_back(s);
  }
  auto sim_t = [&] { return client.Get("/api/runs/" + id).json().at("t").get<double>(); };
  // Simulated time 0 is (about) when the run started; lags are compared relative to the
  // smallest, so the offset cancels.
  const auto start = Clock::now();
  const double t_begin = sim_t();
  const double cpu_begin = ProcessCpuS();
  // The first second is a warm-up, left out of the rates and lags: the subscribers that
  // connected first receive their history (rows simulated before they joined, in messages of up
  // to 1000 rows) and whatever queued while the others were connecting.
  for (auto& s : subs) {
    s->start = start;
    s->warm = start + std::chrono::seconds(1);
    s->Read();
  }
  std::vector<double> client_cpu(static_cast<size_t>(threads), 0.0);
  std::vector<std::thread> runners;
  for (int i = 0; i < threads; ++i) {
    runners.emplace_back([&, i] {
      const double c0 = ThreadCpuS();
      iocs[static_cast<size_t>(i)]->run_for(std::chrono::seconds(seconds));
      client_cpu[static_cast<size_t>(i)] = ThreadCpuS() - c0;
    });
  }
  for (auto& t : runners) t.join();
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  const double cpu_s = ProcessCpuS() - cpu_begin;
  const double t_end = sim_t();

  long frames = 0, dropped = 0, rows = 0, gaps = 0;
  std::vector<double> rates, lags;
  double min_lag = 1e300;
  for (auto& s : subs) {
    frames += s->frames;
    rows += s->rows;
    gaps += s->gaps;
    dropped += s->dropped ? 1 : 0;
    rates.push_back(static_cast<double>(s->live_frames) / (seconds - 1));
    for (double l : s->lags_ms) min_lag = std::min(min_lag, l);
  }
  for (auto& s : subs) {
    for (double l : s->lags_ms) lags.push_back(l - min_lag);
  }
  double client_cpu_s = 0;
  for (double c : client_cpu) client_cpu_s += c;
  std::printf("fan-out: %s live at speed 1, %d subscribers on %d client thread(s) x %d s\n",
              scenario.c_str(), subscribers, threads, seconds);
  std::printf("  %ld frames messages (%.0f/s in total), %ld rows, %ld gaps, %ld dropped\n", frames,
              static_cast<double>(frames) / seconds, rows, gaps, dropped);
  std::printf("  after 1 s of warm-up, per subscriber: median %.1f frames msgs/s, min %.1f "
              "(live publish rate 60 Hz)\n",
              Percentile(rates, 0.5), Percentile(rates, 0.0));
  std::printf("  delivery lag spread over subscribers: median %.1f ms, p99 %.1f ms\n",
              Percentile(lags, 0.5), Percentile(lags, 0.99));
  std::printf("  simulation: %.3f simulated s per wall s (1.000 = never stalled)\n",
              (t_end - t_begin) / wall_s);
  std::printf("  CPU: client threads %.2f s/s, rest of the process (server) %.2f s/s\n",
              client_cpu_s / wall_s, (cpu_s - client_cpu_s) / wall_s);
  client.Post("/api/runs/" + id + "/cancel", "");
}

}  // namespace

int main(int argc, char** argv) {
  const int subscribers = argc > 1 ? std::stoi(argv[1]) : 500;
  const int seconds = std::max(2, argc > 2 ? std::stoi(argv[2]) : 5);
  const std::string scenario = argc > 3 ? argv[3] : "ball_plate.position";
  const int threads = std::max(1, argc > 4 ? std::stoi(argv[4]) : 2);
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
    FirstFrameLatency((*server)->port(), scenario, 1, 40);
    FirstFrameLatency((*server)->port(), scenario, 20, 20);
    if (subscribers > 0) FanOut((*server)->port(), subscribers, seconds, scenario, threads);
    (*server)->Stop();
  }
  std::filesystem::remove_all(dir);
}
