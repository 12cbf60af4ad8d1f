// Studies through the real rollout-server binary on 127.0.0.1 and a real SQLite file: a unicycle
// t_f grid (every member arrives at t_f), its stream, members table (JSON, CSV, sort, paging),
// the members as ordinary runs, bit-identical repeats, the CLI's summaries equal the server's,
// 422s naming the pointer with nothing stored, cancel and delete, a person's run not starved,
// and kill -9 in the middle of a study followed by a restart; on PostgreSQL, the same members and
// summaries as on SQLite, and the same restart.
#include <catch2/catch.hpp>

#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>

#include "http_client.h"
#include "iso_time.h"
#include "postgres_server.h"
#include "rollout_build_paths.h"
#include "server_binary.h"
#include "temp_dir.h"

using namespace rollout::testing;
using nlohmann::json;

namespace {

const char* kStudyTfGrid = R"({"scenario":"unicycle.circle_start","keep":"summary","label":"tf grid",
    "vary":{"grid":[{"param":"t_f","values":[1,2,3]},
                    {"param":"start_angle_deg","range":{"from":0,"to":330,"steps":12}}]}})";

// Polls GET /api/studies/{id} until it has finished (bounded).
json WaitStudyFinished(HttpClient& client, const std::string& id, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  json study;
  while (std::chrono::steady_clock::now() < deadline) {
    study = client.Get("/api/studies/" + id).json();
    const std::string s = study["status"];
    if (s == "succeeded" || s == "failed" || s == "cancelled") return study;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  FAIL("study " << id << " did not finish in time: " << study.dump());
  return study;
}

// Every member row of a study (JSON pages of 7, to exercise the cursor).
std::vector<json> AllStudyMembers(HttpClient& client, const std::string& id,
                                  const std::string& extra = "") {
  std::vector<json> rows;
  std::string cursor;
  for (int page = 0; page < 10000; ++page) {
    auto r = client.Get("/api/studies/" + id + "/members?limit=7" + extra +
                        (cursor.empty() ? "" : "&cursor=" + cursor));
    REQUIRE(r.status == 200);
    const json j = r.json();
    for (const auto& row : j["rows"]) rows.push_back(row);
    if (j["next_cursor"].is_null()) break;
    cursor = j["next_cursor"];
  }
  return rows;
}

std::string CliStudyJson(const std::string& spec_path) {
  const std::string cmd = std::string(ROLLOUT_BINARY_DIR) + "/server/rollout study " + spec_path +
                          " --json --jobs 2 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  char buf[65536];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  CHECK(pclose(p) == 0);
  return out;
}

}  // namespace

