// kill -9 of the real rollout-server with runs queued and running, then a restart on the same
// database: every accepted run is there, the queued ones run to the end, the running one is
// `interrupted` with its flushed samples kept, and PRAGMA integrity_check is ok.
#include <catch2/catch.hpp>

#include <csignal>
#include <filesystem>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "http_client.h"
#include "server/store/sqlite_run_store.h"
#include "stream_reader.h"
#include "test_server.h"
#include "rollout_build_paths.h"

extern char** environ;

using namespace rollout::testing;

namespace {

// The real binary, started with --port 0; its first stdout line tells the port.
class ServerProcess {
 public:
  ServerProcess(const std::string& db, const std::string& web) {
    const std::string binary = std::string(ROLLOUT_BINARY_DIR) + "/server/rollout-server";
    REQUIRE(std::filesystem::exists(binary));
    int out[2];
    REQUIRE(pipe(out) == 0);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    std::vector<std::string> args = {binary, "--host", "127.0.0.1", "--port", "0", "--db", db,
                                     "--web", web, "--workers", "1", "--live-workers", "1"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    REQUIRE(posix_spawn(&pid_, binary.c_str(), &actions, nullptr, argv.data(), environ) == 0);
    posix_spawn_file_actions_destroy(&actions);
    close(out[1]);
    // "rollout-server listening on http://127.0.0.1:PORT\n"
    std::string line;
    char c;
    while (read(out[0], &c, 1) == 1 && c != '\n') line += c;
    close(out[0]);
    const auto colon = line.rfind(':');
    REQUIRE(colon != std::string::npos);
    port_ = static_cast<unsigned short>(std::stoi(line.substr(colon + 1)));
  }
  ~ServerProcess() {
    if (pid_ > 0) Kill();
  }
  void Kill() {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  unsigned short port() const { return port_; }

 private:
  pid_t pid_ = -1;
  unsigned short port_ = 0;
};

}  // namespace

TEST_CASE("kill -9 with runs queued and running, restart: nothing accepted is lost",
          "[http][crash]") {
  TempDir dir;
  const std::string db = (dir.path() / "data" / "rollout.db").string();
  const std::string web = (dir.path() / "web").string();
  std::string running_id;
  std::vector<std::string> queued_ids;
  {
    ServerProcess process(db, web);
    HttpClient client(process.port());
    REQUIRE(client.Get("/api/health").status == 200);
    // One live worker: a slow live run occupies it, the live runs behind it stay queued (live
    // runs never hold a batch worker, so queued batch runs would start at once).
    auto live = client.Post(
        "/api/runs", R"({"scenario":"ball_plate.position","mode":"live","speed":1,"duration":60})");
    REQUIRE(live.status == 202);
    running_id = live.json().at("id");
    for (int i = 0; i < 4; ++i) {
      auto r = client.Post(
          "/api/runs",
          R"({"scenario":"ball_plate.position","mode":"live","speed":100,"duration":1})");
      REQUIRE(r.status == 202);
      queued_ids.push_back(r.json().at("id"));
    }
    // Wait until the live run has stored some batches.
    for (int i = 0; i < 300; ++i) {
      if (client.Get("/api/runs/" + running_id).json().at("samples").get<int>() > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    REQUIRE(client.Get("/api/runs/" + running_id).json().at("status") == "running");
    for (const auto& id : queued_ids) {
      CHECK(client.Get("/api/runs/" + id).json().at("status") == "queued");
    }
    process.Kill();
  }

  // Restart (in-process this time) on the same file.
  auto config = TestConfig(dir);
  config.db = db;
  TestServer server(config);
  HttpClient client(server.port());
  const auto interrupted = client.Get("/api/runs/" + running_id).json();
  CHECK(interrupted.at("status") == "interrupted");
  CHECK(interrupted.at("samples").get<int>() > 0);
  CHECK(RowsOf(client.Get("/api/runs/" + running_id + "/samples").json()).size() ==
        interrupted.at("samples").get<size_t>());
  for (const auto& id : queued_ids) {
    INFO(id);
    const auto run = WaitFinished(client, id);
    CHECK(run.at("status") == "succeeded");
    CHECK(run.at("samples").get<int>() > 0);
  }
  auto integrity = server.server().service().store().IntegrityCheck();
  REQUIRE(integrity.ok());
  CHECK(*integrity == "ok");
}
