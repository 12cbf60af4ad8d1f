#include "server/handlers/service_problem.h"

namespace rollout::server::handlers {

net::Problem ToProblem(const ServiceError& error) {
  net::ProblemKind kind = net::ProblemKind::kInternal;
  switch (error.kind) {
    case ServiceError::Kind::kInvalid: kind = net::ProblemKind::kInvalid; break;
    case ServiceError::Kind::kNotFound: kind = net::ProblemKind::kNotFound; break;
    case ServiceError::Kind::kConflict: kind = net::ProblemKind::kConflict; break;
    case ServiceError::Kind::kQueueFull: kind = net::ProblemKind::kQueueFull; break;
    case ServiceError::Kind::kUnavailable: kind = net::ProblemKind::kUnavailable; break;
    case ServiceError::Kind::kInternal: kind = net::ProblemKind::kInternal; break;
  }
  std::vector<api::FieldError> errors;
  errors.reserve(error.errors.size());
  for (const FieldError& e : error.errors) errors.push_back({e.pointer, e.message});
  net::Problem problem = net::MakeProblem(kind, error.message, std::move(errors));
  if (kind == net::ProblemKind::kQueueFull || kind == net::ProblemKind::kUnavailable) {
    problem.headers.emplace_back(net::http::field::retry_after, "1");
  }
  return problem;
}

}  // namespace rollout::server::handlers
