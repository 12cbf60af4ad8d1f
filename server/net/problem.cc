#include "server/net/problem.h"

namespace rollout::server::net {

http::status StatusOf(ProblemKind kind) {
  switch (kind) {
    case ProblemKind::kMalformed: return http::status::bad_request;
    case ProblemKind::kUnauthorized: return http::status::unauthorized;
    case ProblemKind::kForbidden: return http::status::forbidden;
    case ProblemKind::kNotFound: return http::status::not_found;
    case ProblemKind::kMethodNotAllowed: return http::status::method_not_allowed;
    case ProblemKind::kConflict: return http::status::conflict;
    case ProblemKind::kPayloadTooLarge: return http::status::payload_too_large;
    case ProblemKind::kUnsupportedMedia: return http::status::unsupported_media_type;
    case ProblemKind::kMisdirected: return http::status::misdirected_request;
    case ProblemKind::kInvalid: return http::status::unprocessable_entity;
    case ProblemKind::kUpgradeRequired: return http::status::upgrade_required;
    case ProblemKind::kHeadersTooLarge: return http::status::request_header_fields_too_large;
    case ProblemKind::kQueueFull: return http::status::too_many_requests;
    case ProblemKind::kNotImplemented: return http::status::not_implemented;
    case ProblemKind::kUnavailable: return http::status::service_unavailable;
    case ProblemKind::kInternal: return http::status::internal_server_error;
  }
  return http::status::internal_server_error;
}

const char* TitleOf(ProblemKind kind) {
  switch (kind) {
    case ProblemKind::kMalformed: return "Malformed request";
    case ProblemKind::kUnauthorized: return "Bearer token required";
    case ProblemKind::kForbidden: return "Forbidden";
    case ProblemKind::kNotFound: return "Not found";
    case ProblemKind::kMethodNotAllowed: return "Method not allowed";
    case ProblemKind::kConflict: return "Conflict with the resource's state";
    case ProblemKind::kPayloadTooLarge: return "Request body too large";
    case ProblemKind::kUnsupportedMedia: return "Unsupported media type";
    case ProblemKind::kMisdirected: return "Host not served here";
    case ProblemKind::kInvalid: return "Invalid request";
    case ProblemKind::kUpgradeRequired: return "WebSocket upgrade required";
    case ProblemKind::kHeadersTooLarge: return "Request headers too large";
    case ProblemKind::kQueueFull: return "Run queue is full";
    case ProblemKind::kNotImplemented: return "Not implemented";
    case ProblemKind::kUnavailable: return "Service unavailable";
    case ProblemKind::kInternal: return "Internal error";
  }
  return "Internal error";
}

const char* SlugOf(ProblemKind kind) {
  switch (kind) {
    case ProblemKind::kMalformed: return "malformed";
    case ProblemKind::kUnauthorized: return "unauthorized";
    case ProblemKind::kForbidden: return "forbidden";
    case ProblemKind::kNotFound: return "not-found";
    case ProblemKind::kMethodNotAllowed: return "method-not-allowed";
    case ProblemKind::kConflict: return "conflict";
    case ProblemKind::kPayloadTooLarge: return "payload-too-large";
    case ProblemKind::kUnsupportedMedia: return "unsupported-media-type";
    case ProblemKind::kMisdirected: return "misdirected";
    case ProblemKind::kInvalid: return "invalid";
    case ProblemKind::kUpgradeRequired: return "upgrade-required";
    case ProblemKind::kHeadersTooLarge: return "headers-too-large";
    case ProblemKind::kQueueFull: return "queue-full";
    case ProblemKind::kNotImplemented: return "not-implemented";
    case ProblemKind::kUnavailable: return "unavailable";
    case ProblemKind::kInternal: return "internal";
  }
  return "internal";
}

api::Json Problem::ToJson() const {
  api::Json errs = api::Json::array();
  for (const auto& e : errors) errs.push_back({{"pointer", e.pointer}, {"message", e.message}});
  return {{"type", std::string("urn:rollout:problem:") + SlugOf(kind)},
          {"title", TitleOf(kind)},
          {"status", static_cast<unsigned>(StatusOf(kind))},
          {"detail", detail},
          {"errors", errs}};
}

Problem JsonProblem(const api::JsonParseError& error) {
  using Kind = api::JsonParseError::Kind;
  switch (error.kind) {
    case Kind::kTooDeep:
      return MakeProblem(ProblemKind::kMalformed, "the body is refused: " + error.message,
                         {{error.pointer, error.message}});
    case Kind::kDuplicateKey:
      return MakeProblem(ProblemKind::kMalformed,
                         "the body is refused: " + error.message + " at " + error.pointer,
                         {{error.pointer, error.message}});
    case Kind::kSyntax:
      break;
  }
  return MakeProblem(ProblemKind::kMalformed,
                     "the body is not valid JSON (at byte " + std::to_string(error.byte) +
                         "): " + error.message,
                     {{"", "malformed JSON"}});
}

StringResponse ProblemResponse(const Problem& problem, unsigned version, bool keep_alive) {
  StringResponse res{StatusOf(problem.kind), version};
  res.set(http::field::content_type, "application/problem+json");
  res.set(http::field::cache_control, "no-store");
  for (const auto& [field, value] : problem.headers) res.set(field, value);
  // Invalid UTF-8 echoed from a request (e.g. in an id) must not make dump() throw.
  res.body() = problem.ToJson().dump(-1, ' ', false, api::Json::error_handler_t::replace);
  res.keep_alive(keep_alive);
  res.prepare_payload();
  return res;
}

}  // namespace rollout::server::net
