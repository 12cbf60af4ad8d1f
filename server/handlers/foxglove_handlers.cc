// WS /foxglove: the Foxglove WebSocket protocol v1 (server/foxglove/foxglove_source.h). The
// upgrade must offer the subprotocol foxglove.websocket.v1 (400 otherwise) and, when the server
// has a token, carry it (Authorization header or ?token=; 401 otherwise): the endpoint shows
// every running run at once. Host and Origin are checked by the HTTP layer as for every
// WebSocket.
#include <string_view>

#include "server/foxglove/foxglove_source.h"
#include "server/handlers/handlers.h"
#include "server/handlers/service_problem.h"

namespace rollout::server::handlers {
namespace {

// Sec-WebSocket-Protocol is a comma list of tokens (RFC 6455 section 11.3.4).
bool OffersSubprotocol(std::string_view header, std::string_view wanted) {
  while (!header.empty()) {
    const std::size_t comma = header.find(',');
    std::string_view token = header.substr(0, comma);
    while (!token.empty() && (token.front() == ' ' || token.front() == '\t')) token.remove_prefix(1);
    while (!token.empty() && (token.back() == ' ' || token.back() == '\t')) token.remove_suffix(1);
    if (token == wanted) return true;
    if (comma == std::string_view::npos) break;
    header.remove_prefix(comma + 1);
  }
  return false;
}

}  // namespace

std::variant<std::shared_ptr<net::WsSource>, net::Problem> StreamFoxglove(
    RunService& service, const RequestContext& ctx) {
  if (!OffersSubprotocol(ctx.request[net::http::field::sec_websocket_protocol],
                         foxglove::kSubprotocol)) {
    return net::MakeProblem(net::ProblemKind::kMalformed,
                            std::string("this endpoint speaks the Foxglove WebSocket protocol: "
                                        "the upgrade must offer the subprotocol ") +
                                foxglove::kSubprotocol + " (Sec-WebSocket-Protocol)");
  }
  if (!ctx.authorized) {
    return net::MakeProblem(net::ProblemKind::kUnauthorized,
                            "the Foxglove endpoint needs the bearer token (Authorization header, "
                            "or ws://host:port/foxglove?token=...)");
  }
  // One value per server process: a client that reconnects to the same server sees it again.
  static const std::string session_id = std::to_string(NowUnixMs());
  auto source = foxglove::FoxgloveSource::Create(service, session_id);
  if (!source.ok()) return ToProblem(source.error());
  return std::shared_ptr<net::WsSource>(std::move(source).value());
}

}  // namespace rollout::server::handlers
