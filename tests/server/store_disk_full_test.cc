// The real rollout-server on a real 4 MB tmpfs (mount needs root, as CI runs): a run that fills
// the disk ends `failed` with the storage reason, every route keeps answering, the server gets
// its space back without a restart, and SIGTERM stops it within seconds.
#include <catch2/catch.hpp>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>

#include <sys/mount.h>

#include "http_client.h"
#include "server/store/sqlite_run_store.h"
#include "server_binary.h"
#include "stream_reader.h"
#include "temp_dir.h"

using namespace rollout::testing;

namespace {

// A tmpfs of `size` ("4m") mounted on `dir` for the scope; unmounted on every path out.
class TmpfsMount {
 public:
  TmpfsMount(const std::filesystem::path& dir, const std::string& size) : dir_(dir) {
    std::filesystem::create_directories(dir);
    mounted_ = mount("tmpfs", dir.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
    if (!mounted_) error_ = std::strerror(errno);
  }
  ~TmpfsMount() {
    if (mounted_) umount2(dir_.c_str(), MNT_DETACH);
  }
  TmpfsMount(const TmpfsMount&) = delete;
  TmpfsMount& operator=(const TmpfsMount&) = delete;
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }
  // Gives the file system a new size in place (its files stay).
  bool Resize(const std::string& size) {
    return mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT, ("size=" + size).c_str()) == 0;
  }

 private:
  std::filesystem::path dir_;
  bool mounted_ = false;
  std::string error_;
};

double MillisecondsOf(const std::function<void()>& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

TEST_CASE("regression: a full disk fails the run with the reason and the server stays up",
          "[store][fault][process]") {
  rollout::test::TempDir dir;
  const auto disk = dir.path() / "disk";
  TmpfsMount tmpfs(disk, "4m");
  INFO("mount -t tmpfs needs root (CI runs as root): " << tmpfs.error());
  REQUIRE(tmpfs.mounted());
  const std::string db = (disk / "x.db").string();
  {
    ServerBinary server(db, (dir.path() / "web").string());
    REQUIRE(server.started());
    HttpClient client(server.port());
    // ~100 MB of samples for a 4 MB disk.
    auto posted = client.Post("/api/runs",
                              R"({"scenario":"arm3.no_subtask","params":{"duration":100,"output_dt":1e-4}})");
    REQUIRE(posted.status == 202);
    const std::string id = posted.json().at("id");
    const auto failed = WaitFinished(client, id, std::chrono::seconds(60));
    CHECK(failed.at("status") == "failed");
    CHECK(failed.at("error").at("code") == "store");
    CHECK_THAT(failed.at("error").at("message").get<std::string>(),
               Catch::StartsWith("storage failed: database or disk is full"));
    const auto samples = failed.at("samples").get<std::int64_t>();
    CHECK(samples > 0);

    // Every route answers while the disk is full, and quickly (the worker is not stuck).
    unsigned health = 0;
    const double health_ms = MillisecondsOf([&] { health = client.Get("/api/health").status; });
    CHECK(health == 200);
    CHECK(health_ms < 500);
    CHECK(client.Get("/api/runs").status == 200);
    CHECK(client.Get("/api/runs/" + id).status == 200);
    auto stored = client.Get("/api/runs/" + id + "/samples?every=1000");
    CHECK(stored.status == 200);
    CHECK(RowsOf(stored.json()).size() == static_cast<size_t>((samples + 999) / 1000));

    // Space comes back: the same server runs the next run to the end.
    REQUIRE(tmpfs.Resize("64m"));
    auto next = client.Post("/api/runs",
                            R"({"scenario":"arm3.no_subtask","params":{"duration":1,"output_dt":1e-3}})");
    REQUIRE(next.status == 202);
    const auto done = WaitFinished(client, next.json().at("id"), std::chrono::seconds(60));
    CHECK(done.at("status") == "succeeded");
    CHECK(done.at("samples").get<int>() == 1001);

    const auto stopped_after = server.Signal(SIGTERM, std::chrono::seconds(10));
    REQUIRE(stopped_after.has_value());
    CHECK(*stopped_after < 5.0);
    CHECK(server.exit_code() == 0);
  }
  auto reopened = rollout::server::SqliteRunStore::Open(db);
  REQUIRE(reopened.ok());
  auto integrity = (*reopened)->IntegrityCheck();
  REQUIRE(integrity.ok());
  CHECK(*integrity == "ok");
}

TEST_CASE("regression: SIGTERM stops a server whose disk is full within seconds",
          "[store][fault][process]") {
  rollout::test::TempDir dir;
  const auto disk = dir.path() / "disk";
  TmpfsMount tmpfs(disk, "4m");
  INFO("mount -t tmpfs needs root (CI runs as root): " << tmpfs.error());
  REQUIRE(tmpfs.mounted());
  ServerBinary server((disk / "x.db").string(), (dir.path() / "web").string());
  REQUIRE(server.started());
  HttpClient client(server.port());
  auto posted = client.Post("/api/runs",
                            R"({"scenario":"arm3.no_subtask","params":{"duration":100,"output_dt":1e-4}})");
  REQUIRE(posted.status == 202);
  CHECK(WaitFinished(client, posted.json().at("id"), std::chrono::seconds(60)).at("status") ==
        "failed");
  const auto stopped_after = server.Signal(SIGTERM, std::chrono::seconds(10));
  REQUIRE(stopped_after.has_value());
  CHECK(*stopped_after < 5.0);
  CHECK(server.exit_code() == 0);
}
