// GET /api/runs/{id}/samples as a streamed response, on the real server at 127.0.0.1 with a real
// SQLite file: the bytes equal those of the in-memory formatting of the same selection read the
// way the route read it before streaming (one ReadSamples of everything, SamplesToJson /
// SamplesToCsv, SamplesToMcap, SamplesToArrow), for several queries; repeated channels and over-cap selections are refused
// before a row is read; and a large download does not delay other requests.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include "domain_test_support.h"
#include "http_client.h"
#include "server/handlers/run_requests.h"
#include "server/handlers/samples_export.h"
#include "server/handlers/samples_format.h"
#include "test_server.h"

using namespace rollout::testing;
using rollout::server::RunStatus;

namespace {

// A finished batch run of unicycle.straight with `rows` samples (t_f = 4 s, duration 4.8 s).
std::string StreamedSamplesRun(HttpClient& client, double output_dt) {
  nlohmann::json body = {{"scenario", "unicycle.straight"},
                         {"params", {{"t_f", 4}, {"output_dt", output_dt}}}};
  auto submitted = client.Post("/api/runs", body.dump());
  REQUIRE(submitted.status == 202);
  const std::string id = submitted.json().at("id");
  REQUIRE(rollout::test::WaitFor(
      [&] { return client.Get("/api/runs/" + id).json().at("status") == "succeeded"; }, 120));
  return id;
}

// The body the route produced before it streamed: the run's whole selection read at once by
// one ReadSamples with the query's filters, then formatted in memory.
std::string WholeTableSamples(rollout::server::RunService& service, const std::string& id,
                              const std::string& query_text, const std::string& format) {
  rollout::server::handlers::QueryParams params;
  size_t start = 0;
  while (start < query_text.size()) {
    size_t amp = query_text.find('&', start);
    if (amp == std::string::npos) amp = query_text.size();
    const std::string item = query_text.substr(start, amp - start);
    const size_t eq = item.find('=');
    params[item.substr(0, eq)] = eq == std::string::npos ? "" : item.substr(eq + 1);
    start = amp + 1;
  }
  auto query = rollout::server::handlers::ParseSamplesQuery(params);
  REQUIRE(query.ok());
  auto run = service.store().Get(id);
  REQUIRE(run.ok());
  rollout::server::SampleTable table;
  table.run = *run;
  const std::vector<rollout::core::ChannelInfo>& all = run->layout.channels;
  rollout::server::SampleRange range;
  range.t_from = query->from;
  range.t_to = query->to;
  range.every = query->every;
  range.max_values = std::numeric_limits<std::int64_t>::max();
  if (query->channels.empty()) {
    table.channels = all;
  } else {
    range.columns.push_back(0);
    table.channels.push_back(all[0]);
    for (const std::string& name : query->channels) {
      if (name == "t") continue;
      for (size_t i = 1; i < all.size(); ++i) {
        if (all[i].name == name) {
          range.columns.push_back(static_cast<int>(i));
          table.channels.push_back(all[i]);
        }
      }
    }
  }
  auto rows = service.store().ReadSamples(id, range);
  REQUIRE(rows.ok());
  table.rows = std::move(*rows);
  if (table.rows.width == 0) table.rows.width = static_cast<int>(table.channels.size());
  namespace h = rollout::server::handlers;
  if (format == "csv") return h::SamplesToCsv(table);
  if (format == "mcap") return h::SamplesToMcap(table);
  if (format == "arrow") return h::SamplesToArrow(table);
  return h::SamplesToJson(table, query->every);
}

}  // namespace

