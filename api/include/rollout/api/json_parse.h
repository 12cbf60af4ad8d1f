#pragma once
// The one way the server reads JSON from a client (run requests, WebSocket commands, any future
// document): untrusted text -> a tree, with limits checked WHILE parsing, so no hostile document
// is ever built whole.
//
// - Nesting depth: at most JsonLimits::max_depth open arrays/objects (the root counts as 1).
//   nlohmann's own parser is iterative, but copying, comparing, dumping or destroying a tree
//   recurses once per level, so a 400 KB body of '[' (200 000 levels) would overflow the stack
//   later. Every document of the API is at most 3 levels deep ({"params": {"q0": [..]}}); 64
//   leaves room for future documents and costs nothing.
// - Duplicate object keys are refused (RFC 8259 section 4 leaves their meaning open; a client that
//   sends {"t_f":1,"t_f":9} gets an error naming /t_f instead of a silent choice of one).
// - Numbers that do not fit a double (1e999) and any syntax error are refused with the byte.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "rollout/api/codec.h"

namespace rollout::api {

struct JsonLimits {
  std::size_t max_depth = 64;  // open arrays + objects at once, root included
};

struct JsonParseError {
  enum class Kind { kSyntax, kTooDeep, kDuplicateKey };
  Kind kind = Kind::kSyntax;
  std::string pointer;   // RFC 6901 pointer of the offending value or key ("" = the document)
  std::string message;   // e.g. "duplicate key 't_f'", "nesting deeper than 64 levels"
  std::size_t byte = 0;  // 1-based byte offset where parsing stopped (syntax errors)
};

// The parsed document, or nullopt with `error` filled. Never throws.
std::optional<Json> ParseJson(std::string_view text, JsonParseError& error,
                              const JsonLimits& limits = {});

}  // namespace rollout::api
