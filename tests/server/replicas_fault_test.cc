// Two replicas while their PostgreSQL server crashes and comes back, under load (a PostgreSQL
// server of this test's own, so that stopping it disturbs no other test): while it is down,
// requests get 503 problem+json and the health probe says unavailable; once it is back, every
// run that was accepted is stored with a final status (the ones the outage stopped `failed`
// with the store's reason, none left queued or running), the replicas did not expire each other,
// a study finishes, and new runs succeed.
#include <catch2/catch.hpp>

#include <pqxx/pqxx>

#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "http_client.h"
#include "rollout_build_paths.h"
#include "server_binary.h"
#include "temp_dir.h"

using namespace rollout::testing;
using nlohmann::json;

namespace {

// A PostgreSQL server of its own (tests/support/pg_temp.sh), halted and resumed at will.
class OwnPostgres {
 public:
  OwnPostgres() {
    std::random_device rd;
    dir_ = "/tmp/rollout-pgf-" + std::to_string(getpid()) + "-" + std::to_string(rd() % 100000);
    uri_ = Script("start");
    while (!uri_.empty() && uri_.back() == '\n') uri_.pop_back();
    if (uri_.empty()) throw std::runtime_error("the fault test's PostgreSQL did not start");
  }
  ~OwnPostgres() { Script("stop"); }
  const std::string& uri() const { return uri_; }
  void Halt() { Script("halt"); }
  void Resume() { Script("resume"); }

 private:
  std::string Script(const std::string& command) {
    const std::string line = "bash '" + std::string(ROLLOUT_SOURCE_DIR) +
                             "/tests/support/pg_temp.sh' " + command + " '" + dir_ + "'";
    FILE* out = popen(line.c_str(), "r");
    if (out == nullptr) return {};
    std::string text;
    char buf[512];
    while (std::fgets(buf, sizeof buf, out) != nullptr) text += buf;
    pclose(out);
    return text;
  }
  std::string dir_;
  std::string uri_;
};

// A count from the database; -1 while it cannot be reached.
std::int64_t CountIn(const std::string& uri, const std::string& sql) {
  try {
    pqxx::connection c(uri);
    pqxx::nontransaction q(c);
    return q.exec1(sql)[0].as<std::int64_t>();
  } catch (const std::exception&) {
    return -1;
  }
}

double Metric(unsigned short port, const std::string& name) {
  HttpClient client(port);
  const std::string text = client.Get("/metrics").body;
  const std::size_t at = text.find("\n" + name + " ");
  return at == std::string::npos ? -1 : std::stod(text.substr(at + name.size() + 2));
}

}  // namespace