TEST_CASE("studies over HTTP: a t_f grid arrives at t_f, streamed, tabled, equal to the CLI",
          "[studies][http]") {
  rollout::test::TempDir dir;
  ServerBinary server(dir.file("rollout.db"), dir.file("web"));
  REQUIRE(server.started());
  HttpClient client(server.port());

  // Dry run: the count after full validation, nothing stored.
  auto dry = client.Post("/api/studies?dry_run=true", kStudyTfGrid);
  REQUIRE(dry.status == 200);
  CHECK(dry.json() == json{{"members", 36}});
  CHECK(client.Get("/api/studies").json()["studies"].empty());

  auto post = client.Post("/api/studies", kStudyTfGrid);
  REQUIRE(post.status == 202);
  const json created = post.json();
  const std::string id = created["id"];
  CHECK(post.header("location") == "/api/studies/" + id);
  CHECK(created["members"] == 36);
  CHECK(created["keep"] == "summary");
  CHECK(created["varied"] == json::parse(R"([{"name":"t_f","unit":"s"},{"name":"start_angle_deg","unit":"deg"}])"));

  // The stream: meta first, then member messages (each finished member once) and progress,
  // then end.
  WsClient ws(server.port());
  REQUIRE(ws.Connect("/api/studies/" + id + "/stream") == 101);
  auto meta = ws.ReadJson();
  REQUIRE(meta);
  CHECK((*meta)["type"] == "meta");
  std::set<int> streamed;
  json end;
  while (auto m = ws.ReadJson(std::chrono::seconds(60))) {
    if ((*m)["type"] == "member") {
      CHECK(streamed.insert((*m)["member"].get<int>()).second);
      CHECK((*m)["status"] == "succeeded");
    } else if ((*m)["type"] == "end") {
      end = *m;
      break;
    } else {
      CHECK((*m)["type"] == "progress");
    }
  }
  REQUIRE(end.is_object());
  const json study = end["study"];
  CHECK(study["status"] == "succeeded");
  CHECK(study["counts"]["succeeded"] == 36);
  CHECK(study["progress"] == 1.0);
  // Members finished before the subscription are in the meta's counts, the rest streamed.
  CHECK(static_cast<std::int64_t>(streamed.size()) +
            (*meta)["study"]["counts"]["succeeded"].get<std::int64_t>() == 36);
  // The TBG law arrives at t_f from every start: r(t_f) is at the integrator's tolerance scale.
  CHECK(study["summary"]["arrival_error"]["max"].get<double>() < 1e-9);
  CHECK(study["summary"]["arrival_error"]["count"] == 36);
  CHECK(study["summary"]["arrival_error"]["unit"] == "m");
  CHECK(study["summary"]["end_t"]["min"].get<double>() == Approx(1.2));
  CHECK(study["summary"]["end_t"]["max"].get<double>() == Approx(3.6));
  CHECK(client.Get("/api/studies/" + id).json() == study);

  // The members table: member order, cursor pages, every column.
  const auto rows = AllStudyMembers(client, id);
  REQUIRE(rows.size() == 36);
  for (int i = 0; i < 36; ++i) {
    CHECK(rows[i]["member"] == i);
    CHECK(rows[i]["status"] == "succeeded");
    CHECK(rows[i]["t_f"].get<double>() == 1.0 + i / 12);
    CHECK(rows[i]["start_angle_deg"].get<double>() == 30.0 * (i % 12));
    CHECK(rows[i]["arrival_error"].get<double>() < 1e-9);
    CHECK(rows[i]["end_t"].get<double>() == Approx(1.2 * (1 + i / 12)).epsilon(1e-12));
  }
  // Sorted by a summary figure, descending.
  const auto by_end = AllStudyMembers(client, id, "&sort=end_t&order=desc");
  REQUIRE(by_end.size() == 36);
  for (size_t i = 1; i < by_end.size(); ++i) {
    CHECK(by_end[i - 1]["end_t"].get<double>() >= by_end[i]["end_t"].get<double>());
  }
  auto bad_sort = client.Get("/api/studies/" + id + "/members?sort=colour");
  CHECK(bad_sort.status == 422);
  CHECK(bad_sort.json()["errors"][0]["pointer"] == "/sort");

  // CSV: comment lines, the header, 36 rows; no '#' outside the comments.
  auto csv = client.Get("/api/studies/" + id + "/members?format=csv");
  REQUIRE(csv.status == 200);
  CHECK(csv.header("content-type").rfind("text/csv", 0) == 0);
  std::istringstream lines(csv.body);
  std::string line;
  int comments = 0, data = 0;
  std::string header;
  while (std::getline(lines, line)) {
    if (line.rfind("#", 0) == 0) {
      ++comments;
      continue;
    }
    CHECK(line.find('#') == std::string::npos);
    if (header.empty()) {
      header = line;
    } else {
      ++data;
    }
  }
  CHECK(comments == 2);
  CHECK(header.rfind("member,run_id,status,t_f,start_angle_deg,end_t,", 0) == 0);
  CHECK(data == 36);

  // The members are ordinary runs: GET /api/runs?study=, GET /api/runs/{id}, no samples stored.
  auto runs = client.Get("/api/runs?study=" + id + "&limit=100").json()["runs"];
  REQUIRE(runs.size() == 36);
  std::set<std::int64_t> members;
  for (const auto& r : runs) {
    CHECK(r["study"] == id);
    members.insert(r["member"].get<std::int64_t>());
    CHECK(r["mode"] == "batch");
    CHECK(r["samples"] == 0);  // keep = summary
  }
  CHECK(members.size() == 36);
  const json one = client.Get("/api/runs/" + rows[5]["run_id"].get<std::string>()).json();
  CHECK(one["member"] == 5);
  CHECK(one["summary"]["arrival_error"] == rows[5]["arrival_error"]);

  // The CLI runs the same members: the same summaries, bit for bit.
  dir.Write("spec.json", kStudyTfGrid);
  const json cli = json::parse(CliStudyJson(dir.file("spec.json")));
  REQUIRE(cli["rows"].size() == 36);
  for (int i = 0; i < 36; ++i) {
    INFO("member " << i);
    const json run = client.Get("/api/runs/" + rows[i]["run_id"].get<std::string>()).json();
    CHECK(cli["rows"][i]["summary"] == run["summary"]);
  }
  CHECK(cli["summary"] == study["summary"]);

  // The same study again: bit-identical summaries.
  auto again = client.Post("/api/studies", kStudyTfGrid);
  REQUIRE(again.status == 202);
  const std::string id2 = again.json()["id"];
  const json study2 = WaitStudyFinished(client, id2, std::chrono::seconds(60));
  CHECK(study2["summary"] == study["summary"]);
  const auto rows2 = AllStudyMembers(client, id2);
  REQUIRE(rows2.size() == 36);
  for (int i = 0; i < 36; ++i) {
    json a = rows[i], b = rows2[i];
    a.erase("run_id");
    b.erase("run_id");
    CHECK(a == b);
  }
  // List: newest first, filters.
  const json list = client.Get("/api/studies?scenario=unicycle.circle_start&status=succeeded").json();
  REQUIRE(list["studies"].size() == 2);
  CHECK(list["studies"][0]["id"] == id2);

  // Delete: the study and its members' runs are gone.
  CHECK(client.Delete("/api/studies/" + id2).status == 204);
  CHECK(client.Get("/api/studies/" + id2).status == 404);
  CHECK(client.Get("/api/runs?study=" + id2).json()["runs"].empty());
  CHECK(client.Get("/api/runs/" + rows2[0]["run_id"].get<std::string>()).status == 404);
  CHECK(client.Get("/api/studies").json()["studies"].size() == 1);
}

