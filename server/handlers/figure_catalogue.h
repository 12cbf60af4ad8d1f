#pragma once
// The gallery's catalogue (api/figures.json): for each figure of the two papers, the run or the
// study that reproduces it and the checks of the claim it makes. Read once at start-up and
// served as it is (GET /api/figures, /api/figures/{id}); the viewer and the tests evaluate the
// checks against stored results.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace rollout::server::handlers {

struct FigureCatalogue {
  std::string list_json;                                    // {"figures": [entry...]}
  std::map<std::string, std::string, std::less<>> entries;  // id -> the entry's JSON text
};

// Parses and checks the catalogue: a {"figures": [...]} document whose entries each have a unique
// id of [a-z0-9_.-], and exactly one of "run" and "study", a body POST /api/runs or
// /api/studies accepts as it is (the same parsers check it), so every entry can be submitted
// unchanged. On failure returns nullopt and says which entry and field, and why, in `error`.
std::optional<FigureCatalogue> ParseFigureCatalogue(std::string_view text, std::string& error);

}  // namespace rollout::server::handlers
