#pragma once
// Readiness in bounded time: does the PostgreSQL server answer a trivial query within a
// deadline? A pooled connection's query waits for as long as TCP does when the network drops
// its packets (minutes), and `/api/health` must answer a probe in seconds, on a network thread.
// So the ping opens a connection of its own with libpq's non-blocking calls (PostgreSQL manual,
// 34.1 PQconnectStart / PQconnectPoll, 34.4 PQsendQuery / PQconsumeInput / PQisBusy), and each
// wait is a poll() bounded by the time left. Nothing outlives the call.
#include <chrono>

#include "server/store/db_uri.h"
#include "server/store/service_result.h"

namespace rollout::server {

// Done, or kUnavailable naming the reason (libpq's message, or "no answer within N ms"),
// never the password.
ServiceResult<Done> PingPostgres(const DbUri& uri, std::chrono::milliseconds deadline);

}  // namespace rollout::server
