#include "server/app/stale_replicas.h"

#include <cerrno>
#include <charconv>
#include <csignal>

#include <sys/types.h>

#include <spdlog/spdlog.h>

namespace rollout::server {

int ExpireDeadLocalReplicas(RunClaims& claims, const std::string& host, const std::string& self) {
  auto ids = claims.Replicas();
  if (!ids.ok()) return 0;
  const std::string prefix = host + ":";
  int expired = 0;
  for (const std::string& id : *ids) {
    if (id == self || id.compare(0, prefix.size(), prefix) != 0) continue;
    const char* b = id.data() + prefix.size();
    const char* e = id.data() + id.size();
    long pid = 0;
    const auto parsed = std::from_chars(b, e, pid);
    if (parsed.ec != std::errc() || parsed.ptr != e || pid <= 0) continue;
    if (kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    if (claims.Expire(id).ok()) {
      spdlog::info("replica {}: process {} is gone; its claims are taken back now", id, pid);
      ++expired;
    }
  }
  return expired;
}

}  // namespace rollout::server