TEST_CASE("studies over HTTP: bad studies are 422 naming the pointer, nothing stored",
          "[studies][http]") {
  rollout::test::TempDir dir;
  ServerBinary server(dir.file("rollout.db"), dir.file("web"), {"--max-study-members", "50"});
  REQUIRE(server.started());
  HttpClient client(server.port());
  const std::map<std::string, std::string> cases = {
      {R"({"scenario":"unicycle.circle_start","vary":{"grid":[{"param":"t_f","values":[1,2,3,-1]}]}})",
       "/vary/grid/0/values/3"},
      {R"({"scenario":"unicycle.circle_start","vary":{"grid":[{"param":"t_f","values":[1]},{"param":"radius","range":{"from":1,"to":2,"steps":1}}]}})",
       "/vary/grid/1/range/steps"},
      {R"({"scenario":"unicycle.circle_start","vary":{"grid":[{"param":"t_f","range":{"from":1,"to":2,"steps":8}},{"param":"radius","range":{"from":1,"to":2,"steps":8}}]}})",
       "/vary"},
      {R"({"scenario":"unicycle.circle_start","vary":{"grid":[{"param":"nope","values":[1]}]}})",
       "/vary/grid/0/param"},
      {R"({"scenario":"unicycle.straight","vary":{"grid":[{"param":"x0","values":[[1,2]]}]}})",
       "/vary/grid/0/values/0"},
  };
  for (const auto& [body, pointer] : cases) {
    INFO(body);
    auto r = client.Post("/api/studies", body);
    CHECK(r.status == 422);
    CHECK(r.header("content-type") == "application/problem+json");
    CHECK(r.json()["errors"][0]["pointer"] == pointer);
    CHECK(client.Post("/api/studies?dry_run=true", body).status == 422);
  }
  CHECK(client.Post("/api/studies", "{\"scenario\":").status == 400);
  CHECK(client.Get("/api/studies").json()["studies"].empty());
  CHECK(client.Get("/api/runs").json()["runs"].empty());
  CHECK(client.Get("/api/studies/s_1_000000").status == 404);
}

