#include "server/handlers/run_requests.h"

#include <charconv>
#include <cmath>
#include <set>

#include "rollout/api/codec.h"
#include "rollout/api/json_parse.h"

namespace rollout::server::handlers {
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


// status: a comma list of run statuses.
void ParseStatuses(const std::string& text, RunFilter& f, std::vector<FieldError>& errors) {
  for (const std::string& s : SplitComma(text)) {
    if (auto st = ParseRunStatus(s)) {
      f.statuses.push_back(*st);
    } else {
      errors.push_back({"/status", "unknown status '" + s +
                                       "' (queued, running, succeeded, failed, cancelled, "
                                       "interrupted)"});
    }
  }
}

// summary_key, summary_min, summary_max.
void ParseSummaryRange(const QueryParams& query, RunFilter& f, std::vector<FieldError>& errors) {
  auto get = [&](const char* name) -> const std::string* {
    auto it = query.find(name);
    return it == query.end() ? nullptr : &it->second;
  };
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
}

// created_from, created_to.
void ParseCreatedRange(const QueryParams& query, RunFilter& f, std::vector<FieldError>& errors) {
  for (const char* name : {"created_from", "created_to"}) {
    auto it = query.find(name);
    if (it == query.end()) continue;
    auto ms = ParseTimestamp(it->second);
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

// limit, cursor.
void ParsePage(const QueryParams& query, RunFilter& f, std::vector<FieldError>& errors) {
  if (auto it = query.find("limit"); it != query.end()) {
    auto n = ParseInteger(it->second);
    if (!n || *n < 1 || *n > 500) {
      errors.push_back({"/limit", "must be an integer in 1..500"});
    } else {
      f.limit = static_cast<int>(*n);
    }
  }
  if (auto it = query.find("cursor"); it != query.end() && !it->second.empty()) {
    auto seq = DecodeCursor(it->second);
    if (!seq) {
      errors.push_back({"/cursor", "not a cursor of this server (use next_cursor as given)"});
    } else {
      f.before_seq = *seq;
    }
  }
}

ServiceResult<LiveCommand> ParseDisturb(const api::Json& msg) {
  auto set = msg.find("set");
  if (set == msg.end() || !set->is_object()) {
    return ServiceError::InvalidField("/set", "must be an object {state: value}");
  }
  DisturbCommand command;
  std::vector<FieldError> errors;
  for (const auto& [name, value] : set->items()) {
    if (!value.is_number()) {
      errors.push_back({"/set/" + api::PointerToken(name), "must be a number"});
    } else {
      command.set[name] = value.get<double>();
    }
  }
  if (!errors.empty()) return ServiceError::Invalid("invalid disturbance", std::move(errors));
  return LiveCommand(std::move(command));
}

}  // namespace

SubmitRequest ToSubmitRequest(api::RunRequest request) {
  return {std::move(request.scenario),
          std::move(request.params),
          request.mode == api::RunMode::kLive ? RunMode::kLive : RunMode::kBatch,
          request.speed,
          request.seed,
          std::move(request.label)};
}

ServiceResult<RunFilter> ParseRunFilter(const QueryParams& query) {
  static const std::set<std::string> known = {
      "scenario", "system",      "status",      "label",       "created_from", "created_to",
      "summary_key", "summary_min", "summary_max", "limit",    "cursor",     "study"};
  std::vector<FieldError> errors;
  CheckKnown(query, known, errors);
  RunFilter f;
  if (auto it = query.find("scenario"); it != query.end()) f.scenario = it->second;
  if (auto it = query.find("system"); it != query.end()) f.system = it->second;
  if (auto it = query.find("label"); it != query.end()) f.label = it->second;
  if (auto it = query.find("study"); it != query.end()) f.study = it->second;
  if (auto it = query.find("status"); it != query.end()) ParseStatuses(it->second, f, errors);
  ParseCreatedRange(query, f, errors);
  ParseSummaryRange(query, f, errors);
  ParsePage(query, f, errors);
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

ServiceResult<LiveCommand> ParseLiveCommand(const std::string& text) {
  if (text.size() > 64 * 1024) {
    return ServiceError::InvalidField("", "control messages are at most 64 KiB");
  }
  api::JsonParseError parse_error;  // depth-limited, duplicate keys refused (json_parse.h)
  const std::optional<api::Json> parsed = api::ParseJson(text, parse_error);
  if (!parsed) return ServiceError::InvalidField(parse_error.pointer, parse_error.message);
  const api::Json& msg = *parsed;
  if (!msg.is_object()) {
    return ServiceError::InvalidField("", "must be a JSON object with a \"type\"");
  }
  auto type_it = msg.find("type");
  if (type_it == msg.end() || !type_it->is_string()) {
    return ServiceError::InvalidField("/type", "must be one of pace, pause, resume, disturb, cancel");
  }
  const std::string type = type_it->get<std::string>();
  if (type == "pace") {
    auto speed = msg.find("speed");
    if (speed == msg.end() || !speed->is_number()) {
      return ServiceError::InvalidField("/speed", "must be a number");
    }
    return LiveCommand(PaceCommand{speed->get<double>()});
  }
  if (type == "pause") return LiveCommand(PauseCommand{true});
  if (type == "resume") return LiveCommand(PauseCommand{false});
  if (type == "disturb") return ParseDisturb(msg);
  if (type == "cancel") return LiveCommand(CancelCommand{});
  return ServiceError::InvalidField("/type", "unknown message type '" + type +
                                                 "' (pace, pause, resume, disturb, cancel)");
}

// The cursor is the seq of the last run of a page, behind a version prefix; clients treat it as
// opaque, and anything else is refused.
std::string EncodeCursor(std::int64_t before_seq) { return "c1." + std::to_string(before_seq); }

std::optional<std::int64_t> DecodeCursor(const std::string& cursor) {
  constexpr std::string_view kPrefix = "c1.";
  if (cursor.size() <= kPrefix.size() || cursor.size() > 24 ||
      cursor.compare(0, kPrefix.size(), kPrefix) != 0) {
    return std::nullopt;
  }
  const char* b = cursor.data() + kPrefix.size();
  const char* e = cursor.data() + cursor.size();
  if (*b < '1' || *b > '9') return std::nullopt;
  std::int64_t v = 0;
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e || v <= 0) return std::nullopt;
  return v;
}

ServiceError ForRunsQuery(ServiceError error) {
  static const std::map<std::string, std::string> kParameterOf = {
      {"limit", "limit"}, {"summary_key", "summary_key"}, {"before_seq", "cursor"}};
  if (error.argument.empty()) return error;
  auto it = kParameterOf.find(error.argument);
  if (it == kParameterOf.end()) return error;
  const std::string prefix = error.argument + " ";
  std::string why = error.message.rfind(prefix, 0) == 0 ? error.message.substr(prefix.size())
                                                        : error.message;
  error.errors.push_back({"/" + it->second, std::move(why)});
  return error;
}

}  // namespace rollout::server::handlers
