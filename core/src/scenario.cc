#include "rollout/core/scenario.h"

#include <cmath>

#include "rollout/core/format.h"

namespace rollout::core {
namespace {

const char* TypeName(ParamType t) {
  switch (t) {
    case ParamType::kNumber: return "a number";
    case ParamType::kInteger: return "an integer";
    case ParamType::kChoice: return "a string";
    case ParamType::kVector: return "an array of numbers";
  }
  return "?";
}

std::string WithUnit(const std::string& text, const std::string& unit) {
  return unit.empty() || unit == "1" ? text : text + " " + unit;
}

}  // namespace

std::string ParamSpec::BoundsText() const {
  if (type == ParamType::kChoice) {
    std::string s = "one of";
    for (size_t i = 0; i < choices.size(); ++i) s += (i ? ", \"" : " \"") + choices[i] + "\"";
    return s;
  }
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  std::string s;
  if (has_min && has_max) {
    s = std::string("in ") + (min_exclusive ? "(" : "[") + FormatNumber(min) + ", " +
        FormatNumber(max) + (max_exclusive ? ")" : "]");
  } else if (has_min) {
    s = std::string(min_exclusive ? "> " : ">= ") + FormatNumber(min);
  } else if (has_max) {
    s = std::string(max_exclusive ? "< " : "<= ") + FormatNumber(max);
  } else {
    s = "finite";
  }
  return WithUnit(s, unit);
}

Status ParamSpec::Check(const ParamValue& value) const {
  auto in_bounds = [&](double v) {
    if (!std::isfinite(v)) return false;
    if (min_exclusive ? !(v > min) : !(v >= min)) return false;
    if (max_exclusive ? !(v < max) : !(v <= max)) return false;
    return true;
  };
  switch (type) {
    case ParamType::kNumber:
    case ParamType::kInteger: {
      const double* v = std::get_if<double>(&value);
      if (v == nullptr) return Status::Invalid(name, std::string("must be ") + TypeName(type));
      if (type == ParamType::kInteger && std::isfinite(*v) && *v != std::floor(*v)) {
        return Status::Invalid(name, "must be an integer " + BoundsText());
      }
      if (!in_bounds(*v)) return Status::Invalid(name, "must be " + BoundsText());
      return Status::Ok();
    }
    case ParamType::kChoice: {
      const std::string* v = std::get_if<std::string>(&value);
      if (v == nullptr) return Status::Invalid(name, "must be " + BoundsText());
      for (const auto& c : choices) {
        if (c == *v) return Status::Ok();
      }
      return Status::Invalid(name, "must be " + BoundsText());
    }
    case ParamType::kVector: {
      const auto* v = std::get_if<std::vector<double>>(&value);
      if (v == nullptr) return Status::Invalid(name, "must be an array of numbers");
      const int len = static_cast<int>(v->size());
      if (len < min_length || len > max_length) {
        const std::string want = min_length == max_length
                                     ? std::to_string(min_length)
                                     : std::to_string(min_length) + " to " +
                                           std::to_string(max_length);
        return Status::Invalid(name, "must have " + want + " elements (got " +
                                         std::to_string(len) + ")");
      }
      for (int i = 0; i < len; ++i) {
        if (!in_bounds((*v)[static_cast<size_t>(i)])) {
          return Status::Invalid(name + "/" + std::to_string(i),
                                 "each element must be " + BoundsText());
        }
      }
      return Status::Ok();
    }
  }
  return Status::Ok();
}

ParamSpec Number(std::string name, std::string unit, double def, double min, double max,
                 std::string description) {
  ParamSpec p;
  p.name = std::move(name);
  p.type = ParamType::kNumber;
  p.unit = std::move(unit);
  p.default_value = def;
  p.min = min;
  p.max = max;
  p.description = std::move(description);
  return p;
}

ParamSpec PositiveNumber(std::string name, std::string unit, double def, double max,
                         std::string description) {
  ParamSpec p = Number(std::move(name), std::move(unit), def, 0.0, max, std::move(description));
  p.min_exclusive = true;
  return p;
}

ParamSpec Integer(std::string name, double def, double min, double max, std::string description) {
  ParamSpec p = Number(std::move(name), "1", def, min, max, std::move(description));
  p.type = ParamType::kInteger;
  return p;
}

ParamSpec Choice(std::string name, std::string def, std::vector<std::string> choices,
                 std::string description) {
  ParamSpec p;
  p.name = std::move(name);
  p.type = ParamType::kChoice;
  p.default_value = std::move(def);
  p.choices = std::move(choices);
  p.description = std::move(description);
  return p;
}

ParamSpec Vector(std::string name, std::string unit, std::vector<double> def, double min,
                 double max, int min_length, int max_length, std::string description) {
  ParamSpec p = Number(std::move(name), std::move(unit), 0.0, min, max, std::move(description));
  p.type = ParamType::kVector;
  p.default_value = std::move(def);
  p.min_length = min_length;
  p.max_length = max_length;
  return p;
}

double ParamSet::number(const std::string& name) const {
  auto it = values_.find(name);
  assert(it != values_.end() && std::holds_alternative<double>(it->second));
  return std::get<double>(it->second);
}

int ParamSet::integer(const std::string& name) const {
  return static_cast<int>(std::lround(number(name)));
}

const std::string& ParamSet::choice(const std::string& name) const {
  auto it = values_.find(name);
  assert(it != values_.end() && std::holds_alternative<std::string>(it->second));
  return std::get<std::string>(it->second);
}

const std::vector<double>& ParamSet::vector(const std::string& name) const {
  auto it = values_.find(name);
  assert(it != values_.end() && std::holds_alternative<std::vector<double>>(it->second));
  return std::get<std::vector<double>>(it->second);
}

const ParamSpec* ScenarioInfo::FindParam(std::string_view name) const {
  for (const auto& p : params) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

Result<ParamSet> ResolveParams(const ScenarioInfo& info,
                               const std::map<std::string, ParamValue>& overrides) {
  for (const auto& [name, value] : overrides) {
    const ParamSpec* spec = info.FindParam(name);
    if (spec == nullptr) {
      return Status::Invalid(name, "unknown parameter of scenario " + info.id);
    }
    if (Status s = spec->Check(value); !s.ok()) return s;
  }
  ParamSet set;
  for (const auto& p : info.params) {
    auto it = overrides.find(p.name);
    set.Set(p.name, it != overrides.end() ? it->second : p.default_value);
  }
  return set;
}

const Scenario* FindScenario(std::string_view id) {
  for (const auto& s : Scenarios()) {
    if (s.info.id == id) return &s;
  }
  return nullptr;
}

Result<SimulationModel> BuildScenario(std::string_view id,
                                      const std::map<std::string, ParamValue>& overrides,
                                      ParamSet* resolved) {
  const Scenario* scenario = FindScenario(id);
  if (scenario == nullptr) {
    return Status::NotFound("scenario", "unknown scenario '" + std::string(id) + "'");
  }
  Result<ParamSet> params = ResolveParams(scenario->info, overrides);
  if (!params.ok()) return params.status();
  if (resolved != nullptr) *resolved = *params;
  Result<SimulationModel> model = scenario->build(*params);
  if (!model.ok()) return model.status();
  if (Status s = model->Validate(); !s.ok()) return s;
  return model;
}

}  // namespace rollout::core
