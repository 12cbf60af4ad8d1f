#pragma once
// RFC 9457 problem details (application/problem+json): {type, title, status, detail, errors}.
// HTTP status codes of errors are chosen HERE and nowhere else (STYLE.md 3): code elsewhere names
// a ProblemKind.
#include <string>
#include <utility>
#include <vector>

#include "rollout/api/codec.h"
#include "rollout/api/json_parse.h"
#include "server/net/beast.h"

namespace rollout::server::net {

enum class ProblemKind {
  kMalformed,          // 400: not parseable (JSON syntax, bad request target, bad HTTP)
  kUnauthorized,       // 401: a state-changing request without the bearer token
  kForbidden,          // 403: a WebSocket or state-changing request from a foreign Origin
  kNotFound,           // 404
  kMethodNotAllowed,   // 405 (with Allow)
  kConflict,           // 409: e.g. cancel a finished run
  kPayloadTooLarge,    // 413: body over the limit
  kUnsupportedMedia,   // 415: a body that is not application/json
  kMisdirected,        // 421: a Host header not in the allow-list (DNS rebinding)
  kInvalid,            // 422: a valid document with invalid content (pointers in `errors`)
  kUpgradeRequired,    // 426: a plain GET on a WebSocket endpoint
  kHeadersTooLarge,    // 431
  kQueueFull,          // 429: the job queue is full (Retry-After)
  kNotImplemented,     // 501: a Transfer-Encoding other than chunked (RFC 9112 6.1)
  kUnavailable,        // 503: the store cannot write, too many subscribers
  kInternal,           // 500: a broken invariant; never for bad input
};

http::status StatusOf(ProblemKind kind);
const char* TitleOf(ProblemKind kind);
const char* SlugOf(ProblemKind kind);  // the `type` is "urn:rollout:problem:<slug>"

struct Problem {
  ProblemKind kind = ProblemKind::kInternal;
  std::string detail;                   // one human sentence
  std::vector<api::FieldError> errors;  // JSON pointers into the request (or "/<query name>")
  std::vector<std::pair<http::field, std::string>> headers;  // e.g. Allow, Retry-After

  api::Json ToJson() const;
};

inline Problem MakeProblem(ProblemKind kind, std::string detail,
                           std::vector<api::FieldError> errors = {}) {
  return Problem{kind, std::move(detail), std::move(errors), {}};
}

// 400 for a document api::ParseJson refused (syntax, nesting depth, duplicate key), naming the
// reason and, where there is one, the pointer.
Problem JsonProblem(const api::JsonParseError& error);

// The problem as an HTTP response for a request of `version` with keep-alive `keep_alive`.
StringResponse ProblemResponse(const Problem& problem, unsigned version, bool keep_alive);

}  // namespace rollout::server::net
