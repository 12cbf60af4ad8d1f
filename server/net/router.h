#pragma once
// Method + path-pattern routing. Patterns are literal segments and `{name}` captures
// ("/api/runs/{id}/samples"); a capture matches exactly one non-empty decoded segment. A path
// that matches a pattern but not the method gives the allowed methods (405 with Allow).
#include <algorithm>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "server/net/beast.h"

namespace rollout::server::net {

using PathParams = std::map<std::string, std::string>;

template <class Handler>
class Router {
 public:
  void Add(http::verb method, std::string_view pattern, Handler handler) {
    Route route;
    route.method = method;
    size_t start = 1;  // patterns start with '/'
    while (start <= pattern.size()) {
      const size_t slash = std::min(pattern.find('/', start), pattern.size());
      route.segments.emplace_back(pattern.substr(start, slash - start));
      start = slash + 1;
    }
    route.handler = std::move(handler);
    routes_.push_back(std::move(route));
  }

  struct Match {
    const Handler* handler = nullptr;  // null: see `allowed`
    PathParams params;
    std::vector<http::verb> allowed;   // the path matched with other methods only (405)
  };

  // nullopt: no pattern matches the path (404).
  std::optional<Match> Find(http::verb method, const std::vector<std::string>& segments) const {
    Match match;
    bool path_matched = false;
    for (const Route& route : routes_) {
      PathParams params;
      if (!MatchPath(route, segments, params)) continue;
      path_matched = true;
      if (route.method == method) {
        match.handler = &route.handler;
        match.params = std::move(params);
        return match;
      }
      if (std::find(match.allowed.begin(), match.allowed.end(), route.method) ==
          match.allowed.end()) {
        match.allowed.push_back(route.method);
      }
    }
    if (!path_matched) return std::nullopt;
    return match;
  }

  // "GET, POST" for an Allow header.
  static std::string AllowHeader(const std::vector<http::verb>& methods) {
    std::string out;
    for (http::verb m : methods) {
      if (!out.empty()) out += ", ";
      out += std::string(http::to_string(m));
    }
    return out;
  }

 private:
  struct Route {
    http::verb method;
    std::vector<std::string> segments;
    Handler handler;
  };

  static bool MatchPath(const Route& route, const std::vector<std::string>& segments,
                        PathParams& params) {
    if (route.segments.size() != segments.size()) return false;
    for (size_t i = 0; i < segments.size(); ++i) {
      const std::string& p = route.segments[i];
      if (p.size() > 2 && p.front() == '{' && p.back() == '}') {
        if (segments[i].empty()) return false;
        params[p.substr(1, p.size() - 2)] = segments[i];
      } else if (p != segments[i]) {
        return false;
      }
    }
    return true;
  }

  std::vector<Route> routes_;
};

}  // namespace rollout::server::net
