#pragma once
// The members of a study, computed one at a time from the spec (no list is materialised), so
// the server, the command line and the tests agree on what member i is.
//
// Order. Member i is point p = i / seeds, noise replica k = i % seeds. Grid: the cartesian
// product in row-major order, the FIRST axis varying slowest and the LAST fastest (like nested
// loops written in the order the axes are given): axis j takes value index
// (p / (n_{j+1} ... n_{last})) % n_j. Zip: point p takes value p of every axis. Random: point p
// draws each distribution from counter-based streams (below), independent of the other points.
//
// Seeds. Member i's noise seed is MemberSeed(study seed, i) (SplitMix64 of seed and index, 53
// bits so it is exact as a double); for scenarios with a `seed` parameter it becomes that
// parameter, unless the study varies `seed` itself. The same spec gives the same members, bit
// for bit, on every run and machine with the same libm.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "rollout/api/study_spec.h"

namespace rollout::api {

struct StudyMember {
  std::int64_t index = 0;
  std::int64_t point = 0;
  std::int64_t replica = 0;
  std::map<std::string, core::ParamValue> params;  // the study's params with this point's values
  std::uint64_t seed = 0;                          // the member's noise seed
};

std::uint64_t MemberSeed(std::uint64_t study_seed, std::int64_t member);

// Point `point`'s value of random distribution number `dist_index` of the spec.
double SampleDist(const StudyDist& dist, std::uint64_t random_seed, std::int64_t point,
                  std::size_t dist_index, std::size_t num_dists);

// Precondition: 0 <= index < spec.members().
StudyMember ExpandMember(const StudySpec& spec, const core::ScenarioInfo& info, std::int64_t index);

// The varied columns of the members table: one per varied parameter, named as the parameter;
// a vector parameter spread as "x0[0]", "x0[1]", ... (its longest value's length); then "seed"
// when seeds > 1. Unit from the parameter's spec ("1" for seed).
struct VariedColumn {
  std::string name;
  std::string unit;
  std::string param;
  int element = -1;  // vector element, or -1
};
std::vector<VariedColumn> VariedColumns(const StudySpec& spec, const core::ScenarioInfo& info);

// {column name: value} of one member (numbers, or strings for choice parameters; null for an
// element a shorter vector lacks).
Json VariedValues(const std::vector<VariedColumn>& columns, const StudyMember& member);

}  // namespace rollout::api
