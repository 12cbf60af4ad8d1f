#pragma once
// The request target is hostile input (STYLE.md 12): it is parsed once, by Boost.URL, into
// percent-decoded path segments and query parameters; nothing downstream sees the raw text.
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rollout::server::net {

struct Target {
  // Decoded path segments: "/api/runs/r_1" -> {"api", "runs", "r_1"}; "/" -> {}; a trailing
  // slash gives a last empty segment. A decoded segment may contain any byte (even '/' from
  // %2F or NUL from %00): consumers must check what they accept.
  std::vector<std::string> segments;
  // Decoded query parameters ('+' is a space); a repeated name: the last value wins.
  std::map<std::string, std::string> query;
  bool has_query = false;
};

// Parses an origin-form target ("/path?query", RFC 9112 3.2.1). nullopt (with `error` set) for
// anything else: absolute-form, '*', bad percent-encoding, characters not allowed in a URI.
std::optional<Target> ParseTarget(std::string_view target, std::string* error);

}  // namespace rollout::server::net
