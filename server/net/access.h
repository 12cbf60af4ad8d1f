#pragma once
// Who may do what: the optional bearer token for state-changing requests and the WebSocket
// Origin policy. Pure functions of headers, unit-tested without a socket.
#include <string>
#include <string_view>
#include <vector>

namespace rollout::server::net {

struct AccessPolicy {
  // Empty: no token required. Otherwise POST/PUT/PATCH/DELETE requests and WebSocket client
  // commands need "Authorization: Bearer <token>" (a WebSocket may also pass ?token=<token>,
  // since browsers cannot set headers on a WebSocket).
  std::string token;
  // WebSocket origins accepted besides the same origin ("http://host:port" exactly, or "*" for
  // any). An upgrade without an Origin header (not a browser) is accepted.
  std::vector<std::string> allowed_origins;
};

// Constant-time comparison of the presented credential with the token.
bool TokenMatches(const AccessPolicy& policy, std::string_view presented);
// True if no token is configured, or `authorization` is "Bearer <token>".
bool IsAuthorized(const AccessPolicy& policy, std::string_view authorization);
// Same origin means the Origin's host[:port] equals the Host header (case-insensitive).
bool IsOriginAllowed(const AccessPolicy& policy, std::string_view origin, std::string_view host);
// POST, PUT, PATCH, DELETE.
bool ChangesState(std::string_view method);

}  // namespace rollout::server::net
