#pragma once
// What an HTTP session dispatches into: the routes (HTTP and WebSocket), the static files, the
// access policy and the limits. Built once at start-up, then read-only (shared by every thread).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "server/net/access.h"
#include "server/net/beast.h"
#include "server/net/limits.h"
#include "server/net/problem.h"
#include "server/net/router.h"
#include "server/net/static_files.h"
#include "server/net/target.h"
#include "server/net/ws_source.h"

namespace rollout::server::net {

struct RequestContext {
  const Request& request;
  const Target& target;
  PathParams params;
  bool authorized = true;  // the bearer token was presented (or none is configured)
};

using HttpHandler = std::function<http::message_generator(const RequestContext&)>;
using WsHandler =
    std::function<std::variant<std::shared_ptr<WsSource>, Problem>(const RequestContext&)>;

// The outcome of routing a WebSocket upgrade.
struct WsDecision {
  std::shared_ptr<WsSource> source;     // accept and stream from it
  std::optional<StringResponse> refusal;  // or refuse with this response
  bool authorized = true;
};

class HttpApp {
 public:
  HttpApp(AccessPolicy access, HttpLimits limits, std::optional<StaticFiles> static_files);

  void Get(std::string_view pattern, HttpHandler h) { Add(http::verb::get, pattern, std::move(h)); }
  void Post(std::string_view pattern, HttpHandler h) { Add(http::verb::post, pattern, std::move(h)); }
  void Delete(std::string_view pattern, HttpHandler h) {
    Add(http::verb::delete_, pattern, std::move(h));
  }
  void Add(http::verb method, std::string_view pattern, HttpHandler handler);
  void WebSocket(std::string_view pattern, WsHandler handler);

  // A plain (non-upgrade) request -> its response. Never throws: a handler's exception is a 500.
  // HEAD is answered by the GET route of the path, without the body.
  http::message_generator Handle(const Request& request) const;
  // An upgrade request -> accept (with a source) or refuse.
  WsDecision HandleUpgrade(const Request& request) const;

  const AccessPolicy& access() const { return access_; }
  const HttpLimits& limits() const { return limits_; }

 private:
  http::message_generator Route(const Request& request, const Target& target) const;

  AccessPolicy access_;
  HttpLimits limits_;
  std::optional<StaticFiles> static_files_;
  Router<HttpHandler> http_routes_;
  Router<WsHandler> ws_routes_;
};

// Response helpers for handlers. For a HEAD request (routed to the GET handler) they keep every
// header, Content-Length of the GET body included, and send no body.
StringResponse JsonResponse(const Request& request, http::status status, const api::Json& body);
StringResponse TextResponse(const Request& request, http::status status, std::string content_type,
                            std::string body);
StringResponse ErrorResponse(const Request& request, const Problem& problem);

}  // namespace rollout::server::net
