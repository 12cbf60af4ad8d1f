// Replicas on one PostgreSQL database (server/store/run_claims.h), with real rollout-server
// processes and a real PostgreSQL server: runs and study members spread over the replicas and
// each is executed to its end exactly once, also when one replica is killed (kill -9) in the
// middle; a viewer connected to one replica watches a live run executing on another, and the
// commands it sends there reach the run; /api/stream on one replica announces the others' runs.
#include <catch2/catch.hpp>

#include <csignal>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <pqxx/pqxx>

#include "http_client.h"
#include "postgres_server.h"
#include "server_binary.h"
#include "stream_reader.h"
#include "temp_dir.h"

using namespace rollout::testing;
using nlohmann::json;

namespace {

std::vector<std::string> ReplicaArgs(const std::string& id) {
  // A short lease, so that the kill below is noticed within about 1.5 s.
  return {"--replica-id", id, "--lease-s", "1"};
}

std::int64_t Count(const std::string& uri, const std::string& sql) {
  pqxx::connection c(uri);
  pqxx::nontransaction q(c);
  return q.exec1(sql)[0].as<std::int64_t>();
}

// Polls until no run is queued or running (bounded).
void WaitAllFinished(const std::string& uri, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (Count(uri, "SELECT COUNT(*) FROM runs WHERE status IN ('queued', 'running')") == 0) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  FAIL("runs still unfinished: "
       << Count(uri, "SELECT COUNT(*) FROM runs WHERE status IN ('queued', 'running')"));
}

// Replicas a and b on a database of their own, both started.
struct TwoReplicas {
  rollout::test::TempDir dir;
  rollout::test::TempDatabase db;
  ServerBinary a{db.uri(), dir.file("web"), ReplicaArgs("a")};
  ServerBinary b{db.uri(), dir.file("web"), ReplicaArgs("b")};
  TwoReplicas() {
    REQUIRE(a.started());
    REQUIRE(b.started());
  }
};

double MetricOf(HttpClient& client, const std::string& name) {
  const std::string text = client.Get("/metrics").body;
  const std::size_t at = text.find("\n" + name + " ");
  if (at == std::string::npos) return -1;
  return std::stod(text.substr(at + name.size() + 2));
}

}  // namespace

