// GET /metrics on the real server at 127.0.0.1 with a real SQLite file: the Prometheus text
// format line by line (every family has one HELP and one TYPE line before its samples, every
// sample line parses), and the values against what the test did: runs by final status, claims,
// the simulated seconds equal to the runs' own end times, the store write histograms consistent
// (cumulative buckets, +Inf = count, one insert per run), busy workers and open streams while a
// live run is watched.
#include <catch2/catch.hpp>

#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "domain_test_support.h"
#include "http_client.h"
#include "test_server.h"

using namespace rollout::testing;

namespace {

struct MetricsScrape {
  std::map<std::string, double> samples;  // "name{labels}" -> value
  std::map<std::string, std::string> types;
};

// Parses the exposition text strictly: a sample's family must have been introduced by its HELP
// and TYPE lines, and no family is introduced twice.
MetricsScrape ParseMetricsText(const std::string& text) {
  static const std::regex sample_line(
      R"(^([a-zA-Z_:][a-zA-Z0-9_:]*)(\{([a-zA-Z_][a-zA-Z0-9_]*="([^"\\]|\\.)*"(,[a-zA-Z_][a-zA-Z0-9_]*="([^"\\]|\\.)*")*)\})? (\S+)$)");
  MetricsScrape out;
  std::set<std::string> helped;
  std::string family;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    INFO(line);
    if (line.rfind("# HELP ", 0) == 0) {
      family = line.substr(7, line.find(' ', 7) - 7);
      CHECK(helped.insert(family).second);
      continue;
    }
    if (line.rfind("# TYPE ", 0) == 0) {
      std::istringstream f(line.substr(7));
      std::string name, type;
      f >> name >> type;
      CHECK(name == family);
      CHECK((type == "counter" || type == "gauge" || type == "histogram"));
      out.types[name] = type;
      continue;
    }
    std::smatch m;
    REQUIRE(std::regex_match(line, m, sample_line));
    const std::string name = m[1];
    const bool in_family = name == family || name == family + "_bucket" || name == family + "_sum" ||
                           name == family + "_count";
    CHECK(in_family);
    const std::string value = m[7];
    out.samples[name + m[2].str()] = value == "+Inf" ? INFINITY : std::stod(value);
  }
  return out;
}

MetricsScrape Scrape(HttpClient& client) {
  auto res = client.Get("/metrics");
  REQUIRE(res.status == 200);
  CHECK(res.header("content-type") == "text/plain; version=0.0.4; charset=utf-8");
  return ParseMetricsText(res.body);
}

std::string FinishedRun(HttpClient& client, const std::string& body) {
  auto submitted = client.Post("/api/runs", body);
  REQUIRE(submitted.status == 202);
  const std::string id = submitted.json().at("id");
  REQUIRE(rollout::test::WaitFor([&] {
    const std::string s = client.Get("/api/runs/" + id).json().at("status");
    return s != "queued" && s != "running";
  }));
  return id;
}

// Every histogram series: buckets cumulative, the +Inf bucket equal to _count.
void CheckHistogram(const MetricsScrape& s, const std::string& name, const std::string& op) {
  INFO(name << " op=" << op);
  double previous = 0;
  for (const char* le : {"5e-05", "1e-04", "0.00025", "5e-04", "0.001", "0.0025", "0.005", "0.01",
                         "0.025", "0.1", "0.5", "2.5", "+Inf"}) {
    const std::string key = name + "_bucket{op=\"" + op + "\",le=\"" + le + "\"}";
    REQUIRE(s.samples.count(key) == 1);
    CHECK(s.samples.at(key) >= previous);
    previous = s.samples.at(key);
  }
  CHECK(previous == s.samples.at(name + "_count{op=\"" + op + "\"}"));
  CHECK(s.samples.at(name + "_sum{op=\"" + op + "\"}") >= 0.0);
}

}  // namespace

