#pragma once
// The real rollout-server binary as a child process, for tests of what only a process shows:
// start-up refusals (exit code, stderr), SIGTERM, a full disk. Started with --port 0; its first
// stdout line tells the port. Every wait is bounded.
#include <chrono>
#include <csignal>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include "rollout_build_paths.h"

extern char** environ;

namespace rollout::testing {

class ServerBinary {
 public:
  // Starts `rollout-server --host 127.0.0.1 --port 0 --db DB --web WEB ARGS...` and waits up to
  // `timeout` for its "listening" line. If the process exits first, started() is false and
  // exit_code()/stderr_text() say why.
  ServerBinary(const std::string& db, const std::string& web, std::vector<std::string> args = {},
               std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    const std::string binary = std::string(ROLLOUT_BINARY_DIR) + "/server/rollout-server";
    if (!std::filesystem::exists(binary)) throw std::runtime_error("no binary " + binary);
    int out[2];
    int err[2];
    if (pipe(out) != 0 || pipe(err) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, err[1], STDERR_FILENO);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    posix_spawn_file_actions_addclose(&actions, err[0]);
    std::vector<std::string> all = {binary, "--host", "127.0.0.1", "--port", "0", "--db", db,
                                    "--web", web, "--workers", "2"};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, binary.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(out[1]);
    close(err[1]);
    if (rc != 0) throw std::runtime_error("posix_spawn failed");
    out_ = out[0];
    err_ = err[0];
    // The server logs to stderr: read as it comes, so a chatty server never blocks on a full
    // pipe (64 KiB) however long the test runs. EOF when the process exits.
    stderr_reader_ = std::thread([this] {
      char buf[4096];
      while (true) {
        const ssize_t n = read(err_, buf, sizeof buf);
        if (n <= 0) break;
        std::lock_guard lock(stderr_mutex_);
        stderr_.append(buf, static_cast<size_t>(n));
      }
    });
    // "rollout-server listening on http://127.0.0.1:PORT\n"
    std::string line;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{out_, POLLIN, 0};
      if (poll(&p, 1, 50) <= 0) continue;
      char c;
      if (read(out_, &c, 1) != 1) break;  // EOF: the process exited
      if (c == '\n') break;
      line += c;
    }
    // Closed after the first line: the server ignores SIGPIPE, so its later log lines cannot
    // block on a pipe nobody reads.
    close(out_);
    out_ = -1;
    const auto colon = line.rfind(':');
    if (line.find("listening") != std::string::npos && colon != std::string::npos) {
      port_ = static_cast<unsigned short>(std::stoi(line.substr(colon + 1)));
    } else {
      WaitExit(timeout);
    }
  }
  ~ServerBinary() {
    if (running()) {
      kill(pid_, SIGKILL);
      WaitExit(std::chrono::seconds(10));
    }
    if (out_ >= 0) close(out_);
    if (stderr_reader_.joinable()) stderr_reader_.join();
    if (err_ >= 0) close(err_);
  }
  ServerBinary(const ServerBinary&) = delete;
  ServerBinary& operator=(const ServerBinary&) = delete;

  bool started() const { return port_ != 0; }
  unsigned short port() const { return port_; }
  pid_t pid() const { return pid_; }
  bool running() const { return !exit_code_.has_value(); }

  // Sends `signal` and waits up to `timeout` for the exit: the seconds it took, or nullopt if it
  // is still running (then it is killed by the destructor).
  std::optional<double> Signal(int signal, std::chrono::milliseconds timeout) {
    const auto start = std::chrono::steady_clock::now();
    kill(pid_, signal);
    if (!WaitExit(timeout)) return std::nullopt;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  // The exit status (128 + signal for a signal), once the process has exited.
  std::optional<int> exit_code() const { return exit_code_; }
  // Everything the process wrote to stderr so far (all of it once it has exited).
  std::string stderr_text() {
    if (exit_code_ && stderr_reader_.joinable()) stderr_reader_.join();
    std::lock_guard lock(stderr_mutex_);
    return stderr_;
  }

 private:
  bool WaitExit(std::chrono::milliseconds timeout) {
    if (exit_code_) return true;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return true;
      }
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  pid_t pid_ = -1;
  int out_ = -1;
  int err_ = -1;
  unsigned short port_ = 0;
  std::optional<int> exit_code_;
  std::mutex stderr_mutex_;
  std::string stderr_;  // guarded by stderr_mutex_
  std::thread stderr_reader_;
};

}  // namespace rollout::testing
