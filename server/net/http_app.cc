#include "server/net/http_app.h"

#include <algorithm>
#include <cctype>
#include <exception>

#include <spdlog/spdlog.h>

namespace rollout::server::net {
namespace {

Problem WithHeader(Problem p, http::field field, std::string value) {
  p.headers.emplace_back(field, std::move(value));
  return p;
}

Problem Unauthorized() {
  return WithHeader(MakeProblem(ProblemKind::kUnauthorized,
                                "this request changes state and needs 'Authorization: Bearer "
                                "<token>' (the server runs with --token)"),
                    http::field::www_authenticate, "Bearer realm=\"rollout\"");
}

Problem MethodNotAllowed(std::vector<http::verb> allowed) {
  // Every GET route answers HEAD too (Route).
  if (std::find(allowed.begin(), allowed.end(), http::verb::get) != allowed.end() &&
      std::find(allowed.begin(), allowed.end(), http::verb::head) == allowed.end()) {
    allowed.push_back(http::verb::head);
  }
  const std::string allow = Router<HttpHandler>::AllowHeader(allowed);
  return WithHeader(
      MakeProblem(ProblemKind::kMethodNotAllowed, "this resource allows " + allow + " only"),
      http::field::allow, allow);
}

// RFC 9112 6.1: the only transfer coding this server decodes is chunked, and it must be the
// only one. Any other (identity, gzip, "gzip, chunked") would leave the body's end unknown or
// wrong, and the bytes after it would be read as the next request (smuggling): the request is
// refused and the connection closed. HTTP/1.0 has no Transfer-Encoding (RFC 9112 6.1: such a
// message is faulty).
std::optional<Problem> TransferEncodingProblem(const Request& request) {
  const auto [first, last] = request.equal_range(http::field::transfer_encoding);
  if (first == last) return std::nullopt;
  std::string codings;
  int fields = 0;
  for (auto it = first; it != last; ++it, ++fields) {
    if (!codings.empty()) codings += ", ";
    codings += std::string(it->value());
  }
  if (request.version() < 11) {
    return MakeProblem(ProblemKind::kMalformed, "Transfer-Encoding in an HTTP/1.0 request");
  }
  std::string lower;
  for (char c : codings) {
    if (c == ' ' || c == '\t') continue;
    lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  if (fields == 1 && lower == "chunked") return std::nullopt;
  return MakeProblem(ProblemKind::kNotImplemented,
                     "Transfer-Encoding '" + codings +
                         "' is not supported: only 'chunked' alone (RFC 9112 section 6.1)");
}

Problem Misdirected(std::string_view host) {
  return MakeProblem(ProblemKind::kMisdirected,
                     "this server does not answer for Host '" + std::string(host) +
                         "' (loopback names and the listen address; see --allowed-hosts)");
}

Problem ForeignOrigin(std::string_view origin) {
  return MakeProblem(ProblemKind::kForbidden,
                     "requests from origin '" + std::string(origin) +
                         "' are not allowed (see --allowed-origins)");
}

// Refusals before routing, in this order: framing (closes the connection), Host, then for
// state-changing requests Origin, token and the body's media type. nullopt: go on.
std::optional<Problem> AdmissionProblem(const AccessPolicy& access, const Request& request) {
  const std::string_view host = request[http::field::host];
  if (!IsHostAllowed(access, host)) return Misdirected(host);
  if (!ChangesState(request.method_string())) return std::nullopt;
  const std::string_view origin = request[http::field::origin];
  if (!origin.empty() && !IsOriginAllowed(access, origin, host)) return ForeignOrigin(origin);
  if (!IsAuthorized(access, request[http::field::authorization])) return Unauthorized();
  // A body needs a JSON media type: a cross-site form or "simple" fetch can only send
  // text/plain, urlencoded or multipart without a CORS preflight (CSRF). Bodiless commands
  // (cancel) need no type.
  if (!request.body().empty() && !IsJsonContentType(request[http::field::content_type])) {
    return MakeProblem(ProblemKind::kUnsupportedMedia,
                       "a request body must be Content-Type: application/json (got '" +
                           std::string(request[http::field::content_type]) + "')");
  }
  return std::nullopt;
}

}  // namespace

HttpApp::HttpApp(AccessPolicy access, HttpLimits limits, std::optional<StaticFiles> static_files)
    : access_(std::move(access)), limits_(limits), static_files_(std::move(static_files)) {}

void HttpApp::Add(http::verb method, std::string_view pattern, HttpHandler handler) {
  http_routes_.Add(method, pattern, std::move(handler));
}

void HttpApp::WebSocket(std::string_view pattern, WsHandler handler) {
  ws_routes_.Add(http::verb::get, pattern, std::move(handler));
}

http::message_generator HttpApp::Handle(const Request& request) const {
  if (auto problem = TransferEncodingProblem(request)) {
    StringResponse res = ErrorResponse(request, *problem);
    res.keep_alive(false);  // the session then closes the connection
    return res;
  }
  if (auto problem = AdmissionProblem(access_, request)) return ErrorResponse(request, *problem);
  std::string error;
  const std::optional<Target> target = ParseTarget(request.target(), &error);
  if (!target) return ErrorResponse(request, MakeProblem(ProblemKind::kMalformed, error));
  try {
    return Route(request, *target);
  } catch (const std::exception& e) {
    spdlog::error("{} {}: handler threw: {}", std::string(request.method_string()),
                  std::string(request.target()), e.what());
    return ErrorResponse(request, MakeProblem(ProblemKind::kInternal, "internal error"));
  }
}

http::message_generator HttpApp::Route(const Request& request, const Target& target) const {
  // HEAD is GET without the body (RFC 9110, 9.3.2): the GET handler runs, and the response
  // helpers below (TextResponse, JsonResponse, ErrorResponse) keep the headers, Content-Length
  // included, and drop the body.
  const http::verb method =
      request.method() == http::verb::head ? http::verb::get : request.method();
  if (auto match = http_routes_.Find(method, target.segments)) {
    if (match->handler != nullptr) {
      return (*match->handler)(RequestContext{request, target, std::move(match->params),
                                              IsAuthorized(access_,
                                                           request[http::field::authorization])});
    }
    return ErrorResponse(request, MethodNotAllowed(match->allowed));
  }
  if (auto ws = ws_routes_.Find(http::verb::get, target.segments)) {
    if (request.method() != http::verb::get) {
      return ErrorResponse(request, MethodNotAllowed({http::verb::get}));
    }
    return ErrorResponse(
        request, WithHeader(MakeProblem(ProblemKind::kUpgradeRequired,
                                        "this endpoint is a WebSocket; send an upgrade request"),
                            http::field::upgrade, "websocket"));
  }
  if (!target.segments.empty() && target.segments.front() == "api") {
    return ErrorResponse(request, MakeProblem(ProblemKind::kNotFound, "no such API endpoint"));
  }
  if (request.method() != http::verb::get && request.method() != http::verb::head) {
    return ErrorResponse(request, MethodNotAllowed({http::verb::get, http::verb::head}));
  }
  if (!static_files_) return ErrorResponse(request, MakeProblem(ProblemKind::kNotFound, "no such file"));
  auto resolved = static_files_->Resolve(target.segments);
  if (auto* problem = std::get_if<Problem>(&resolved)) return ErrorResponse(request, *problem);
  return FileResponse(std::get<ResolvedFile>(resolved), request);
}

WsDecision HttpApp::HandleUpgrade(const Request& request) const {
  WsDecision decision;
  if (auto problem = TransferEncodingProblem(request)) {
    decision.refusal = ErrorResponse(request, *problem);
    return decision;
  }
  if (!IsHostAllowed(access_, request[http::field::host])) {
    decision.refusal = ErrorResponse(request, Misdirected(request[http::field::host]));
    return decision;
  }
  std::string error;
  const std::optional<Target> target = ParseTarget(request.target(), &error);
  if (!target) {
    decision.refusal = ErrorResponse(request, MakeProblem(ProblemKind::kMalformed, error));
    return decision;
  }
  auto match = ws_routes_.Find(http::verb::get, target->segments);
  if (!match) {
    decision.refusal =
        ErrorResponse(request, MakeProblem(ProblemKind::kNotFound, "no such WebSocket endpoint"));
    return decision;
  }
  if (match->handler == nullptr || request.method() != http::verb::get) {
    decision.refusal = ErrorResponse(request, MethodNotAllowed({http::verb::get}));
    return decision;
  }
  if (!IsOriginAllowed(access_, request[http::field::origin], request[http::field::host])) {
    decision.refusal = ErrorResponse(request, ForeignOrigin(request[http::field::origin]));
    return decision;
  }
  bool authorized = IsAuthorized(access_, request[http::field::authorization]);
  if (!authorized) {
    if (auto it = target->query.find("token"); it != target->query.end()) {
      authorized = TokenMatches(access_, it->second);
    }
  }
  decision.authorized = authorized;
  try {
    auto result = (*match->handler)(RequestContext{request, *target, match->params, authorized});
    if (auto* problem = std::get_if<Problem>(&result)) {
      decision.refusal = ErrorResponse(request, *problem);
    } else {
      decision.source = std::get<std::shared_ptr<WsSource>>(std::move(result));
    }
  } catch (const std::exception& e) {
    spdlog::error("upgrade {}: handler threw: {}", std::string(request.target()), e.what());
    decision.refusal =
        ErrorResponse(request, MakeProblem(ProblemKind::kInternal, "internal error"));
  }
  return decision;
}

StringResponse JsonResponse(const Request& request, http::status status, const api::Json& body) {
  return TextResponse(request, status, "application/json",
                      body.dump(-1, ' ', false, api::Json::error_handler_t::replace));
}

StringResponse TextResponse(const Request& request, http::status status, std::string content_type,
                            std::string body) {
  StringResponse res{status, request.version()};
  res.set(http::field::content_type, std::move(content_type));
  res.set(http::field::cache_control, "no-store");
  res.keep_alive(request.keep_alive());
  res.body() = std::move(body);
  res.prepare_payload();
  if (request.method() == http::verb::head) res.body().clear();
  return res;
}

StringResponse ErrorResponse(const Request& request, const Problem& problem) {
  StringResponse res = ProblemResponse(problem, request.version(), request.keep_alive());
  if (request.method() == http::verb::head) res.body().clear();
  return res;
}

}  // namespace rollout::server::net
