#pragma once
// The tests' real PostgreSQL server (tests/support/pg_temp.sh) and a fresh database on it per test.
//
// One server per test binary run: CTest starts it once for all test cases (the fixture in
// tests/CMakeLists.txt) and passes its URI in ROLLOUT_TEST_PG; a test binary run by hand without
// that variable starts its own on first use, in a folder of its own, and a reaper process stops it
// and removes the folder when the binary exits, however it exits (the reaper waits for the end of
// a pipe that only this process holds open). A server that cannot start is an exception naming
// the reason, so the test using it fails; none is skipped.
#include <pqxx/pqxx>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "rollout_build_paths.h"

extern char** environ;

namespace rollout::test {

class PostgresServer {
 public:
  // The server of this process: ROLLOUT_TEST_PG's, or one started now (throws if it cannot).
  static PostgresServer& Shared() {
    static PostgresServer server;
    return server;
  }
  // A URI of database `rollout_test` as the superuser `rollout`.
  const std::string& admin_uri() const { return uri_; }
  // The URI of another database on the same server (the same host and user).
  std::string UriOf(const std::string& database) const {
    const auto slash = uri_.find("@/");
    const auto query = uri_.find('?');
    return uri_.substr(0, slash + 2) + database +
           (query == std::string::npos ? std::string() : uri_.substr(query));
  }

  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;
  ~PostgresServer() {
    if (reaper_pipe_ < 0) return;
    close(reaper_pipe_);  // the reaper's cue: stop the server, remove the folder
    int status = 0;
    waitpid(reaper_, &status, 0);
  }

 private:
  PostgresServer() {
    if (const char* uri = std::getenv("ROLLOUT_TEST_PG"); uri != nullptr && *uri != '\0') {
      uri_ = uri;
      return;
    }
    std::random_device rd;
    const std::string dir = "/tmp/rollout-pg-" + std::to_string(getpid()) + "-" +
                            std::to_string(rd() % 1000000);
    const std::string script = std::string(ROLLOUT_SOURCE_DIR) + "/tests/support/pg_temp.sh";
    const std::string log = dir + ".log";
    const std::string command = "bash '" + script + "' start '" + dir + "' 2>'" + log + "'";
    FILE* out = popen(command.c_str(), "r");
    if (out == nullptr) throw std::runtime_error("cannot run " + script);
    std::array<char, 512> buf{};
    std::string text;
    while (std::fgets(buf.data(), static_cast<int>(buf.size()), out) != nullptr) text += buf.data();
    const int rc = pclose(out);
    if (rc != 0 || text.empty()) {
      std::string reason;
      if (FILE* f = std::fopen(log.c_str(), "r")) {
        while (std::fgets(buf.data(), static_cast<int>(buf.size()), f) != nullptr) reason += buf.data();
        std::fclose(f);
      }
      std::remove(log.c_str());
      throw std::runtime_error("the test PostgreSQL server did not start: " + reason);
    }
    std::remove(log.c_str());
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    uri_ = text;
    StartReaper(script, dir);
  }

  // `sh -c 'cat >/dev/null; exec bash pg_temp.sh stop DIR'` with its stdin the read end of a pipe
  // whose write end (close-on-exec, so no other child inherits it) only this process holds.
  void StartReaper(const std::string& script, const std::string& dir) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
    std::string sh = "/bin/sh";
    std::string c = "-c";
    std::string body = "cat >/dev/null; exec bash \"$0\" stop \"$1\" >/dev/null 2>&1";
    std::string arg0 = script;
    std::string arg1 = dir;
    char* argv[] = {sh.data(), c.data(), body.data(), arg0.data(), arg1.data(), nullptr};
    const int rc = posix_spawn(&reaper_, sh.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[0]);
    if (rc != 0) {
      close(fds[1]);
      std::system(("bash '" + script + "' stop '" + dir + "'").c_str());
      throw std::runtime_error("cannot start the PostgreSQL reaper");
    }
    reaper_pipe_ = fds[1];
  }

  std::string uri_;
  pid_t reaper_ = -1;
  int reaper_pipe_ = -1;
};

// A new empty database on the shared server for one test, dropped (with its connections) when the
// test ends.
class TempDatabase {
 public:
  TempDatabase() : server_(PostgresServer::Shared()) {
    std::random_device rd;
    name_ = "t_" + std::to_string(getpid()) + "_" + std::to_string(rd()) + std::to_string(rd() % 1000);
    pqxx::connection admin(server_.admin_uri());
    pqxx::nontransaction tx(admin);
    tx.exec("CREATE DATABASE " + tx.quote_name(name_));
  }
  ~TempDatabase() {
    try {
      pqxx::connection admin(server_.admin_uri());
      pqxx::nontransaction tx(admin);
      tx.exec("DROP DATABASE IF EXISTS " + tx.quote_name(name_) + " WITH (FORCE)");
    } catch (const std::exception&) {
      // The server is gone: the reaper or the CTest fixture removes everything anyway.
    }
  }
  TempDatabase(const TempDatabase&) = delete;
  TempDatabase& operator=(const TempDatabase&) = delete;

  const std::string& name() const { return name_; }
  std::string uri() const { return server_.UriOf(name_); }
  const PostgresServer& server() const { return server_; }

 private:
  PostgresServer& server_;
  std::string name_;
};

}  // namespace rollout::test