TEST_CASE("replicas on PostgreSQL: the database crashes and comes back under load, nothing lost",
          "[replicas][postgres][crash]") {
  rollout::test::TempDir dir;
  OwnPostgres pg;
  const std::vector<std::string> lease = {"--lease-s", "1"};
  std::vector<std::string> a1 = {"--replica-id", "f1"}, a2 = {"--replica-id", "f2"};
  a1.insert(a1.end(), lease.begin(), lease.end());
  a2.insert(a2.end(), lease.begin(), lease.end());
  ServerBinary r1(pg.uri(), dir.file("web"), a1);
  ServerBinary r2(pg.uri(), dir.file("web"), a2);
  REQUIRE(r1.started());
  REQUIRE(r2.started());

  std::set<std::string> accepted;
  {
    HttpClient c1(r1.port()), c2(r2.port());
    for (int i = 0; i < 160; ++i) {
      auto r = (i % 2 ? c2 : c1).Post("/api/runs", R"({"scenario":"ball_plate.simultaneous"})");
      REQUIRE(r.status == 202);
      accepted.insert(r.json().at("id").get<std::string>());
    }
  }
  std::string study_id;
  {
    HttpClient c1(r1.port());
    auto s = c1.Post("/api/studies", R"({"scenario":"unicycle.circle_start","keep":"summary",
        "vary":{"grid":[{"param":"t_f","range":{"from":1,"to":3,"steps":40}}]}})");
    REQUIRE(s.status == 202);
    study_id = s.json().at("id");
  }
  for (int i = 0; i < 2000; ++i) {
    if (CountIn(pg.uri(), "SELECT COUNT(*) FROM runs WHERE status = 'succeeded'") >= 30) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

  pg.Halt();
  {
    HttpClient c1(r1.port());
    auto health = c1.Get("/api/health");
    CHECK(health.status == 503);
    CHECK(health.json().at("status") == "unavailable");
    auto submit = c1.Post("/api/runs", R"({"scenario":"unicycle.straight"})");
    CHECK(submit.status == 503);
    CHECK(submit.header("content-type") == "application/problem+json");
    auto list = c1.Get("/api/runs");
    CHECK(list.status == 503);
    CHECK(list.header("content-type") == "application/problem+json");
  }
  // Longer than the lease: every replica's lease runs out while the database is down.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  pg.Resume();

  // Every accepted run ends with a final status, stored.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  std::int64_t unfinished = -1;
  while (std::chrono::steady_clock::now() < deadline) {
    unfinished = CountIn(pg.uri(), "SELECT COUNT(*) FROM runs WHERE status IN ('queued', 'running')");
    if (unfinished == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  CHECK(unfinished == 0);
  pqxx::connection c(pg.uri());
  pqxx::nontransaction q(c);
  std::set<std::string> stored;
  for (const auto& row : q.exec("SELECT id FROM runs WHERE study_id IS NULL")) {
    stored.insert(row[0].as<std::string>());
  }
  CHECK(stored == accepted);
  const std::int64_t succeeded = q.exec1(
      "SELECT COUNT(*) FROM runs WHERE study_id IS NULL AND status = 'succeeded'")[0].as<std::int64_t>();
  const std::int64_t failed_by_store = q.exec1(
      "SELECT COUNT(*) FROM runs WHERE study_id IS NULL AND status = 'failed' AND "
      "error::jsonb ->> 'code' = 'store'")[0].as<std::int64_t>();
  CHECK(succeeded + failed_by_store == 160);
  CHECK(succeeded >= 30);
  // The replicas renewed before sweeping: neither expired the other.
  CHECK(Metric(r1.port(), "rollout_lease_expiries_total") == 0);
  CHECK(Metric(r2.port(), "rollout_lease_expiries_total") == 0);

  // The study's members that could not start waited for the database; the study finishes.
  HttpClient c1(r1.port());
  json study;
  for (int i = 0; i < 600; ++i) {
    study = c1.Get("/api/studies/" + study_id).json();
    if (study.at("status") != "running" && study.at("status") != "queued") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (study.at("status") == "running") {
    // What the study waits for, to tell a lost notice from a run nobody executes.
    std::string waiting;
    for (const auto& row : q.exec("SELECT id, status, COALESCE(owner, '-') FROM runs WHERE "
                                  "study_id IS NOT NULL AND status IN ('queued', 'running')")) {
      waiting += row[0].as<std::string>() + " " + row[1].as<std::string>() + " " +
                 row[2].as<std::string>() + "\n";
    }
    UNSCOPED_INFO("member runs unfinished:\n" << waiting << "study: " << study.dump());
  }
  CHECK(study.at("status") != "running");
  CHECK(study.at("counts").at("succeeded").get<int>() + study.at("counts").at("failed").get<int>() ==
        40);
  // And new runs succeed on both.
  for (unsigned short port : {r1.port(), r2.port()}) {
    HttpClient client(port);
    CHECK(client.Get("/api/health").status == 200);
    auto r = client.Post("/api/runs", R"({"scenario":"unicycle.straight"})");
    REQUIRE(r.status == 202);
    const std::string id = r.json().at("id");
    std::string status;
    for (int i = 0; i < 400 && status != "succeeded"; ++i) {
      status = client.Get("/api/runs/" + id).json().at("status");
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    CHECK(status == "succeeded");
  }
  INFO("f1: " << r1.stderr_text() << "\nf2: " << r2.stderr_text());
}
