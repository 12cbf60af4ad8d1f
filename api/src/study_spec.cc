#include "rollout/api/study_spec.h"

#include <cmath>
#include <set>

#include "rollout/api/run_request.h"
#include "rollout/api/study_members.h"
#include "request_fields.h"

namespace rollout::api {
namespace {

// Seeds are exact as doubles (the `seed` parameter is an integer in [0, 2^53]).
constexpr double kMaxSeed = 9007199254740992.0;

std::string Num(double v) { return FormatDouble(v); }

bool IsNonNegativeInteger(const Json& v) {
  return v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0);
}

void UnknownKeys(const Json& obj, const std::set<std::string>& known, const std::string& at,
                 std::vector<FieldError>& errors) {
  for (const auto& [key, value] : obj.items()) {
    if (known.count(key) == 0) errors.push_back({at + "/" + PointerToken(key), "unknown field"});
  }
}

// A core Status field is "name" or "name/i" (vector element): the element part goes after the
// value's pointer.
std::string ElementSuffix(const std::string& field) {
  const auto slash = field.find('/');
  return slash == std::string::npos ? "" : field.substr(slash);
}

// One JSON value of a parameter, typed and checked against its spec. nullopt + error at `at`.
std::optional<core::ParamValue> ReadValue(const core::ParamSpec& spec, const Json& v,
                                          const std::string& at, std::vector<FieldError>& errors) {
  core::ParamValue value;
  switch (spec.type) {
    case core::ParamType::kNumber:
    case core::ParamType::kInteger:
      if (!v.is_number()) {
        errors.push_back({at, std::string("must be a number, ") + spec.BoundsText()});
        return std::nullopt;
      }
      value = v.get<double>();
      break;
    case core::ParamType::kChoice:
      if (!v.is_string()) {
        errors.push_back({at, "must be a string, " + spec.BoundsText()});
        return std::nullopt;
      }
      value = v.get<std::string>();
      break;
    case core::ParamType::kVector: {
      if (!v.is_array()) {
        errors.push_back({at, "must be an array of numbers (a value of " + spec.name + ")"});
        return std::nullopt;
      }
      std::vector<double> vec;
      for (size_t i = 0; i < v.size(); ++i) {
        if (!v[i].is_number()) {
          errors.push_back({at + "/" + std::to_string(i), "must be a number"});
          return std::nullopt;
        }
        vec.push_back(v[i].get<double>());
      }
      value = std::move(vec);
      break;
    }
  }
  if (core::Status s = spec.Check(value); !s.ok()) {
    errors.push_back({at + ElementSuffix(s.field()), spec.name + " " + s.message()});
    return std::nullopt;
  }
  return value;
}

struct AxisContext {
  const core::ScenarioInfo& info;
  std::int64_t cap;
};

// {param, values} | {param, range}; `at` is "/vary/grid/i". Appends the axis or an error.
void ReadAxis(const Json& a, const std::string& at, const AxisContext& ctx,
              std::map<std::string, std::string>& seen, std::vector<StudyAxis>& axes,
              std::vector<FieldError>& errors) {
  if (!a.is_object()) {
    errors.push_back({at, "must be an object {param, values} or {param, range}"});
    return;
  }
  UnknownKeys(a, {"param", "values", "range"}, at, errors);
  const auto p = a.find("param");
  if (p == a.end() || !p->is_string()) {
    errors.push_back({at + "/param", p == a.end() ? "is required" : "must be a string"});
    return;
  }
  const std::string name = p->get<std::string>();
  const core::ParamSpec* spec = ctx.info.FindParam(name);
  if (spec == nullptr) {
    errors.push_back({at + "/param", "unknown parameter '" + name + "' of scenario " +
                                         ctx.info.id + " (see GET /api/scenarios/" +
                                         ctx.info.id + ")"});
    return;
  }
  if (auto [it, fresh] = seen.emplace(name, at); !fresh) {
    errors.push_back({at + "/param", "'" + name + "' is varied twice (also at " + it->second + ")"});
    return;
  }
  const auto values = a.find("values");
  const auto range = a.find("range");
  if ((values == a.end()) == (range == a.end())) {
    errors.push_back({at, "needs exactly one of 'values' and 'range'"});
    return;
  }
  StudyAxis axis;
  axis.param = name;
  if (values != a.end()) {
    if (!values->is_array()) {
      errors.push_back({at + "/values", "must be an array"});
      return;
    }
    if (values->empty()) {
      errors.push_back({at + "/values", "must not be empty"});
      return;
    }
    if (static_cast<std::int64_t>(values->size()) > ctx.cap) {
      errors.push_back({at + "/values", "has " + std::to_string(values->size()) +
                                            " values, over the cap of " + std::to_string(ctx.cap) +
                                            " members"});
      return;
    }
    bool good = true;
    for (size_t i = 0; i < values->size(); ++i) {
      auto v = ReadValue(*spec, (*values)[i], at + "/values/" + std::to_string(i), errors);
      if (!v) {
        good = false;
        continue;
      }
      axis.values.push_back(std::move(*v));
    }
    if (good) axes.push_back(std::move(axis));
    return;
  }
  // A range of numbers.
  const std::string rat = at + "/range";
  if (spec->type != core::ParamType::kNumber && spec->type != core::ParamType::kInteger) {
    errors.push_back({rat, "a range needs a number parameter; give '" + name + "' a 'values' list"});
    return;
  }
  if (!range->is_object()) {
    errors.push_back({rat, "must be an object {from, to, steps, log?}"});
    return;
  }
  UnknownKeys(*range, {"from", "to", "steps", "log"}, rat, errors);
  const size_t before = errors.size();
  double ends[2] = {0.0, 0.0};
  const char* end_names[2] = {"from", "to"};
  for (int e = 0; e < 2; ++e) {
    const auto v = range->find(end_names[e]);
    const std::string eat = rat + "/" + end_names[e];
    if (v == range->end()) {
      errors.push_back({eat, "is required"});
    } else if (auto value = ReadValue(*spec, *v, eat, errors)) {
      ends[e] = std::get<double>(*value);
    }
  }
  bool log = false;
  if (auto l = range->find("log"); l != range->end()) {
    if (!l->is_boolean()) {
      errors.push_back({rat + "/log", "must be true or false"});
    } else {
      log = l->get<bool>();
    }
  }
  std::int64_t steps = 0;
  const auto s = range->find("steps");
  const double max_steps = static_cast<double>(ctx.cap);
  if (s == range->end()) {
    errors.push_back({rat + "/steps", "is required (an integer >= 2)"});
  } else if (!s->is_number() || s->get<double>() != std::floor(s->get<double>())) {
    errors.push_back({rat + "/steps", "must be an integer >= 2"});
  } else if (s->get<double>() < 2) {
    errors.push_back({rat + "/steps", "must be >= 2 (both ends are included), got " +
                                          Num(s->get<double>())});
  } else if (s->get<double>() > max_steps) {
    errors.push_back({rat + "/steps", "must be <= " + std::to_string(ctx.cap) +
                                          " (the cap of members of a study)"});
  } else {
    steps = static_cast<std::int64_t>(s->get<double>());
  }
  if (errors.size() != before) return;
  if (log && !(ends[0] > 0.0 && ends[1] > 0.0)) {
    errors.push_back({rat + "/" + (ends[0] > 0.0 ? "to" : "from"),
                      "a log range needs from > 0 and to > 0"});
    return;
  }
  for (double v : RangeValues(ends[0], ends[1], steps, log)) {
    // The ends are checked; an inner value can only fail an integer parameter's integrality.
    if (core::Status st = spec->Check(v); !st.ok()) {
      errors.push_back({rat + "/steps", "gives " + name + " = " + Num(v) + ", which " +
                                            st.message() + "; choose steps so every value fits"});
      return;
    }
    axis.values.emplace_back(v);
  }
  axes.push_back(std::move(axis));
}

void ReadRandom(const Json& r, const core::ScenarioInfo& info, std::int64_t cap, StudySpec& spec,
                std::vector<FieldError>& errors) {
  const std::string at = "/vary/random";
  if (!r.is_object()) {
    errors.push_back({at, "must be an object {samples, seed?, dists}"});
    return;
  }
  UnknownKeys(r, {"samples", "seed", "dists"}, at, errors);
  const size_t before = errors.size();
  const auto n = r.find("samples");
  if (n == r.end()) {
    errors.push_back({at + "/samples", "is required (an integer >= 1)"});
  } else if (!n->is_number_integer() || n->get<std::int64_t>() < 1) {
    errors.push_back({at + "/samples", "must be an integer >= 1"});
  } else if (n->get<std::int64_t>() > cap) {
    errors.push_back({at + "/samples", "must be <= " + std::to_string(cap) +
                                           " (the cap of members of a study)"});
  } else {
    spec.samples = n->get<std::int64_t>();
  }
  if (auto s = r.find("seed"); s != r.end()) {
    if (!IsNonNegativeInteger(*s)) {
      errors.push_back({at + "/seed", "must be a non-negative integer"});
    } else {
      spec.random_seed = s->get<std::uint64_t>();
    }
  }
  const auto d = r.find("dists");
  if (d == r.end() || !d->is_object() || d->empty()) {
    errors.push_back({at + "/dists", d == r.end() ? "is required" : "must be a non-empty object {param: distribution}"});
    return;
  }
  for (const auto& [name, dist] : d->items()) {
    const std::string dat = at + "/dists/" + PointerToken(name);
    const core::ParamSpec* ps = info.FindParam(name);
    if (ps == nullptr) {
      errors.push_back({dat, "unknown parameter '" + name + "' of scenario " + info.id});
      continue;
    }
    if (ps->type != core::ParamType::kNumber) {
      errors.push_back({dat, "random values need a real-valued parameter; '" + name +
                                 "' is not (use a grid)"});
      continue;
    }
    if (!dist.is_object() || dist.size() != 1) {
      errors.push_back({dat, "must be one of {\"uniform\": [a, b]}, {\"normal\": [mean, std]}, "
                             "{\"loguniform\": [a, b]}"});
      continue;
    }
    const std::string kind = dist.begin().key();
    const Json& ab = dist.begin().value();
    StudyDist sd;
    sd.param = name;
    const std::string kat = dat + "/" + PointerToken(kind);
    if (kind == "uniform") sd.kind = StudyDistKind::kUniform;
    else if (kind == "normal") sd.kind = StudyDistKind::kNormal;
    else if (kind == "loguniform") sd.kind = StudyDistKind::kLogUniform;
    else {
      errors.push_back({kat, "unknown distribution (uniform, normal, loguniform)"});
      continue;
    }
    if (!ab.is_array() || ab.size() != 2 || !ab[0].is_number() || !ab[1].is_number()) {
      errors.push_back({kat, "must be an array of two numbers"});
      continue;
    }
    sd.a = ab[0].get<double>();
    sd.b = ab[1].get<double>();
    if (sd.kind == StudyDistKind::kNormal) {
      if (!(sd.b > 0.0)) {
        errors.push_back({kat + "/1", "the standard deviation must be > 0"});
        continue;
      }
    } else {
      if (!(sd.a < sd.b)) {
        errors.push_back({kat + "/1", "must be > the lower end " + Num(sd.a)});
        continue;
      }
      if (sd.kind == StudyDistKind::kLogUniform && !(sd.a > 0.0)) {
        errors.push_back({kat + "/0", "a log-uniform distribution needs a > 0"});
        continue;
      }
      bool good = true;
      for (int e = 0; e < 2; ++e) {
        if (core::Status st = ps->Check(e == 0 ? sd.a : sd.b); !st.ok()) {
          errors.push_back({kat + "/" + std::to_string(e), name + " " + st.message()});
          good = false;
        }
      }
      if (!good) continue;
    }
    spec.dists.push_back(sd);
  }
  if (errors.size() != before) return;
  // Every drawn value within the bounds (a normal distribution can leave them; uniform ones
  // can reach an exclusive end only by rounding).
  for (size_t i = 0; i < spec.dists.size(); ++i) {
    const StudyDist& sd = spec.dists[i];
    const core::ParamSpec* ps = info.FindParam(sd.param);
    for (std::int64_t p = 0; p < spec.samples; ++p) {
      const double v = SampleDist(sd, spec.random_seed, p, i, spec.dists.size());
      if (core::Status st = ps->Check(v); !st.ok()) {
        errors.push_back({at + "/dists/" + PointerToken(sd.param),
                          "sample " + std::to_string(p) + " draws " + sd.param + " = " + Num(v) +
                              ", which " + st.message() + "; narrow the distribution"});
        return;
      }
    }
  }
}

}  // namespace

