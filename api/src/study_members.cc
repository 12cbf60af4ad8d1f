#include "rollout/api/study_members.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rollout::api {
namespace {

// SplitMix64 (Steele, Lea, Flood 2014): a bijective mix of a 64-bit counter, so every
// (seed, index) pair gets its own well-mixed word without any stored state.
std::uint64_t SplitMix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::uint64_t Stream(std::uint64_t seed, std::uint64_t counter) {
  return SplitMix64(SplitMix64(seed) ^ SplitMix64(counter + 0x632BE59BD9B4E019ULL));
}

// A uniform double in the open interval (0, 1): 53 random bits, centred in their cell.
double Unit(std::uint64_t word) {
  return (static_cast<double>(word >> 11) + 0.5) * 0x1.0p-53;
}

}  // namespace

std::uint64_t MemberSeed(std::uint64_t study_seed, std::int64_t member) {
  return Stream(study_seed, static_cast<std::uint64_t>(member)) >> 11;  // 53 bits
}

double SampleDist(const StudyDist& dist, std::uint64_t random_seed, std::int64_t point,
                  std::size_t dist_index, std::size_t num_dists) {
  // Two uniforms per (point, distribution): counters 2 (point * n + d) and 2 (point * n + d) + 1.
  const std::uint64_t base =
      2 * (static_cast<std::uint64_t>(point) * num_dists + dist_index);
  const double u1 = Unit(Stream(random_seed, base));
  switch (dist.kind) {
    case StudyDistKind::kUniform:
      return std::clamp(dist.a + (dist.b - dist.a) * u1, dist.a, dist.b);
    case StudyDistKind::kLogUniform: {
      const double la = std::log(dist.a);
      const double lb = std::log(dist.b);
      return std::clamp(std::exp(la + (lb - la) * u1), dist.a, dist.b);
    }
    case StudyDistKind::kNormal: {
      // Box-Muller: sqrt(-2 ln u1) cos(2 pi u2) is standard normal for independent uniforms.
      const double u2 = Unit(Stream(random_seed, base + 1));
      return dist.a + dist.b * std::sqrt(-2.0 * std::log(u1)) *
                          std::cos(2.0 * std::numbers::pi * u2);
    }
  }
  return dist.a;
}

StudyMember ExpandMember(const StudySpec& spec, const core::ScenarioInfo& info, std::int64_t index) {
  StudyMember m;
  m.index = index;
  m.point = index / spec.seeds;
  m.replica = index % spec.seeds;
  m.params = spec.params;
  switch (spec.kind) {
    case StudyVaryKind::kGrid: {
      std::int64_t rest = m.point;
      for (size_t j = spec.axes.size(); j-- > 0;) {
        const auto n = static_cast<std::int64_t>(spec.axes[j].values.size());
        m.params[spec.axes[j].param] = spec.axes[j].values[static_cast<size_t>(rest % n)];
        rest /= n;
      }
      break;
    }
    case StudyVaryKind::kZip:
      for (const auto& a : spec.axes) m.params[a.param] = a.values[static_cast<size_t>(m.point)];
      break;
    case StudyVaryKind::kRandom:
      for (size_t d = 0; d < spec.dists.size(); ++d) {
        m.params[spec.dists[d].param] =
            SampleDist(spec.dists[d], spec.random_seed, m.point, d, spec.dists.size());
      }
      break;
  }
  bool varies_seed = false;
  for (const auto& a : spec.axes) varies_seed = varies_seed || a.param == "seed";
  for (const auto& d : spec.dists) varies_seed = varies_seed || d.param == "seed";
  if (varies_seed) {
    if (const double* v = std::get_if<double>(&m.params["seed"])) m.seed = static_cast<std::uint64_t>(*v);
  } else {
    m.seed = MemberSeed(spec.seed, index);
    if (info.FindParam("seed") != nullptr) m.params["seed"] = static_cast<double>(m.seed);
  }
  return m;
}

std::vector<VariedColumn> VariedColumns(const StudySpec& spec, const core::ScenarioInfo& info) {
  std::vector<VariedColumn> cols;
  auto add = [&](const std::string& param, std::size_t length) {
    const core::ParamSpec* ps = info.FindParam(param);
    const std::string unit = ps != nullptr ? ps->unit : "";
    if (ps != nullptr && ps->type == core::ParamType::kVector) {
      // A vector's unit may list one unit per element ("m, m, rad").
      std::vector<std::string> units;
      std::string u = unit;
      for (size_t start = 0;;) {
        const size_t comma = u.find(',', start);
        std::string piece = u.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        piece.erase(0, piece.find_first_not_of(' '));
        units.push_back(piece);
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      for (size_t i = 0; i < length; ++i) {
        const std::string eu = units.size() == length ? units[i] : unit;
        cols.push_back({param + "[" + std::to_string(i) + "]", eu, param, static_cast<int>(i)});
      }
    } else {
      cols.push_back({param, unit, param, -1});
    }
  };
  for (const auto& a : spec.axes) {
    std::size_t length = 0;
    for (const auto& v : a.values) {
      if (const auto* vec = std::get_if<std::vector<double>>(&v)) length = std::max(length, vec->size());
    }
    add(a.param, length);
  }
  for (const auto& d : spec.dists) add(d.param, 0);
  if (spec.seeds > 1) cols.push_back({"seed", "1", "seed", -1});
  return cols;
}

Json VariedValues(const std::vector<VariedColumn>& columns, const StudyMember& member) {
  Json out = Json::object();
  for (const auto& c : columns) {
    if (c.param == "seed" && c.element < 0 && member.params.count("seed") == 0) {
      out[c.name] = member.seed;
      continue;
    }
    auto it = member.params.find(c.param);
    if (it == member.params.end()) {
      out[c.name] = nullptr;
    } else if (c.element >= 0) {
      const auto* vec = std::get_if<std::vector<double>>(&it->second);
      out[c.name] = vec != nullptr && static_cast<size_t>(c.element) < vec->size()
                        ? Json((*vec)[static_cast<size_t>(c.element)])
                        : Json();
    } else if (c.name == "seed" && std::holds_alternative<double>(it->second)) {
      out[c.name] = static_cast<std::uint64_t>(std::get<double>(it->second));
    } else {
      out[c.name] = ToJson(it->second);
    }
  }
  return out;
}

}  // namespace rollout::api
