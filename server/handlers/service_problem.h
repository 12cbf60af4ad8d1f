#pragma once
// ServiceError (the domain's failure) -> Problem (the wire's). The kinds map one to one; the
// status codes themselves are chosen in net/problem.cc.
#include "server/net/problem.h"
#include "server/store/service_result.h"

namespace rollout::server::handlers {

net::Problem ToProblem(const ServiceError& error);

}  // namespace rollout::server::handlers
