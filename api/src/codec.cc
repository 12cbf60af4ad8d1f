#include "rollout/api/codec.h"

#include <charconv>
#include <cmath>
#include <cstdlib>

#include "rollout/core/summary_figures.h"

namespace rollout::api {

std::string PointerToken(const std::string& token) {
  std::string out;
  for (char c : token) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

std::string ParamPointer(const std::string& field) {
  // A core field is "name" or "name/index"; the name itself never contains '/'.
  const auto slash = field.find('/');
  if (slash == std::string::npos) return "/params/" + PointerToken(field);
  return "/params/" + PointerToken(field.substr(0, slash)) + field.substr(slash);
}

std::string FormatDouble(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void AppendJsonNumber(std::string& out, double v) {
  if (std::isfinite(v)) {
    out += FormatDouble(v);
  } else {
    out += "null";
  }
}

Json ToJson(const core::ParamValue& value) {
  if (const double* d = std::get_if<double>(&value)) return std::isfinite(*d) ? Json(*d) : Json();
  if (const auto* s = std::get_if<std::string>(&value)) return *s;
  return Json(std::get<std::vector<double>>(value));
}

namespace {
const char* TypeName(core::ParamType t) {
  switch (t) {
    case core::ParamType::kNumber: return "number";
    case core::ParamType::kInteger: return "integer";
    case core::ParamType::kChoice: return "string";
    case core::ParamType::kVector: return "array";
  }
  return "number";
}
Json Bound(double v) { return std::isfinite(v) ? Json(v) : Json(); }
}  // namespace

Json ToJson(const core::ParamSpec& spec) {
  Json j = {{"name", spec.name},
            {"type", TypeName(spec.type)},
            {"unit", spec.unit},
            {"default", ToJson(spec.default_value)},
            {"description", spec.description}};
  if (spec.type == core::ParamType::kChoice) {
    j["choices"] = spec.choices;
  } else {
    j["min"] = Bound(spec.min);
    j["max"] = Bound(spec.max);
    j["min_exclusive"] = spec.min_exclusive;
    j["max_exclusive"] = spec.max_exclusive;
    j["bounds"] = spec.BoundsText();
  }
  if (spec.type == core::ParamType::kVector) {
    j["min_length"] = spec.min_length;
    j["max_length"] = spec.max_length;
  }
  return j;
}

Json ToJson(const core::ScenarioInfo& info) {
  Json params = Json::array();
  for (const auto& p : info.params) params.push_back(ToJson(p));
  // The figures of merit its runs report (core/summary_figures.h), labelled like the params.
  Json summary = Json::array();
  for (const auto& f : core::SummaryFigures(info.id)) {
    summary.push_back({{"name", f.name}, {"unit", f.unit}, {"description", f.description}});
  }
  return {{"id", info.id},       {"system", info.system},   {"controller", info.controller},
          {"title", info.title}, {"figures", info.figures}, {"description", info.description},
          {"params", params},    {"summary", summary}};
}

Json ToJson(const core::ParamSet& params) {
  Json j = Json::object();
  for (const auto& [k, v] : params.values()) j[k] = ToJson(v);
  return j;
}

Json ToJson(const core::Summary& summary) {
  Json j = Json::object();
  for (const auto& [k, v] : summary) j[k] = std::isfinite(v) ? Json(v) : Json();
  return j;
}

Json ToJson(const core::Event& event) {
  Json values = Json::object();
  for (const auto& [k, v] : event.values) values[k] = std::isfinite(v) ? Json(v) : Json();
  return {{"t", event.t}, {"type", event.type}, {"detail", event.detail}, {"values", values}};
}

Json ToJson(const core::SimStatus& status) {
  Json j = {{"reason", core::ToString(status.reason)},
            {"t", status.t},
            {"message", status.message}};
  if (status.state_index >= 0) j["state_index"] = status.state_index;
  if (!status.state_name.empty()) j["state_name"] = status.state_name;
  // The simulation's own CPU time (thread CPU time of the run, its sink's work included), so a
  // user sees what a run costs apart from the queue and the store. Absent when nothing ran.
  if (status.cpu_time_s > 0) j["cpu_time_s"] = status.cpu_time_s;
  return j;
}

Json ToJson(const core::ChannelInfo& channel) {
  return {{"name", channel.name}, {"unit", channel.unit}, {"description", channel.description}};
}

Json ToJson(const core::RunLayout& layout) {
  Json ch = Json::array();
  for (const auto& c : layout.channels) ch.push_back(ToJson(c));
  return {{"channels", ch},
          {"settable_states", layout.settable_states},
          {"output_dt", layout.output_dt},
          {"t_end", layout.t_end}};
}

std::map<std::string, core::ParamValue> ParamsFromJson(const Json& params,
                                                       const core::ScenarioInfo& info,
                                                       std::vector<FieldError>& errors) {
  std::map<std::string, core::ParamValue> out;
  if (params.is_null()) return out;
  if (!params.is_object()) {
    errors.push_back({"/params", "must be an object"});
    return out;
  }
  for (const auto& [name, value] : params.items()) {
    const std::string ptr = "/params/" + PointerToken(name);
    const core::ParamSpec* spec = info.FindParam(name);
    if (spec == nullptr) {
      errors.push_back({ptr, "unknown parameter of scenario " + info.id});
      continue;
    }
    switch (spec->type) {
      case core::ParamType::kNumber:
      case core::ParamType::kInteger:
        if (!value.is_number()) {
          errors.push_back({ptr, spec->type == core::ParamType::kInteger ? "must be an integer"
                                                                          : "must be a number"});
        } else {
          out[name] = value.get<double>();
        }
        break;
      case core::ParamType::kChoice:
        if (!value.is_string()) {
          errors.push_back({ptr, "must be a string, " + spec->BoundsText()});
        } else {
          out[name] = value.get<std::string>();
        }
        break;
      case core::ParamType::kVector: {
        if (!value.is_array()) {
          errors.push_back({ptr, "must be an array of numbers"});
          break;
        }
        std::vector<double> v;
        bool good = true;
        for (size_t i = 0; i < value.size(); ++i) {
          if (!value[i].is_number()) {
            errors.push_back({ptr + "/" + std::to_string(i), "must be a number"});
            good = false;
          } else {
            v.push_back(value[i].get<double>());
          }
        }
        if (good) out[name] = std::move(v);
        break;
      }
    }
  }
  // Ranges and lengths, one error per field.
  for (const auto& [name, value] : out) {
    if (core::Status s = info.FindParam(name)->Check(value); !s.ok()) {
      errors.push_back({ParamPointer(s.field()), s.message()});
    }
  }
  if (!errors.empty()) out.clear();
  return out;
}

namespace {
bool ParseDouble(const std::string& text, double& v) {
  const char* b = text.data();
  const char* e = b + text.size();
  while (b < e && *b == ' ') ++b;
  while (e > b && e[-1] == ' ') --e;
  if (b == e) return false;
  if (*b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e;
}
}  // namespace

core::Result<core::ParamValue> ParamFromText(const core::ParamSpec& spec,
                                             const std::string& text) {
  switch (spec.type) {
    case core::ParamType::kNumber:
    case core::ParamType::kInteger: {
      double v;
      if (!ParseDouble(text, v)) {
        return core::Status::Invalid(spec.name, "'" + text + "' is not a number; must be " +
                                                    spec.BoundsText());
      }
      return core::ParamValue(v);
    }
    case core::ParamType::kChoice:
      return core::ParamValue(text);
    case core::ParamType::kVector: {
      std::string body = text;
      if (!body.empty() && body.front() == '[') body.erase(0, 1);
      if (!body.empty() && body.back() == ']') body.pop_back();
      std::vector<double> v;
      size_t start = 0;
      while (start <= body.size() && !body.empty()) {
        const size_t comma = body.find(',', start);
        const std::string item =
            body.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        double d;
        if (!ParseDouble(item, d)) {
          return core::Status::Invalid(spec.name, "'" + text + "' is not a list of numbers");
        }
        v.push_back(d);
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      return core::ParamValue(std::move(v));
    }
  }
  return core::Status::Invalid(spec.name, "unsupported type");
}

void WriteCsvHeader(std::ostream& out, const std::vector<core::ChannelInfo>& channels) {
  for (size_t i = 0; i < channels.size(); ++i) out << (i ? "," : "") << channels[i].name;
  out << '\n';
}

void WriteCsvRow(std::ostream& out, const double* row, size_t n) {
  std::string line;
  line.reserve(n * 24);
  for (size_t i = 0; i < n; ++i) {
    if (i) line += ',';
    line += FormatDouble(row[i]);
  }
  line += '\n';
  out << line;
}

}  // namespace rollout::api
