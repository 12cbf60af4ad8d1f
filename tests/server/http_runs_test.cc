// A run of each system end to end: submit -> stream -> succeeded -> query -> samples (JSON and
// CSV), with every streamed frame equal to the stored sample, bit for bit.
#include <catch2/catch.hpp>

#include <thread>

#include "http_client.h"
#include "iso_time.h"
#include "rollout/core/scenario.h"
#include "stream_reader.h"
#include "test_server.h"

using namespace rollout::testing;

namespace {

// One short run of `scenario`; the duration is set when the scenario has the parameter.
void CheckRunEndToEnd(unsigned short port, const std::string& scenario, double duration) {
  INFO(scenario);
  const auto* s = rollout::core::FindScenario(scenario);
  REQUIRE(s != nullptr);
  HttpClient client(port);
  nlohmann::json body = {{"scenario", scenario}, {"label", "e2e " + scenario}};
  if (s->info.FindParam("duration") != nullptr) body["duration"] = duration;
  auto submitted = client.Post("/api/runs", body.dump());
  REQUIRE(submitted.status == 202);
  const auto run = submitted.json();
  const std::string id = run.at("id");
  CHECK(submitted.header("location") == "/api/runs/" + id);
  CHECK(run.at("scenario") == scenario);
  CHECK(run.at("status") == "queued");
  CHECK(run.at("label") == "e2e " + scenario);

  WsClient ws(port);
  REQUIRE(ws.Connect("/api/runs/" + id + "/stream") == 101);
  const StreamLog log = ReadStream(ws);
  CHECK(log.meta.at("run").at("id") == id);
  CHECK(log.meta.at("channels").at(0).at("name") == "t");
  CHECK(log.contiguous);
  REQUIRE(log.end.is_object());
  CHECK(log.end.at("status") == "succeeded");
  CHECK(log.close_code == 1000);
  REQUIRE(!log.rows.empty());

  auto stored = client.Get("/api/runs/" + id);
  REQUIRE(stored.status == 200);
  const auto final_run = stored.json();
  CHECK(final_run.at("status") == "succeeded");
  CHECK(final_run.at("summary").is_object());
  CHECK(final_run.at("progress").get<double>() == Approx(1.0).margin(1e-9));
  CHECK(final_run.at("samples").get<size_t>() == log.rows.size());
  CHECK(final_run.at("events").get<size_t>() == log.events.size());
  // The simulation's own CPU time: positive, and no more than the wall time between the run's
  // start and end stamps (one thread; the stamps are whole milliseconds, hence the 1 ms).
  const double cpu_s = final_run.at("end").at("cpu_time_s").get<double>();
  CHECK(cpu_s > 0.0);
  const long long wall_ms = rollout::test::UnixMsOfIso(final_run.at("finished_at")) -
                            rollout::test::UnixMsOfIso(final_run.at("started_at"));
  CHECK(cpu_s * 1000.0 <= static_cast<double>(wall_ms) + 1.0);

  // JSON samples equal the streamed rows exactly (both are shortest round-trip decimals of the
  // same doubles).
  auto samples = client.Get("/api/runs/" + id + "/samples?format=json");
  REQUIRE(samples.status == 200);
  const auto rows = RowsOf(samples.json());
  CHECK(rows == log.rows);
  CHECK(samples.json().at("channels") == log.meta.at("channels"));

  auto csv = client.Get("/api/runs/" + id + "/samples?format=csv");
  REQUIRE(csv.status == 200);
  CHECK(csv.header("content-type").rfind("text/csv", 0) == 0);
  std::vector<std::string> header, metadata;
  const auto csv_rows = ParseCsv(csv.body, header, &metadata);
  REQUIRE(!header.empty());
  CHECK(header.front() == "t");
  CHECK(header.size() == log.meta.at("channels").size());
  CHECK(csv_rows == log.rows);
  CHECK(!metadata.empty());

  // Decimation and a channel subset.
  const std::string second = log.meta.at("channels").at(1).at("name");
  auto sub = client.Get("/api/runs/" + id + "/samples?every=3&channels=" + second);
  REQUIRE(sub.status == 200);
  const auto sub_rows = RowsOf(sub.json());
  REQUIRE(sub_rows.size() == (log.rows.size() + 2) / 3);
  for (size_t i = 0; i < sub_rows.size(); ++i) {
    REQUIRE(sub_rows[i].size() == 2);
    CHECK(sub_rows[i][0] == log.rows[3 * i][0]);
    CHECK(sub_rows[i][1] == log.rows[3 * i][1]);
  }

  auto events = client.Get("/api/runs/" + id + "/events");
  REQUIRE(events.status == 200);
  CHECK(events.json().at("events").size() == log.events.size());

  // The run is found by its scenario; deleting it removes it.
  auto list = client.Get("/api/runs?scenario=" + scenario + "&limit=5");
  REQUIRE(list.status == 200);
  CHECK(list.json().at("runs").at(0).at("id") == id);
  CHECK(client.Delete("/api/runs/" + id).status == 204);
  CHECK(client.Get("/api/runs/" + id).status == 404);
}

}  // namespace

TEST_CASE("a run of each system: submit, stream, query, samples in JSON and CSV", "[http][ws]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  CheckRunEndToEnd(server.port(), "ball_plate.position", 2.0);
  CheckRunEndToEnd(server.port(), "arm3.no_subtask", 2.0);
  CheckRunEndToEnd(server.port(), "unicycle.straight", 2.0);
}

TEST_CASE("runs list: newest first, cursor pagination, filters", "[http]") {
  TempDir dir;
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) {
    auto r = client.Post("/api/runs", R"({"scenario":"ball_plate.position","duration":0.5,"label":"page"})");
    REQUIRE(r.status == 202);
    ids.push_back(r.json().at("id"));
  }
  for (const auto& id : ids) WaitFinished(client, id);
  std::vector<std::string> seen;
  std::string cursor;
  for (int page = 0; page < 10; ++page) {
    auto r = client.Get("/api/runs?label=page&limit=2" + (cursor.empty() ? "" : "&cursor=" + cursor));
    REQUIRE(r.status == 200);
    const auto page_doc = r.json();  // (a range-for over r.json().at(...) would dangle)
    for (const auto& run : page_doc.at("runs")) seen.push_back(run.at("id"));
    if (page_doc.at("next_cursor").is_null()) break;
    cursor = page_doc.at("next_cursor");
  }
  CHECK(seen == std::vector<std::string>(ids.rbegin(), ids.rend()));
  auto none = client.Get("/api/runs?label=page&status=failed");
  REQUIRE(none.status == 200);
  CHECK(none.json().at("runs").empty());
}
