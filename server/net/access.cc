#include "server/net/access.h"

#include <algorithm>
#include <cctype>

#include "server/net/ascii.h"

namespace rollout::server::net {

bool TokenMatches(const AccessPolicy& policy, std::string_view presented) {
  if (policy.token.empty()) return true;
  const std::string& token = policy.token;
  unsigned char diff = presented.size() == token.size() ? 0 : 1;
  for (size_t i = 0; i < token.size(); ++i) {
    const char p = i < presented.size() ? presented[i] : '\0';
    diff |= static_cast<unsigned char>(p ^ token[i]);
  }
  return diff == 0;
}

bool IsAuthorized(const AccessPolicy& policy, std::string_view authorization) {
  if (policy.token.empty()) return true;
  constexpr std::string_view kScheme = "bearer ";
  if (authorization.size() <= kScheme.size() ||
      !EqualsIgnoreCase(authorization.substr(0, kScheme.size()), kScheme)) {
    return false;
  }
  std::string_view credential = authorization.substr(kScheme.size());
  while (!credential.empty() && credential.front() == ' ') credential.remove_prefix(1);
  while (!credential.empty() && credential.back() == ' ') credential.remove_suffix(1);
  return TokenMatches(policy, credential);
}

bool IsOriginAllowed(const AccessPolicy& policy, std::string_view origin, std::string_view host) {
  if (origin.empty()) return true;
  for (const auto& allowed : policy.allowed_origins) {
    if (allowed == "*" || EqualsIgnoreCase(allowed, origin)) return true;
  }
  const size_t scheme_end = origin.find("://");
  if (scheme_end == std::string_view::npos || host.empty()) return false;
  const std::string_view scheme = origin.substr(0, scheme_end);
  if (!EqualsIgnoreCase(scheme, "http") && !EqualsIgnoreCase(scheme, "https")) return false;
  std::string_view authority = origin.substr(scheme_end + 3);
  if (authority.find('/') != std::string_view::npos) return false;
  // The Host header may omit the scheme's default port and vice versa.
  auto strip_default_port = [&](std::string_view hp) {
    const std::string_view def = EqualsIgnoreCase(scheme, "https") ? ":443" : ":80";
    if (hp.size() > def.size() && hp.substr(hp.size() - def.size()) == def) {
      hp.remove_suffix(def.size());
    }
    return hp;
  };
  return EqualsIgnoreCase(strip_default_port(authority), strip_default_port(host));
}

bool ChangesState(std::string_view method) {
  return method == "POST" || method == "PUT" || method == "PATCH" || method == "DELETE";
}

std::string HostName(std::string_view host) {
  while (!host.empty() && (host.front() == ' ' || host.front() == '\t')) host.remove_prefix(1);
  while (!host.empty() && (host.back() == ' ' || host.back() == '\t')) host.remove_suffix(1);
  std::string_view name;
  std::string_view rest;
  if (!host.empty() && host.front() == '[') {  // an IPv6 literal (RFC 3986 3.2.2)
    const size_t close = host.find(']');
    if (close == std::string_view::npos) return {};
    name = host.substr(1, close - 1);
    rest = host.substr(close + 1);
  } else {
    const size_t colon = host.find(':');
    name = host.substr(0, colon);
    rest = colon == std::string_view::npos ? std::string_view() : host.substr(colon);
  }
  if (!rest.empty()) {  // ":port", digits only
    if (rest.front() != ':' || rest.size() > 6) return {};
    for (char c : rest.substr(1)) {
      if (c < '0' || c > '9') return {};
    }
  }
  if (!name.empty() && name.back() == '.') name.remove_suffix(1);  // "localhost." is localhost
  std::string out;
  for (char c : name) {
    if (c == ' ' || c == '/' || c == '@' || c == '\\' || c == '\0') return {};
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

bool IsHostAllowed(const AccessPolicy& policy, std::string_view host) {
  const std::string name = HostName(host);
  if (name.empty()) return false;
  if (name == "localhost" || name == "127.0.0.1" || name == "::1") return true;
  for (const auto& allowed : policy.allowed_hosts) {
    if (allowed == "*") return true;
    // An entry is a name, or an IPv6 literal with or without brackets ("::1", "[::1]").
    const bool bare_ipv6 = !allowed.empty() && allowed.front() != '[' &&
                           std::count(allowed.begin(), allowed.end(), ':') > 1;
    if ((bare_ipv6 ? HostName("[" + allowed + "]") : HostName(allowed)) == name) return true;
  }
  return false;
}

bool IsJsonContentType(std::string_view content_type) {
  const std::string_view type = content_type.substr(0, content_type.find(';'));
  std::string lower;
  for (char c : type) {
    if (c == ' ' || c == '\t') continue;
    lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  if (lower == "application/json") return true;
  return lower.rfind("application/", 0) == 0 && lower.size() > 17 && lower.ends_with("+json");
}

}  // namespace rollout::server::net