TEST_CASE("studies over HTTP: cancel stops a study, a person's batch run is not starved",
          "[studies][http]") {
  rollout::test::TempDir dir;
  ServerBinary server(dir.file("rollout.db"), dir.file("web"));
  REQUIRE(server.started());
  HttpClient client(server.port());
  // 2000 members of a few ms each: seconds of work. Each simulates 30 s (0.4-1.3 ms of core
  // time), so that a member stays long against the few ms between the person's run being
  // stamped and being queued, whatever the core's speed (1.2 t_f alone is ~0.15 ms).
  auto post = client.Post("/api/studies", R"({"scenario":"unicycle.circle_start","keep":"summary",
      "params":{"duration":30},
      "vary":{"grid":[{"param":"t_f","range":{"from":1,"to":3,"steps":40}},
                      {"param":"start_angle_deg","range":{"from":1,"to":359,"steps":50}}]}})");
  REQUIRE(post.status == 202);
  const std::string id = post.json()["id"];
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // A person's run: it must start before any member submitted after it (FIFO behind at most
  // the members in flight, i.e. within one member's run time).
  auto person = client.Post("/api/runs", R"({"scenario":"unicycle.straight","label":"person"})");
  REQUIRE(person.status == 202);
  const std::string pid = person.json()["id"];
  json p;
  for (int i = 0; i < 500; ++i) {
    p = client.Get("/api/runs/" + pid).json();
    if (p["status"] == "succeeded") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  REQUIRE(p["status"] == "succeeded");
  const json cancelled = client.Post("/api/studies/" + id + "/cancel", "").json();
  const json study = WaitStudyFinished(client, id, std::chrono::seconds(60));
  CHECK(study["status"] == "cancelled");
  CHECK(study["counts"]["cancelled"].get<int>() > 0);
  CHECK(study["counts"]["succeeded"].get<int>() + study["counts"]["cancelled"].get<int>() +
            study["counts"]["failed"].get<int>() == 2000);
  CHECK(client.Post("/api/studies/" + id + "/cancel", "").status == 409);
  // Members created (submitted) after the person's run were dequeued after it (FIFO), so they
  // started after it, give or take the stamping race between two workers that dequeue one after
  // the other: each stamps started_at itself, a few ms apart (8 ms seen under TSan). 200 ms of
  // slack still fails a queue that let members overtake the run (each member runs ~1-3 ms).
  auto runs = client.Get("/api/runs?study=" + id + "&limit=500").json()["runs"];
  const std::string p_created = p["created_at"];
  const long long p_started = rollout::test::UnixMsOfIso(p["started_at"]);
  // Not starved: it waited for at most the members in flight (a few ms each; 1 s of slack).
  CHECK(p_started - rollout::test::UnixMsOfIso(p_created) < 1000);
  int waited_behind = 0;  // members queued before it that it overtook
  // Members queued before it (a submitted group waits in the queue) do not go first either:
  // once it is queued, the workers take it next, so the only members that start between its
  // submission and its start are those a worker had already taken (one per worker, two here;
  // four allows for the stamping race above). A FIFO queue let a whole group of 32 go first.
  int overtaking = 0;
  for (const auto& r : runs) {
    if (r["started_at"].is_null()) continue;
    const long long started = rollout::test::UnixMsOfIso(r["started_at"]);
    if (started >= rollout::test::UnixMsOfIso(p_created) && started < p_started) ++overtaking;
    if (r["created_at"].get<std::string>() < p_created && started > p_started) ++waited_behind;
    if (r["created_at"].get<std::string>() > p_created) {
      INFO(r["id"].get<std::string>() << " started at " << r["started_at"].get<std::string>()
                                      << ", the person's run at " << p["started_at"]);
      CHECK(rollout::test::UnixMsOfIso(r["started_at"]) >= p_started - 200);
    }
  }
  // There were members queued when it came (so the test shows something), and it went first.
  CHECK(waited_behind > 0);
  CHECK(overtaking <= 4);
}