TEST_CASE("replicas on PostgreSQL: 500 runs on 3 replicas, one killed: each run executed once",
          "[replicas][postgres][crash]") {
  rollout::test::TempDir dir;
  rollout::test::TempDatabase db;
  ServerBinary r1(db.uri(), dir.file("web"), ReplicaArgs("r1"));
  ServerBinary r2(db.uri(), dir.file("web"), ReplicaArgs("r2"));
  ServerBinary r3(db.uri(), dir.file("web"), ReplicaArgs("r3"));
  REQUIRE(r1.started());
  REQUIRE(r2.started());
  REQUIRE(r3.started());
  HttpClient c1(r1.port()), c2(r2.port()), c3(r3.port());
  HttpClient* clients[] = {&c1, &c2, &c3};

  // 350 runs a person submits, in turn to each replica (each runs its own), and a 150-member
  // study on r2 (its members go to whichever replica claims them first). ~5 ms each (more under the sanitizers).
  const char* run = R"({"scenario":"ball_plate.simultaneous"})";
  for (int i = 0; i < 350; ++i) REQUIRE(clients[i % 3]->Post("/api/runs", run).status == 202);
  std::string seeds;
  for (int i = 1; i <= 150; ++i) seeds += (i > 1 ? "," : "") + std::to_string(i);
  auto study = c2.Post("/api/studies", R"({"scenario":"ball_plate.simultaneous",
      "keep":"summary","vary":{"grid":[{"param":"seed","values":[)" + seeds + "]}]}}");
  if (study.status != 202) FAIL(study.body);
  const std::string study_id = study.json().at("id");

  // Kill r3 once a third of the work is done: it holds claimed and running runs then.
  for (int i = 0; i < 2000; ++i) {
    if (Count(db.uri(), "SELECT COUNT(*) FROM runs WHERE status = 'succeeded'") >= 160) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  REQUIRE(r3.Signal(SIGKILL, std::chrono::seconds(10)));
  // Counted after the kill (before it, r3 could still finish one): what r3 died holding, or
  // fewer if a sweep already handed some back.
  const std::int64_t r3_held = Count(
      db.uri(), "SELECT COUNT(*) FROM runs WHERE owner = 'r3' AND status IN ('queued', 'running')");
  CHECK(r3_held > 0);
  WaitAllFinished(db.uri(), std::chrono::seconds(180));

  // Every run succeeded, and the live replicas claimed each run at most once.
  CHECK(Count(db.uri(), "SELECT COUNT(*) FROM runs") == 500);
  CHECK(Count(db.uri(), "SELECT COUNT(*) FROM runs WHERE status = 'succeeded'") == 500);
  CHECK(Count(db.uri(), "SELECT COUNT(*) FROM (SELECT run_seq FROM run_claims WHERE owner <> 'r3' "
                        "GROUP BY run_seq HAVING COUNT(*) > 1) AS twice") == 0);
  // A run claimed twice was r3's first: r3 died with it, and one other replica ran it again.
  CHECK(Count(db.uri(), "SELECT COUNT(*) FROM (SELECT run_seq FROM run_claims GROUP BY run_seq "
                        "HAVING COUNT(*) > 1 AND bool_or(owner = 'r3') = false) AS twice") == 0);
  const std::int64_t taken_over = Count(
      db.uri(), "SELECT COUNT(*) FROM (SELECT run_seq FROM run_claims GROUP BY run_seq "
                "HAVING COUNT(*) = 2) AS twice");
  CHECK(taken_over >= r3_held);
  CHECK(Count(db.uri(), "SELECT COUNT(*) FROM run_claims") == 500 + taken_over);
  // What was stored is one execution's: every run has the rows of one run of the preset, in
  // contiguous chunks (a partial first execution's rows were deleted when it was handed back).
  CHECK(Count(db.uri(), "SELECT COUNT(DISTINCT num_samples) FROM runs WHERE study_id IS NULL") == 1);
  CHECK(Count(db.uri(), "SELECT COUNT(*) FROM runs r WHERE r.num_samples <> (SELECT "
                        "COALESCE(SUM(n_rows), 0) FROM sample_chunks c WHERE c.run_seq = r.seq)") == 0);
  CHECK(Count(db.uri(), "SELECT COUNT(*) FROM sample_chunks a WHERE first_idx > 0 AND NOT EXISTS ("
                        "SELECT 1 FROM sample_chunks b WHERE b.run_seq = a.run_seq AND "
                        "b.first_idx + b.n_rows = a.first_idx)") == 0);
  // The members spread: more than one replica ran some.
  CHECK(Count(db.uri(), "SELECT COUNT(DISTINCT owner) FROM runs WHERE study_id IS NOT NULL") >= 2);
  // r3's runs were finished by the others, and r3 is forgotten.
  CHECK(Count(db.uri(), "SELECT COUNT(*) FROM replicas WHERE id = 'r3'") == 0);
  // (New connections: the ones above were idle long enough for the server to close them.)
  HttpClient m1(r1.port()), m2(r2.port());
  CHECK(MetricOf(m1, "rollout_lease_expiries_total") + MetricOf(m2, "rollout_lease_expiries_total") ==
        1);
  // The study, scheduled by r2, saw every member's end wherever it ran.
  const json s = m2.Get("/api/studies/" + study_id).json();
  CHECK(s.at("status") == "succeeded");
  CHECK(s.at("counts").at("succeeded") == 150);
  INFO("r1: " << r1.stderr_text() << "\nr2: " << r2.stderr_text());
}

