#include "server/net/http_app.h"

#include <algorithm>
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
  std::string error;
  const std::optional<Target> target = ParseTarget(request.target(), &error);
  if (!target) return ErrorResponse(request, MakeProblem(ProblemKind::kMalformed, error));
  if (ChangesState(request.method_string()) &&
      !IsAuthorized(access_, request[http::field::authorization])) {
    return ErrorResponse(request, Unauthorized());
  }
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
    decision.refusal = ErrorResponse(
        request, MakeProblem(ProblemKind::kForbidden,
                             "WebSocket from origin '" + std::string(request[http::field::origin]) +
                                 "' is not allowed (see --allowed-origins)"));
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