namespace {

void CheckRestartedStudy(ServerBinary& server, const std::string& id,
                         std::map<std::int64_t, std::string>& finished_before);

constexpr std::size_t kFinishedBeforeKill = 10;

// Kills the server (kill -9) while a 1200-member study runs on database `db`, restarts it on the
// same database, and checks what the restart did.
void CheckStudySurvivesKill(const rollout::test::TempDir& dir, const std::string& db) {
  const std::string spec = R"({"scenario":"unicycle.circle_start","keep":"decimated",
      "vary":{"grid":[{"param":"t_f","range":{"from":1,"to":3,"steps":40}},
                      {"param":"start_angle_deg","range":{"from":1,"to":359,"steps":30}}]}})";
  std::string id;
  std::map<std::int64_t, std::string> finished_before;
  {
    ServerBinary server(db, dir.file("web"));
    REQUIRE(server.started());
    HttpClient client(server.port());
    auto post = client.Post("/api/studies", spec);
    REQUIRE(post.status == 202);
    id = post.json()["id"];
    // Killed once 10 have finished, 1 % of the study: a sanitizer build on a loaded machine can
    // answer this poll slower than its workers run members (at 100 of 1200, every member can
    // finish before the kill).
    for (int i = 0; i < 1000; ++i) {
      const json s = client.Get("/api/studies/" + id).json();
      if (s["counts"]["succeeded"].get<std::size_t>() >= kFinishedBeforeKill) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    REQUIRE(server.Signal(SIGKILL, std::chrono::seconds(10)));
  }
  {
    ServerBinary server(db, dir.file("web"));
    if (!server.started()) FAIL("restart failed: " << server.stderr_text());
    // A request the restarted server does not answer (it died: a sanitizer's report, a crash)
    // fails with what the server wrote, not only the client's "end of stream".
    try {
      CheckRestartedStudy(server, id, finished_before);
    } catch (const std::exception& e) {
      FAIL("request to the restarted server failed: " << e.what() << "\nits stderr:\n"
                                                       << server.stderr_text());
    }
  }
}

// The restarted server of CheckStudySurvivesKill: finished members kept, the rest run, none twice.
void CheckRestartedStudy(ServerBinary& server, const std::string& id,
                         std::map<std::int64_t, std::string>& finished_before) {
  {
    HttpClient client(server.port());
    // What the crash left: finished members (read before they could change).
    for (const auto& row : AllStudyMembers(client, id)) {
      if (row["status"] == "succeeded") finished_before[row["member"]] = row["run_id"];
    }
    CHECK(finished_before.size() >= kFinishedBeforeKill);
    CHECK(finished_before.size() < 1200);
    const json study = WaitStudyFinished(client, id, std::chrono::seconds(120));
    CHECK(study["status"] == "succeeded");
    CHECK(study["counts"]["succeeded"] == 1200);
    const auto rows = AllStudyMembers(client, id, "&limit=1200");
    REQUIRE(rows.size() == 1200);
    for (const auto& row : rows) {
      if (auto it = finished_before.find(row["member"]); it != finished_before.end()) {
        CHECK(row["run_id"] == it->second);  // kept, not run again
      }
    }
    // One run per member, no more.
    std::map<std::int64_t, int> runs_per_member;
    std::string cursor;
    for (int page = 0; page < 20; ++page) {
      const json j = client.Get("/api/runs?study=" + id + "&limit=500" +
                                (cursor.empty() ? "" : "&cursor=" + cursor)).json();
      for (const auto& r : j["runs"]) ++runs_per_member[r["member"].get<std::int64_t>()];
      if (j["next_cursor"].is_null()) break;
      cursor = j["next_cursor"];
    }
    CHECK(runs_per_member.size() == 1200);
    for (const auto& [m, n] : runs_per_member) CHECK(n == 1);
    // keep = decimated: at most 1000 rows per member (these have 241).
    const json run = client.Get("/api/runs/" + rows[0]["run_id"].get<std::string>()).json();
    CHECK(run["samples"].get<int>() > 0);
    CHECK(run["samples"].get<int>() <= 1000);
  }
}

}  // namespace