const char* ToString(StudyKeep keep) {
  switch (keep) {
    case StudyKeep::kSummary: return "summary";
    case StudyKeep::kDecimated: return "decimated";
    case StudyKeep::kFull: return "full";
  }
  return "decimated";
}

const char* ToString(StudyVaryKind kind) {
  switch (kind) {
    case StudyVaryKind::kGrid: return "grid";
    case StudyVaryKind::kZip: return "zip";
    case StudyVaryKind::kRandom: return "random";
  }
  return "grid";
}

std::int64_t StudySpec::points() const {
  if (kind == StudyVaryKind::kRandom) return samples;
  if (axes.empty()) return 0;
  if (kind == StudyVaryKind::kZip) return static_cast<std::int64_t>(axes.front().values.size());
  std::int64_t n = 1;
  for (const auto& a : axes) n *= static_cast<std::int64_t>(a.values.size());
  return n;
}

std::vector<double> RangeValues(double from, double to, std::int64_t steps, bool log) {
  std::vector<double> v(static_cast<size_t>(steps));
  const double last = static_cast<double>(steps - 1);
  for (std::int64_t k = 0; k < steps; ++k) {
    const double f = static_cast<double>(k) / last;
    v[static_cast<size_t>(k)] = log ? from * std::pow(to / from, f) : from + (to - from) * f;
  }
  v.front() = from;
  v.back() = to;
  return v;
}

