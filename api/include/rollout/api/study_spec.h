#pragma once
// A study: one scenario run over a family of parameter points (the body of POST /api/studies
// and the SPEC.json of `rollout study`):
//   {scenario, params?, vary, seeds?, seed?, keep?, label?}
//   vary = {"grid": [AXIS, ...]}   the cartesian product of the axes (order: study_members.h)
//        | {"zip":  [AXIS, ...]}   axes of equal length, varied together
//        | {"random": {"samples": n, "seed": s, "dists": {PARAM: DIST, ...}}}
//   AXIS = {"param": NAME, "values": [v, ...]}      (a vector parameter takes a list of vectors)
//        | {"param": NAME, "range": {"from": a, "to": b, "steps": n, "log": false}}
//   DIST = {"uniform": [a, b]} | {"normal": [mean, std]} | {"loguniform": [a, b]}
//   seeds: K (default 1) repeats every point with K measurement-noise seeds; seed (default: the
//   `seed` in params, else 0) is the study's seed from which every member's noise seed derives.
//   keep: "summary" | "decimated" (default) | "full" (what the server stores of each member).
// Every generated value is checked against the scenario's bounds here, before anything runs or
// is stored; errors carry the JSON pointer of the offending value ("/vary/grid/0/values/3",
// "/vary/grid/1/range/steps") and the bound.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "rollout/api/codec.h"
#include "rollout/core/scenario.h"

namespace rollout::api {

enum class StudyKeep { kSummary, kDecimated, kFull };
const char* ToString(StudyKeep keep);  // "summary" | "decimated" | "full"
// keep = decimated: at most this many sample rows are stored per member (evenly spaced by
// index, the first and every k-th row with k = ceil(rows / kDecimatedRows)).
inline constexpr std::int64_t kDecimatedRows = 1000;

enum class StudyVaryKind { kGrid, kZip, kRandom };
const char* ToString(StudyVaryKind kind);  // "grid" | "zip" | "random"

enum class StudyDistKind { kUniform, kNormal, kLogUniform };

// One varied parameter of a grid or zip, its values expanded (a range becomes its `steps`
// values) and each checked against the parameter's spec.
struct StudyAxis {
  std::string param;
  std::vector<core::ParamValue> values;
};

// One random parameter: uniform on [a, b], normal (mean a, std b), log-uniform on [a, b].
struct StudyDist {
  std::string param;
  StudyDistKind kind = StudyDistKind::kUniform;
  double a = 0.0;
  double b = 1.0;
};

struct StudySpec {
  std::string scenario;
  std::map<std::string, core::ParamValue> params;  // fixed overrides of every member
  StudyVaryKind kind = StudyVaryKind::kGrid;
  std::vector<StudyAxis> axes;           // grid, zip
  std::int64_t samples = 0;              // random
  std::uint64_t random_seed = 0;         // random: seed of the sampled points
  std::vector<StudyDist> dists;          // random, in the order of the parameter names
  std::int64_t seeds = 1;                // noise seeds per point, >= 1
  std::uint64_t seed = 0;                // the study's seed (members' noise seeds)
  StudyKeep keep = StudyKeep::kDecimated;
  std::string label;
  Json vary;                             // the `vary` object as given (echoed by the API)

  std::int64_t points() const;           // parameter points
  std::int64_t members() const { return points() * seeds; }
};

struct StudyLimits {
  // A study of more members is refused (422 at "/vary", or "/seeds" when the repeats push it
  // over), before anything is generated. The server's --max-study-members.
  std::int64_t max_members = 100'000;
};

// Parses and validates a study document (see the header comment). nullopt with one FieldError
// per problem found (at least one) on failure. `body` must come from api::ParseJson.
std::optional<StudySpec> ParseStudySpec(const Json& body, std::vector<FieldError>& errors,
                                        const StudyLimits& limits = {});

// The spec as the API shows it: {scenario, params, vary, seeds, seed, keep, label}.
Json ToJson(const StudySpec& spec);

// The `steps` values of a range, both ends included: linear a + (b - a) k / (n - 1), or
// geometric a (b / a)^(k / (n - 1)) with `log`; the first is exactly a and the last exactly b.
std::vector<double> RangeValues(double from, double to, std::int64_t steps, bool log);

}  // namespace rollout::api