TEST_CASE("studies over HTTP: kill -9 mid-study, restart: finished members kept, none twice",
          "[studies][http][crash]") {
  rollout::test::TempDir dir;
  CheckStudySurvivesKill(dir, dir.file("rollout.db"));
}

TEST_CASE("studies over HTTP on PostgreSQL: kill -9 mid-study, restart: none twice",
          "[studies][http][crash][postgres]") {
  rollout::test::TempDir dir;
  rollout::test::TempDatabase database;
  CheckStudySurvivesKill(dir, database.uri());
}

TEST_CASE("studies over HTTP on PostgreSQL: the same members and summaries as on SQLite",
          "[studies][http][postgres]") {
  rollout::test::TempDir dir;
  rollout::test::TempDatabase database;
  std::vector<json> on_sqlite, on_postgres;
  json summary_sqlite, summary_postgres;
  std::string pg_id;
  for (const bool postgres : {false, true}) {
    ServerBinary server(postgres ? database.uri() : dir.file("rollout.db"), dir.file("web"));
    REQUIRE(server.started());
    HttpClient client(server.port());
    auto post = client.Post("/api/studies", kStudyTfGrid);
    REQUIRE(post.status == 202);
    const std::string id = post.json()["id"];
    const json study = WaitStudyFinished(client, id, std::chrono::seconds(60));
    CHECK(study["status"] == "succeeded");
    CHECK(study["counts"]["succeeded"] == 36);
    auto rows = AllStudyMembers(client, id);
    for (auto& row : rows) row.erase("run_id");
    (postgres ? on_postgres : on_sqlite) = rows;
    (postgres ? summary_postgres : summary_sqlite) = study["summary"];
    if (!postgres) continue;
    pg_id = id;
    // The members are runs of the PostgreSQL database, listed by study.
    const json runs = client.Get("/api/runs?study=" + id + "&limit=100").json()["runs"];
    CHECK(runs.size() == 36);
    const json list = client.Get("/api/studies?scenario=unicycle.circle_start").json();
    REQUIRE(list["studies"].size() == 1);
    CHECK(list["studies"][0]["id"] == id);
    auto csv = client.Get("/api/studies/" + id + "/members?format=csv");
    CHECK(csv.status == 200);
  }
  REQUIRE(on_postgres.size() == 36);
  CHECK(on_postgres == on_sqlite);
  CHECK(summary_postgres == summary_sqlite);

  // A restarted server on the same database serves the finished study, and deletes it with its
  // members' runs.
  ServerBinary server(database.uri(), dir.file("web"));
  REQUIRE(server.started());
  HttpClient client(server.port());
  CHECK(client.Get("/api/studies/" + pg_id).json()["status"] == "succeeded");
  CHECK(client.Delete("/api/studies/" + pg_id).status == 204);
  CHECK(client.Get("/api/studies/" + pg_id).status == 404);
  CHECK(client.Get("/api/runs?study=" + pg_id).json()["runs"].empty());
  CHECK(client.Get("/api/runs").json()["runs"].empty());
}
