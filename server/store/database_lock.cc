#include "server/store/database_lock.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace rollout::server {
namespace {

// The PID text the holder wrote ("1234"), or "" if it has not written it yet.
std::string ReadHolder(int fd) {
  char buf[32] = {};
  const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
  std::string text = n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string();
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

}  // namespace

ServiceResult<DatabaseLock> DatabaseLock::Acquire(const std::string& db_path) {
  const std::string path = db_path + ".lock";
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
  }
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    return ServiceError::Unavailable("cannot open the lock file '" + path + "' of database '" +
                                     db_path + "': " + std::strerror(errno));
  }
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    std::string holder = err == EWOULDBLOCK ? ReadHolder(fd) : std::string();
    close(fd);
    if (err != EWOULDBLOCK) {
      return ServiceError::Unavailable("cannot lock '" + path + "' of database '" + db_path +
                                       "': " + std::strerror(err));
    }
    return ServiceError::Unavailable(
        "database '" + db_path + "' is in use by another rollout-server (" +
        (holder.empty() ? std::string("pid unknown") : "pid " + holder) + "; lock file " + path +
        "); stop that server or give this one another --db");
  }
  const std::string pid = std::to_string(getpid()) + "\n";
  if (ftruncate(fd, 0) != 0 ||
      pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The lock holds without the PID; a refused second server then says "pid unknown".
  }
  return DatabaseLock(path, fd);
}

DatabaseLock::DatabaseLock(DatabaseLock&& other) noexcept
    : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1)) {}

DatabaseLock& DatabaseLock::operator=(DatabaseLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) close(fd_);
    path_ = std::move(other.path_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

DatabaseLock::~DatabaseLock() {
  // Closing the descriptor releases the flock. The file stays: removing it would let a third
  // server lock a new file while a second still waits on the old one.
  if (fd_ >= 0) close(fd_);
}

}  // namespace rollout::server
