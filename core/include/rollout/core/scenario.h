#pragma once
// The scenario registry: id -> documented preset with a parameter schema and a factory that
// validates values and names the offending one (ARCHITECTURE.md, Seams). The core sees plain
// values, never JSON.
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "rollout/core/simulate.h"
#include "rollout/core/status.h"

namespace rollout::core {

enum class ParamType {
  kNumber,   // a real value with a unit and bounds
  kInteger,  // an integral value (stored as double) with bounds
  kChoice,   // one of `choices` (e.g. gamma_mode: "exact" | "paper")
  kVector,   // a list of reals, each within the bounds, length within [min_length, max_length]
};

using ParamValue = std::variant<double, std::string, std::vector<double>>;

struct ParamSpec {
  std::string name;         // ASCII, as in the model notes (e.g. "rho_n", "t_f", "beta1")
  ParamType type = ParamType::kNumber;
  std::string unit;         // SI unit, "1" for dimensionless, "" for choices
  ParamValue default_value;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;  // true: value must be > min
  bool max_exclusive = false;  // true: value must be < max
  std::string description;
  std::vector<std::string> choices;  // kChoice
  int min_length = 0;                 // kVector
  int max_length = 1 << 20;           // kVector

  // Checks one value against this spec. The Status names the parameter (a vector element as
  // "name/i") and says why with the bounds and unit, e.g. "must be in (0, 100] s".
  Status Check(const ParamValue& value) const;
  // "in (0, 100] s" style text of the bounds, for messages and docs.
  std::string BoundsText() const;
};

// Convenience constructors for schema tables.
ParamSpec Number(std::string name, std::string unit, double def, double min, double max,
                 std::string description);
ParamSpec PositiveNumber(std::string name, std::string unit, double def, double max,
                         std::string description);  // (0, max]
ParamSpec Integer(std::string name, double def, double min, double max, std::string description);
ParamSpec Choice(std::string name, std::string def, std::vector<std::string> choices,
                 std::string description);
ParamSpec Vector(std::string name, std::string unit, std::vector<double> def, double min,
                 double max, int min_length, int max_length, std::string description);

// Fully resolved parameters of one run: every parameter of the schema with its value.
class ParamSet {
 public:
  double number(const std::string& name) const;   // kNumber / kInteger
  int integer(const std::string& name) const;     // kInteger
  const std::string& choice(const std::string& name) const;
  const std::vector<double>& vector(const std::string& name) const;
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  const std::map<std::string, ParamValue>& values() const { return values_; }
  void Set(const std::string& name, ParamValue value) { values_[name] = std::move(value); }

 private:
  std::map<std::string, ParamValue> values_;
};

struct ScenarioInfo {
  std::string id;          // e.g. "ball_plate.position"
  std::string system;      // "ball_plate", "arm", "unicycle"
  std::string controller;  // e.g. "TimeStateController (position)"
  std::string title;
  std::string figures;     // paper figures reproduced, e.g. "Figs. 4-6"
  std::string description;
  std::vector<ParamSpec> params;

  const ParamSpec* FindParam(std::string_view name) const;
};

using ScenarioFactory = std::function<Result<SimulationModel>(const ParamSet&)>;

struct Scenario {
  ScenarioInfo info;
  ScenarioFactory build;  // cross-field validation happens here; errors name the field
};

// Defaults filled in, unknown names and bad values rejected (the Status names the parameter).
Result<ParamSet> ResolveParams(const ScenarioInfo& info,
                               const std::map<std::string, ParamValue>& overrides);

// The built-in scenarios (core/src/scenarios/builtin.cc), in a stable order.
const std::vector<Scenario>& Scenarios();
const Scenario* FindScenario(std::string_view id);

// Resolve + build in one call; a missing id is a NotFound status with field "scenario".
Result<SimulationModel> BuildScenario(std::string_view id,
                                      const std::map<std::string, ParamValue>& overrides,
                                      ParamSet* resolved = nullptr);

}  // namespace rollout::core