TEST_CASE("streamed samples are byte for byte the whole-table formatting of the same query",
          "[http][samples]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  // 48 001 rows of 1e-4 s: many store chunks and many pages of the pager.
  const std::string id = StreamedSamplesRun(client, 1e-4);
  const auto run = client.Get("/api/runs/" + id).json();
  REQUIRE(run.at("samples") == 48'001);

  const std::vector<std::string> queries = {
      "",
      "every=7",
      "channels=x,y&every=3",
      "channels=v,t,x",
      "from=0.5&to=1.5",
      "from=1.23456&to=3.5&every=11&channels=y",
      "from=4.7999",
      "to=0.00025",
      "from=9&to=10",          // after the last row: no rows
      "every=100000",          // one row
      "every=9223372036854775807",
      "from=2&to=2",           // exactly one row at t = 2
  };
  for (const std::string format : {"json", "csv", "mcap", "arrow"}) {
    for (const std::string& q : queries) {
      INFO(format << " ?" << q);
      const std::string target =
          "/api/runs/" + id + "/samples?format=" + format + (q.empty() ? "" : "&" + q);
      auto res = client.Get(target);
      REQUIRE(res.status == 200);
      CHECK(res.header("transfer-encoding") == "chunked");
      const std::string expected = WholeTableSamples(server.server().service(), id, q, format);
      CHECK(res.body.size() == expected.size());
      CHECK(res.body == expected);
    }
  }
}

TEST_CASE("samples: a repeated channel is refused at /channels", "[http][samples]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  const std::string id = StreamedSamplesRun(client, 0.0);
  for (const std::string channels : {"x,x", "t,x,t", "x,y,v,y"}) {
    INFO(channels);
    auto res = client.Get("/api/runs/" + id + "/samples?channels=" + channels);
    REQUIRE(res.status == 422);
    const auto problem = res.json();
    REQUIRE(problem.at("errors").size() >= 1);
    CHECK(problem.at("errors").at(0).at("pointer") == "/channels");
    CHECK(problem.at("errors").at(0).at("message").get<std::string>().find("more than once") !=
          std::string::npos);
  }
}

TEST_CASE("samples: the value cap is decided from the row count before reading",
          "[samples]") {
  TempDir dir;
  auto store = rollout::test::OpenStore(dir.file("cap.db"));
  rollout::server::RunServiceOptions o;
  o.max_sample_values = 1000;
  auto service = rollout::server::RunService::Create(store, o);
  REQUIRE(service.ok());
  rollout::server::SubmitRequest request;
  request.scenario = "unicycle.straight";
  request.params["t_f"] = 4.0;
  request.params["output_dt"] = 0.01;  // 481 rows
  auto submitted = (*service)->Submit(request);
  REQUIRE(submitted.ok());
  const std::string id = submitted->id;
  REQUIRE(rollout::test::WaitFor([&] {
    auto r = (*service)->Get(id);
    return r.ok() && r->status == RunStatus::kSucceeded;
  }, 60));
  rollout::server::SamplesQuery q;
  q.channels = {"x"};  // 2 columns: 481 x 2 = 962 values fit, every=1
  auto fits = (*service)->PlanSamples(id, q);
  REQUIRE(fits.ok());
  CHECK(fits->rows == 481);
  q.channels = {"x", "y"};  // 3 columns: 1443 values do not
  auto over = (*service)->PlanSamples(id, q);
  REQUIRE_FALSE(over.ok());
  REQUIRE(over.error().errors.size() == 1);
  CHECK(over.error().errors[0].pointer == "/every");
  CHECK(over.error().message.find("481 rows x 3 columns") != std::string::npos);
  q.every = 2;  // 241 x 3 = 723
  CHECK((*service)->PlanSamples(id, q).ok());
  q.every = 1;
  q.from = 1.995;  // rows 200..480 (t = k * 0.01 s): 281 x 3 = 843
  auto narrowed = (*service)->PlanSamples(id, q);
  REQUIRE(narrowed.ok());
  CHECK(narrowed->first_index == 200);
  CHECK(narrowed->rows == 281);
  // The plan's rows are what the pages deliver.
  auto table = (*service)->Samples(id, q);
  REQUIRE(table.ok());
  REQUIRE(table->rows.rows() == 281);
  CHECK(table->rows.indices.front() == 200);
  CHECK(table->rows.values[0] == Approx(2.0).margin(1e-12));
  CHECK(table->rows.indices.back() == 480);
}

TEST_CASE("samples: two large downloads do not delay /api/health", "[http][samples][load]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  // 480 001 rows x 14 columns: ~6.7 M values, a ~67 MB JSON body per download.
  const std::string id = StreamedSamplesRun(client, 1e-5);
  const std::string target = "/api/runs/" + id + "/samples";
  std::atomic<bool> stop{false};
  std::atomic<int> started{0};
  std::atomic<int> completed{0};
  std::atomic<std::size_t> bytes{0};
  std::vector<std::thread> downloads;
  for (int i = 0; i < 2; ++i) {
    downloads.emplace_back([&] {
      HttpClient c(server.port());
      // Bounded: at most 20 downloads each, and the probes below end it sooner.
      for (int n = 0; n < 20 && !stop; ++n) {
        ++started;
        auto res = c.Request(http::verb::get, target, "", {}, std::chrono::seconds(120));
        if (res.status == 200) bytes = res.body.size();
        ++completed;
      }
    });
  }
  REQUIRE(rollout::test::WaitFor([&] { return started >= 2; }, 10));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // both are being written
  HttpClient probe(server.port());
  std::vector<double> ms;
  for (int i = 0; i < 20; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto health = probe.Get("/api/health");
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                     .count());
    CHECK(health.status == 200);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // The probes ran while downloads were under way: none finished yet, or more were started.
  const int completed_during = completed.load();
  stop = true;
  for (auto& t : downloads) t.join();
  std::sort(ms.begin(), ms.end());
  const double p95 = ms[18];  // the 19th of 20
  INFO("health latency ms: median " << ms[10] << ", p95 " << p95 << ", max " << ms.back()
                                    << "; downloads completed during the probes "
                                    << completed_during << ", body " << bytes.load() << " B");
  CHECK(bytes.load() > 50'000'000u);
  CHECK(p95 < 50.0);
}
