#include "server/net/access.h"

#include <algorithm>
#include <cctype>

namespace rollout::server::net {
namespace {

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

}  // namespace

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

}  // namespace rollout::server::net
