#pragma once
// Who may do what: the Host allow-list (DNS rebinding), the Origin policy (cross-site requests),
// the content type of state-changing bodies (CSRF), the optional bearer token. Pure functions of
// headers, unit-tested without a socket.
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
  // Origins accepted besides the same origin for WebSocket upgrades AND state-changing requests
  // that carry an Origin header ("http://host:port" exactly, or "*" for any).
  std::vector<std::string> allowed_origins;
  // Host header names accepted besides the loopback names (localhost, 127.0.0.1, ::1); "*" for
  // any. A browser tricked by DNS rebinding sends the attacker's name (Host: evil.example:P),
  // which is refused (421) before anything is routed. The server adds its listen address.
  std::vector<std::string> allowed_hosts;
};

// Constant-time comparison of the presented credential with the token.
bool TokenMatches(const AccessPolicy& policy, std::string_view presented);
// True if no token is configured, or `authorization` is "Bearer <token>".
bool IsAuthorized(const AccessPolicy& policy, std::string_view authorization);
// Same origin means the Origin's host[:port] equals the Host header (case-insensitive).
bool IsOriginAllowed(const AccessPolicy& policy, std::string_view origin, std::string_view host);
// POST, PUT, PATCH, DELETE.
bool ChangesState(std::string_view method);
// The name in a Host header ("Example.COM:80" -> "example.com", "[::1]:8080" -> "::1"), or ""
// if the header is empty or malformed.
std::string HostName(std::string_view host);
// True if the Host header names a loopback name or an allowed host (the port is not checked).
bool IsHostAllowed(const AccessPolicy& policy, std::string_view host);
// A Content-Type of application/json or application/<x>+json, parameters allowed (browsers can
// send neither cross-site without a CORS preflight, which this server never grants).
bool IsJsonContentType(std::string_view content_type);

}  // namespace rollout::server::net