TEST_CASE("replicas on PostgreSQL: a viewer on one replica of a live run on another",
          "[replicas][postgres][ws]") {
  TwoReplicas replicas;
  ServerBinary& a = replicas.a;
  ServerBinary& b = replicas.b;
  HttpClient ca(a.port()), cb(b.port());
  WsClient lifecycle(a.port());
  REQUIRE(lifecycle.Connect("/api/stream") == 101);

  auto submitted = cb.Post("/api/runs", R"({"scenario":"ball_plate.position","mode":"live",
                                            "speed":1,"duration":60})");
  REQUIRE(submitted.status == 202);
  const std::string id = submitted.json().at("id");
  // /api/stream on a announces b's run.
  bool announced = false;
  for (int i = 0; i < 50 && !announced; ++i) {
    auto m = lifecycle.ReadJson(std::chrono::seconds(5));
    REQUIRE(m);
    announced = m->at("type") == "run" && m->at("run").at("id") == id;
  }
  CHECK(announced);

  WsClient ws(a.port());
  REQUIRE(ws.Connect("/api/runs/" + id + "/stream") == 101);
  auto meta = ws.ReadJson(std::chrono::seconds(5));
  REQUIRE(meta);
  CHECK(meta->at("type") == "meta");
  // History, then live frames, contiguous.
  std::int64_t rows = 0;
  double last_t = -1;
  auto read_for = [&](std::chrono::milliseconds span) {
    const auto until = std::chrono::steady_clock::now() + span;
    while (std::chrono::steady_clock::now() < until) {
      std::string text;
      if (!ws.TryRead(std::chrono::milliseconds(50), text)) continue;
      const json m = json::parse(text);
      if (m.at("type") != "frames") continue;
      CHECK(m.at("first_index").get<std::int64_t>() == rows);
      rows += static_cast<std::int64_t>(m.at("rows").size());
      last_t = m.at("rows").back().at(0).get<double>();
    }
  };
  read_for(std::chrono::milliseconds(1200));
  CHECK(rows > 10);
  CHECK(last_t > 0.5);

  // A pace command sent to a reaches the run on b.
  ws.Write(R"({"type":"pace","speed":4})");
  const auto sent = std::chrono::steady_clock::now();
  double applied_s = -1;
  while (std::chrono::steady_clock::now() - sent < std::chrono::seconds(5)) {
    if (cb.Get("/api/runs/" + id).json().at("speed") == 4.0) {
      applied_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  CHECK(applied_s >= 0);
  CHECK(applied_s < 1.0);  // the target is 100 ms (BENCHMARKS.md); bounded loosely here
  const double t_before = last_t;
  read_for(std::chrono::milliseconds(1000));
  CHECK(last_t - t_before > 2.0);  // 4 simulated s per wall s, nominally

  // A cancel sent to a ends the run on b; a's viewer gets the end.
  REQUIRE(ca.Post("/api/runs/" + id + "/cancel", "").status < 300);
  json end;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline && end.is_null()) {
    std::string text;
    if (!ws.TryRead(std::chrono::milliseconds(100), text)) continue;
    const json m = json::parse(text);
    if (m.at("type") == "frames") {
      CHECK(m.at("first_index").get<std::int64_t>() == rows);
      rows += static_cast<std::int64_t>(m.at("rows").size());
    }
    if (m.at("type") == "end") end = m;
  }
  REQUIRE(!end.is_null());
  CHECK(end.at("status") == "cancelled");
  const json stored = ca.Get("/api/runs/" + id).json();
  CHECK(stored.at("status") == "cancelled");
  CHECK(stored.at("samples").get<std::int64_t>() == rows);  // every stored row was relayed
}

TEST_CASE("replicas on PostgreSQL: a viewer of a run whose replica dies gets its end, never two "
          "executions joined",
          "[replicas][postgres][ws][crash]") {
  TwoReplicas replicas;
  ServerBinary& a = replicas.a;
  ServerBinary& b = replicas.b;
  const rollout::test::TempDatabase& db = replicas.db;
  HttpClient ca(a.port()), cb(b.port());
  // A batch run of 200 001 rows on b: it goes back to the queue when b dies (run_claims.h).
  auto submitted = cb.Post("/api/runs", R"({"scenario":"unicycle.straight","duration":200,
                                            "params":{"output_dt":0.001}})");
  REQUIRE(submitted.status == 202);
  const std::string id = submitted.json().at("id");

  WsClient ws(a.port());
  REQUIRE(ws.Connect("/api/runs/" + id + "/stream") == 101);
  std::int64_t rows = 0;
  json end;
  // Reads a's relay: contiguous frames, until `end` or the deadline.
  auto read_until = [&](auto done, std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline && end.is_null() && !done()) {
      std::string text;
      if (!ws.TryRead(std::chrono::milliseconds(20), text)) continue;
      const json m = json::parse(text);
      if (m.at("type") == "frames") {
        CHECK(m.at("first_index").get<std::int64_t>() == rows);
        rows += static_cast<std::int64_t>(m.at("rows").size());
      }
      if (m.at("type") == "end") end = m;
    }
  };
  read_until([&] { return rows >= 1000; }, std::chrono::seconds(30));
  REQUIRE(end.is_null());
  REQUIRE(rows >= 1000);
  REQUIRE(b.Signal(SIGKILL, std::chrono::seconds(10)));
  const std::int64_t relayed_before_kill = rows;

  // Within about a lease and a half, a hands the run back, and the relay ends.
  read_until([] { return false; }, std::chrono::seconds(30));
  REQUIRE(!end.is_null());
  CHECK(end.at("status") == "queued");
  CHECK(rows >= relayed_before_kill);

  // a runs it again from the start, to its end: one execution's rows, two claims.
  json stored;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    stored = ca.Get("/api/runs/" + id).json();
    if (stored.at("status") == "succeeded") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  REQUIRE(stored.at("status") == "succeeded");
  CHECK(stored.at("samples").get<std::int64_t>() == 200001);
  CHECK(Count(db.uri(), "SELECT COUNT(*) FROM run_claims c JOIN runs r ON r.seq = c.run_seq "
                        "WHERE r.id = '" + id + "'") == 2);
  CHECK(Count(db.uri(), "SELECT COALESCE(SUM(c.n_rows), 0) FROM sample_chunks c JOIN runs r ON "
                        "r.seq = c.run_seq WHERE r.id = '" + id + "'") == 200001);
}