std::optional<StudySpec> ParseStudySpec(const Json& body, std::vector<FieldError>& errors,
                                        const StudyLimits& limits) {
  const size_t errors_before = errors.size();
  if (!body.is_object()) {
    errors.push_back({"", "the study must be a JSON object"});
    return std::nullopt;
  }
  UnknownKeys(body, {"scenario", "params", "vary", "seeds", "seed", "keep", "label"}, "", errors);
  StudySpec spec;
  const core::Scenario* scenario = ParseScenarioField(body, spec.scenario, errors);
  ParseLabelField(body, spec.label, errors);
  if (auto it = body.find("keep"); it != body.end()) {
    if (*it == "summary") spec.keep = StudyKeep::kSummary;
    else if (*it == "decimated") spec.keep = StudyKeep::kDecimated;
    else if (*it == "full") spec.keep = StudyKeep::kFull;
    else errors.push_back({"/keep", "must be one of \"summary\", \"decimated\", \"full\""});
  }
  if (auto it = body.find("seeds"); it != body.end()) {
    if (!it->is_number_integer() || it->get<std::int64_t>() < 1) {
      errors.push_back({"/seeds", "must be an integer >= 1"});
    } else if (it->get<std::int64_t>() > limits.max_members) {
      errors.push_back({"/seeds", "must be <= " + std::to_string(limits.max_members) +
                                      " (the cap of members of a study)"});
    } else {
      spec.seeds = it->get<std::int64_t>();
    }
  }
  std::optional<std::uint64_t> seed;
  if (auto it = body.find("seed"); it != body.end()) {
    if (!IsNonNegativeInteger(*it) || it->get<double>() > kMaxSeed) {
      errors.push_back({"/seed", "must be an integer in [0, 2^53]"});
    } else {
      seed = it->get<std::uint64_t>();
    }
  }
  const auto vary = body.find("vary");
  if (vary == body.end()) {
    errors.push_back({"/vary", "is required: {\"grid\": [...]}, {\"zip\": [...]} or {\"random\": {...}}"});
  } else if (!vary->is_object() || vary->size() != 1) {
    errors.push_back({"/vary", "must have exactly one of \"grid\", \"zip\", \"random\""});
  }
  if (scenario == nullptr) {
    if (errors.size() == errors_before) errors.push_back({"/scenario", "is required"});
    return std::nullopt;
  }
  static const Json kNoParams;
  const auto params = body.find("params");
  spec.params = ParamsFromJson(params == body.end() ? kNoParams : *params, scenario->info, errors);
  if (!seed) {
    if (auto p = spec.params.find("seed"); p != spec.params.end()) {
      if (const double* v = std::get_if<double>(&p->second)) seed = static_cast<std::uint64_t>(*v);
    }
  }
  spec.seed = seed.value_or(0);

  if (vary != body.end() && vary->is_object() && vary->size() == 1) {
    spec.vary = *vary;
    const std::string kind = vary->begin().key();
    const Json& v = vary->begin().value();
    const AxisContext ctx{scenario->info, limits.max_members};
    if (kind == "grid" || kind == "zip") {
      spec.kind = kind == "grid" ? StudyVaryKind::kGrid : StudyVaryKind::kZip;
      const std::string at = "/vary/" + kind;
      if (!v.is_array() || v.empty()) {
        errors.push_back({at, "must be a non-empty array of {param, values} or {param, range}"});
      } else {
        std::map<std::string, std::string> seen;
        for (size_t i = 0; i < v.size(); ++i) {
          ReadAxis(v[i], at + "/" + std::to_string(i), ctx, seen, spec.axes, errors);
        }
        if (spec.kind == StudyVaryKind::kZip && errors.size() == errors_before) {
          for (size_t i = 1; i < spec.axes.size(); ++i) {
            if (spec.axes[i].values.size() != spec.axes[0].values.size()) {
              errors.push_back({at + "/" + std::to_string(i),
                                "has " + std::to_string(spec.axes[i].values.size()) +
                                    " values but /vary/zip/0 has " +
                                    std::to_string(spec.axes[0].values.size()) +
                                    " (zip varies equal-length lists together)"});
            }
          }
        }
      }
    } else if (kind == "random") {
      spec.kind = StudyVaryKind::kRandom;
      ReadRandom(v, scenario->info, limits.max_members, spec, errors);
    } else {
      errors.push_back({"/vary/" + PointerToken(kind), "unknown kind (grid, zip, random)"});
    }
  }
  const bool varies_seed = [&] {
    for (const auto& a : spec.axes) if (a.param == "seed") return true;
    for (const auto& d : spec.dists) if (d.param == "seed") return true;
    return false;
  }();
  if (spec.seeds > 1 && scenario->info.FindParam("seed") == nullptr) {
    errors.push_back({"/seeds", "scenario " + spec.scenario +
                                    " has no measurement noise (no 'seed' parameter): repeating "
                                    "a point gives the same run"});
  } else if (spec.seeds > 1 && varies_seed) {
    errors.push_back({"/seeds", "cannot repeat with noise seeds while 'seed' itself is varied"});
  }
  if (errors.size() != errors_before) return std::nullopt;

  // The size, without overflow (as a double: a product of axis lengths), before any member
  // is generated.
  double points = 1.0;
  if (spec.kind == StudyVaryKind::kGrid) {
    for (const auto& a : spec.axes) points *= static_cast<double>(a.values.size());
  } else {
    points = static_cast<double>(spec.points());
  }
  const double members = points * static_cast<double>(spec.seeds);
  if (members > static_cast<double>(limits.max_members)) {
    const bool by_seeds = points <= static_cast<double>(limits.max_members);
    errors.push_back({by_seeds ? "/seeds" : "/vary",
                      "the study has " + Num(members) + " members, over the cap of " +
                          std::to_string(limits.max_members) +
                          " (the server's --max-study-members)"});
    return std::nullopt;
  }
  return spec;
}

Json ToJson(const StudySpec& spec) {
  Json params = Json::object();
  for (const auto& [k, v] : spec.params) params[k] = ToJson(v);
  return {{"scenario", spec.scenario}, {"params", params},   {"vary", spec.vary},
          {"seeds", spec.seeds},       {"seed", spec.seed},   {"keep", ToString(spec.keep)},
          {"label", spec.label}};
}

}  // namespace rollout::api
