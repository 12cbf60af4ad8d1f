#include "server/store/postgres_ping.h"

#include <poll.h>

#include <memory>
#include <string>

#include <libpq-fe.h>

namespace rollout::server {
namespace {

using Clock = std::chrono::steady_clock;

struct PgConnCloser {
  void operator()(PGconn* c) const { PQfinish(c); }
};
struct PgResultClearer {
  void operator()(PGresult* r) const { PQclear(r); }
};
using Conn = std::unique_ptr<PGconn, PgConnCloser>;
using Result = std::unique_ptr<PGresult, PgResultClearer>;

// libpq's message without its trailing newline, and without the password.
std::string Reason(PGconn* c, const DbUri& uri) {
  std::string m = c != nullptr ? PQerrorMessage(c) : "out of memory";
  while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
  return uri.Scrub(m);
}

// Waits until the connection's socket is readable (or writable) or the deadline passes.
bool WaitFor(PGconn* c, bool write, Clock::time_point until) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
  if (left.count() <= 0) return false;
  pollfd p{PQsocket(c), static_cast<short>(write ? POLLOUT : POLLIN), 0};
  return poll(&p, 1, static_cast<int>(left.count())) > 0;
}

ServiceError Unreachable(const std::string& reason) {
  return ServiceError::Unavailable("store: ping: " + reason);
}

}  // namespace

ServiceResult<Done> PingPostgres(const DbUri& uri, std::chrono::milliseconds deadline) {
  const Clock::time_point until = Clock::now() + deadline;
  const std::string late =
      "the database did not answer within " + std::to_string(deadline.count()) + " ms";
  Conn c(PQconnectStart(uri.target.c_str()));
  if (!c || PQstatus(c.get()) == CONNECTION_BAD) return Unreachable(Reason(c.get(), uri));
  // 34.1: poll as PQconnectPoll asks, starting as if it had said "writing".
  for (PostgresPollingStatusType s = PGRES_POLLING_WRITING; s != PGRES_POLLING_OK;) {
    if (s == PGRES_POLLING_FAILED) return Unreachable(Reason(c.get(), uri));
    if (!WaitFor(c.get(), s == PGRES_POLLING_WRITING, until)) return Unreachable(late);
    s = PQconnectPoll(c.get());
  }
  if (PQsetnonblocking(c.get(), 1) != 0 || PQsendQuery(c.get(), "SELECT 1") != 1) {
    return Unreachable(Reason(c.get(), uri));
  }
  for (int f; (f = PQflush(c.get())) != 0;) {
    if (f < 0) return Unreachable(Reason(c.get(), uri));
    if (!WaitFor(c.get(), true, until)) return Unreachable(late);
  }
  for (;;) {
    if (PQconsumeInput(c.get()) != 1) return Unreachable(Reason(c.get(), uri));
    if (!PQisBusy(c.get())) break;
    if (!WaitFor(c.get(), false, until)) return Unreachable(late);
  }
  Result r(PQgetResult(c.get()));
  if (!r || PQresultStatus(r.get()) != PGRES_TUPLES_OK) return Unreachable(Reason(c.get(), uri));
  return Done{};
}

}  // namespace rollout::server
