#include "server/handlers/figure_catalogue.h"

#include <vector>

#include "rollout/api/json_parse.h"
#include "rollout/api/run_request.h"
#include "rollout/api/study_spec.h"

namespace rollout::server::handlers {
namespace {

bool IsCatalogueId(const std::string& id) {
  if (id.empty() || id.size() > 80) return false;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
                    c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string FirstError(const std::vector<api::FieldError>& errors) {
  if (errors.empty()) return "refused";
  return errors.front().pointer + ": " + errors.front().message;
}

// The entry's request, checked by the parser of the route it is meant for. `where` is the
// entry's pointer ("/figures/3").
std::string CheckRequest(const api::Json& entry, const std::string& where) {
  const bool has_run = entry.contains("run");
  const bool has_study = entry.contains("study");
  if (has_run == has_study) return where + ": needs exactly one of \"run\" and \"study\"";
  std::vector<api::FieldError> errors;
  if (has_run) {
    if (!api::ParseRunRequest(entry.at("run"), errors)) {
      return where + "/run" + FirstError(errors);
    }
  } else if (!api::ParseStudySpec(entry.at("study"), errors)) {
    return where + "/study" + FirstError(errors);
  }
  return {};
}

std::string CheckEntry(const api::Json& entry, std::size_t index,
                       const FigureCatalogue& so_far) {
  const std::string where = "/figures/" + std::to_string(index);
  if (!entry.is_object()) return where + ": must be an object";
  const auto id = entry.find("id");
  if (id == entry.end() || !id->is_string() || !IsCatalogueId(id->get<std::string>())) {
    return where + "/id: must be a string of 1-80 characters a-z, 0-9, '_', '.', '-'";
  }
  if (so_far.entries.count(id->get<std::string>()) != 0) {
    return where + "/id: '" + id->get<std::string>() + "' is used twice";
  }
  for (const char* text : {"paper", "figures", "title", "caption", "claim"}) {
    const auto it = entry.find(text);
    if (it == entry.end() || !it->is_string()) {
      return where + "/" + text + ": must be a string";
    }
  }
  for (const char* list : {"plots", "checks"}) {
    const auto it = entry.find(list);
    if (it == entry.end() || !it->is_array() || it->empty()) {
      return where + "/" + list + ": must be a non-empty array";
    }
  }
  return CheckRequest(entry, where);
}

}  // namespace

std::optional<FigureCatalogue> ParseFigureCatalogue(std::string_view text, std::string& error) {
  api::JsonParseError parse_error;
  std::optional<api::Json> doc = api::ParseJson(text, parse_error);
  if (!doc) {
    error = "not valid JSON: " + parse_error.message +
            (parse_error.pointer.empty() ? "" : " at " + parse_error.pointer);
    return std::nullopt;
  }
  if (!doc->is_object() || !doc->contains("figures") || !doc->at("figures").is_array()) {
    error = "/figures: must be an array";
    return std::nullopt;
  }
  const api::Json& figures = doc->at("figures");
  FigureCatalogue catalogue;
  for (std::size_t i = 0; i < figures.size(); ++i) {
    const api::Json& entry = figures[i];
    error = CheckEntry(entry, i, catalogue);
    if (!error.empty()) return std::nullopt;
    catalogue.entries.emplace(entry.at("id").get<std::string>(), entry.dump());
  }
  catalogue.list_json = api::Json{{"figures", figures}}.dump();
  return catalogue;
}

}  // namespace rollout::server::handlers
