#include "server/jobs/run_query.h"

#include <charconv>
#include <cmath>
#include <set>

#include "rollout/api/codec.h"

namespace rollout::server {
namespace {

std::vector<std::string> SplitComma(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::optional<double> ParseNumber(const std::string& text) {
  if (text.empty() || text.size() > 64) return std::nullopt;
  const char* b = text.data();
  const char* e = b + text.size();
  if (*b == '+') ++b;
  double v = 0;
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::int64_t> ParseInteger(const std::string& text) {
  if (text.empty() || text.size() > 19) return std::nullopt;
  std::int64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size()) return std::nullopt;
  return v;
}

void CheckKnown(const QueryParams& query, const std::set<std::string>& known,
                std::vector<FieldError>& errors) {
  for (const auto& [name, value] : query) {
    if (known.count(name) == 0) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      errors.push_back({"/" + api::PointerToken(name), "unknown query parameter (known: " + list + ")"});
    }
  }
}

ServiceError Errors(std::vector<FieldError> errors) {
  std::string detail = "invalid query";
  if (!errors.empty()) detail += ": " + errors.front().pointer + " " + errors.front().message;
  return ServiceError::Invalid(std::move(detail), std::move(errors));
}

}  // namespace

ServiceResult<RunFilter> ParseRunFilter(const QueryParams& query) {
  static const std::set<std::string> known = {
      "scenario", "system",      "status",      "label",       "created_from", "created_to",
      "summary_key", "summary_min", "summary_max", "limit",    "cursor"};
  std::vector<FieldError> errors;
  CheckKnown(query, known, errors);
  RunFilter f;
  auto get = [&](const char* name) -> const std::string* {
    auto it = query.find(name);
    return it == query.end() ? nullptr : &it->second;
  };
  if (auto* v = get("scenario")) f.scenario = *v;
  if (auto* v = get("system")) f.system = *v;
  if (auto* v = get("label")) f.label = *v;
  if (auto* v = get("status")) {
    for (const std::string& s : SplitComma(*v)) {
      if (auto st = ParseRunStatus(s)) {
        f.statuses.push_back(*st);
      } else {
        errors.push_back({"/status", "unknown status '" + s +
                                         "' (queued, running, succeeded, failed, cancelled, "
                                         "interrupted)"});
      }
    }
  }
  for (const char* name : {"created_from", "created_to"}) {
    if (auto* v = get(name)) {
      auto ms = ParseTimestamp(*v);
      if (!ms) {
        errors.push_back({std::string("/") + name,
                          "must be an ISO-8601 UTC time (2024-05-01T12:00:00Z) or unix ms"});
      } else if (std::string(name) == "created_from") {
        f.created_from_ms = *ms;
      } else {
        f.created_to_ms = *ms;
      }
    }
  }
  if (auto* v = get("summary_key")) {
    bool ok = !v->empty() && v->size() <= 64;
    for (char c : *v) {
      ok = ok && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                  c == '_');
    }
    if (ok) {
      f.summary_key = *v;
    } else {
      errors.push_back({"/summary_key", "must be a summary figure name ([A-Za-z0-9_]{1,64})"});
    }
  }
  for (const char* name : {"summary_min", "summary_max"}) {
    if (auto* v = get(name)) {
      auto x = ParseNumber(*v);
      if (!x) {
        errors.push_back({std::string("/") + name, "must be a finite number"});
      } else if (!get("summary_key")) {
        errors.push_back({std::string("/") + name, "needs summary_key"});
      } else if (std::string(name) == "summary_min") {
        f.summary_min = *x;
      } else {
        f.summary_max = *x;
      }
    }
  }
  if (auto* v = get("limit")) {
    auto n = ParseInteger(*v);
    if (!n || *n < 1 || *n > 500) {
      errors.push_back({"/limit", "must be an integer in 1..500"});
    } else {
      f.limit = static_cast<int>(*n);
    }
  }
  if (auto* v = get("cursor")) {
    if (!v->empty()) {
      auto seq = DecodeCursor(*v);
      if (!seq) {
        errors.push_back({"/cursor", "not a cursor of this server (use next_cursor as given)"});
      } else {
        f.before_seq = *seq;
      }
    }
  }
  if (!errors.empty()) return Errors(std::move(errors));
  return f;
}

ServiceResult<SamplesQuery> ParseSamplesQuery(const QueryParams& query) {
  static const std::set<std::string> known = {"channels", "every", "from", "to", "format"};
  std::vector<FieldError> errors;
  CheckKnown(query, known, errors);
  SamplesQuery q;
  if (auto it = query.find("channels"); it != query.end()) q.channels = SplitComma(it->second);
  if (auto it = query.find("every"); it != query.end()) {
    auto n = ParseInteger(it->second);
    if (!n || *n < 1) {
      errors.push_back({"/every", "must be an integer >= 1"});
    } else {
      q.every = *n;
    }
  }
  if (auto it = query.find("from"); it != query.end()) {
    if (auto x = ParseNumber(it->second)) q.from = *x;
    else errors.push_back({"/from", "must be a finite number of seconds"});
  }
  if (auto it = query.find("to"); it != query.end()) {
    if (auto x = ParseNumber(it->second)) q.to = *x;
    else errors.push_back({"/to", "must be a finite number of seconds"});
  }
  if (q.from && q.to && *q.from > *q.to) errors.push_back({"/from", "must be <= to"});
  if (auto it = query.find("format"); it != query.end() && it->second != "json" &&
                                      it->second != "csv" && it->second != "mcap" &&
                                      it->second != "arrow") {
    errors.push_back({"/format", "must be json, csv, mcap or arrow"});
  }
  if (!errors.empty()) return Errors(std::move(errors));
  return q;
}

}  // namespace rollout::server