TEST_CASE("metrics: the Prometheus text counts the runs, their simulated time and store writes",
          "[http][metrics]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  const MetricsScrape before = Scrape(client);
  CHECK(before.samples.at("rollout_runs_finished_total{status=\"succeeded\"}") == 0);
  CHECK(before.types.at("rollout_store_write_seconds") == "histogram");
  CHECK(before.types.at("rollout_claims_total") == "counter");
  CHECK(before.samples.at("rollout_build_info{version=\"" ROLLOUT_VERSION "\"}") == 1);

  // Two runs that succeed, one cancelled while live and running.
  double simulated = 0;
  for (const char* body : {R"({"scenario":"unicycle.straight"})",
                           R"({"scenario":"unicycle.circle_start","params":{"t_f":2}})"}) {
    const std::string id = FinishedRun(client, body);
    const auto run = client.Get("/api/runs/" + id).json();
    CHECK(run.at("status") == "succeeded");
    simulated += run.at("t").get<double>();
  }
  auto live = client.Post("/api/runs", R"({"scenario":"ball_plate.position","mode":"live","speed":0.5})");
  REQUIRE(live.status == 202);
  const std::string live_id = live.json().at("id");
  REQUIRE(rollout::test::WaitFor(
      [&] { return client.Get("/api/runs/" + live_id).json().at("status") == "running"; }));
  WsClient viewer(server.port());
  REQUIRE(viewer.Connect("/api/runs/" + live_id + "/stream") == 101);
  REQUIRE(viewer.ReadJson());  // meta: the subscription exists
  const MetricsScrape during = Scrape(client);
  CHECK(during.samples.at("rollout_workers_busy{pool=\"live\"}") == 1);
  CHECK(during.samples.at("rollout_runs_active{status=\"running\"}") == 1);
  CHECK(during.samples.at("rollout_stream_subscribers") >= 1);
  const int cancelled = client.Post("/api/runs/" + live_id + "/cancel", "").status;
  CHECK((cancelled == 200 || cancelled == 202));
  REQUIRE(rollout::test::WaitFor(
      [&] { return client.Get("/api/runs/" + live_id).json().at("status") == "cancelled"; }));
  simulated += client.Get("/api/runs/" + live_id).json().at("t").get<double>();

  const MetricsScrape after = Scrape(client);
  CHECK(after.samples.at("rollout_runs_finished_total{status=\"succeeded\"}") == 2);
  CHECK(after.samples.at("rollout_runs_finished_total{status=\"cancelled\"}") == 1);
  CHECK(after.samples.at("rollout_runs_finished_total{status=\"failed\"}") == 0);
  CHECK(after.samples.at("rollout_claims_total") == 3);
  // The sum of the runs' own end times (nanosecond sums: within 1 ns per run).
  CHECK(after.samples.at("rollout_simulated_seconds_total") == Approx(simulated).margin(3e-9));
  CHECK(after.samples.at("rollout_workers_busy{pool=\"live\"}") == 0);
  CHECK(after.samples.at("rollout_runs_active{status=\"running\"}") == 0);
  CHECK(after.samples.at("rollout_queue_depth{queue=\"batch\"}") == 0);
  CHECK(after.samples.at("rollout_workers{pool=\"batch\"}") == server.server().service().options().workers);
  for (const char* op : {"insert", "update", "append_batch", "finish", "delete"}) {
    CheckHistogram(after, "rollout_store_write_seconds", op);
    CHECK(after.samples.at(std::string("rollout_store_write_failures_total{op=\"") + op + "\"}") == 0);
  }
  // One insert per run. A batch run's start goes with its first batch and its end with its last
  // (one finish each); the live run's start is an update of its own, and its end is a finish
  // or, when its last batch was already written, an update: four final writes and starts.
  CHECK(after.samples.at("rollout_store_write_seconds_count{op=\"insert\"}") == 3);
  const double updates = after.samples.at("rollout_store_write_seconds_count{op=\"update\"}");
  const double finishes = after.samples.at("rollout_store_write_seconds_count{op=\"finish\"}");
  CHECK(updates >= 1);
  CHECK(finishes >= 2);
  CHECK(updates + finishes == 4);
  CHECK(after.samples.at("rollout_store_write_seconds_count{op=\"append_batch\"}") > 3);
  CHECK(after.samples.at("rollout_store_write_seconds_count{op=\"delete\"}") == 0);
  CHECK(after.samples.at("rollout_database_damaged") == 0);
}
