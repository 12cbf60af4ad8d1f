// Study specs (api/study_spec.h) and their members (api/study_members.h): exact range values,
// the documented cartesian order, deterministic seeds, and a 422-style error naming the pointer
// and the bound for every kind of bad input.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "rollout/api/json_parse.h"
#include "rollout/api/study_members.h"
#include "rollout/api/study_spec.h"
#include "rollout/api/study_table.h"
#include "rollout/core/summary_figures.h"

namespace {

using rollout::api::FieldError;
using rollout::api::Json;
using rollout::api::StudySpec;

std::optional<StudySpec> ParseStudyText(const std::string& text, std::vector<FieldError>& errors,
                                        std::int64_t cap = 100'000) {
  rollout::api::JsonParseError pe;
  auto body = rollout::api::ParseJson(text, pe);
  REQUIRE(body);
  rollout::api::StudyLimits limits;
  limits.max_members = cap;
  return rollout::api::ParseStudySpec(*body, errors, limits);
}

// The one error of a refused study (pointer, message).
FieldError OnlyStudyError(const std::string& text, std::int64_t cap = 100'000) {
  std::vector<FieldError> errors;
  auto spec = ParseStudyText(text, errors, cap);
  CHECK_FALSE(spec);
  REQUIRE(errors.size() == 1);
  return errors.front();
}

const rollout::core::ScenarioInfo& StudyScenarioInfo(const std::string& id) {
  return rollout::core::FindScenario(id)->info;
}

}  // namespace

TEST_CASE("a linear range has steps values from from to to, both ends exact", "[api][study]") {
  const auto v = rollout::api::RangeValues(0.1, 0.7, 7, false);
  REQUIRE(v.size() == 7);
  CHECK(v.front() == 0.1);
  CHECK(v.back() == 0.7);
  for (int k = 0; k < 7; ++k) CHECK(v[k] == Approx(0.1 + 0.1 * k).epsilon(1e-15));
  const auto two = rollout::api::RangeValues(-3.0, 5.0, 2, false);
  CHECK(two == std::vector<double>{-3.0, 5.0});
  // A descending range is fine.
  CHECK(rollout::api::RangeValues(3.0, 1.0, 3, false) == std::vector<double>{3.0, 2.0, 1.0});
}

TEST_CASE("a log range is geometric with both ends exact", "[api][study]") {
  const auto v = rollout::api::RangeValues(1e-3, 10.0, 5, true);
  REQUIRE(v.size() == 5);
  CHECK(v.front() == 1e-3);
  CHECK(v.back() == 10.0);
  // Ratio 10 between neighbours: (1e-3, 1e-2, 1e-1, 1, 10) to within pow's last-bit rounding.
  for (int k = 0; k < 5; ++k) CHECK(v[k] == Approx(std::pow(10.0, k - 3)).epsilon(1e-14));
}

TEST_CASE("a grid is the cartesian product, the last axis varying fastest", "[api][study]") {
  std::vector<FieldError> errors;
  auto spec = ParseStudyText(
      R"({"scenario":"unicycle.circle_start","vary":{"grid":[
          {"param":"t_f","values":[1,2,3]},
          {"param":"start_angle_deg","range":{"from":0,"to":90,"steps":4}}]}})",
      errors);
  REQUIRE(spec);
  CHECK(spec->points() == 12);
  CHECK(spec->members() == 12);
  CHECK(spec->keep == rollout::api::StudyKeep::kDecimated);
  const auto& info = StudyScenarioInfo("unicycle.circle_start");
  const double angles[4] = {0, 30, 60, 90};
  for (int i = 0; i < 12; ++i) {
    const auto m = rollout::api::ExpandMember(*spec, info, i);
    CHECK(std::get<double>(m.params.at("t_f")) == 1.0 + i / 4);
    CHECK(std::get<double>(m.params.at("start_angle_deg")) == angles[i % 4]);
    CHECK(m.replica == 0);
    CHECK(m.point == i);
  }
  const auto cols = rollout::api::VariedColumns(*spec, info);
  REQUIRE(cols.size() == 2);
  CHECK(cols[0].name == "t_f");
  CHECK(cols[0].unit == "s");
  CHECK(cols[1].name == "start_angle_deg");
  CHECK(cols[1].unit == "deg");
}

TEST_CASE("zip varies lists together, vectors spread as one column per element", "[api][study]") {
  std::vector<FieldError> errors;
  auto spec = ParseStudyText(
      R"({"scenario":"unicycle.straight","vary":{"zip":[
          {"param":"x0","values":[[-10,0,0],[-5,1,0.5]]},
          {"param":"t_f","values":[2,4]}]}})",
      errors);
  REQUIRE(spec);
  CHECK(spec->members() == 2);
  const auto& info = StudyScenarioInfo("unicycle.straight");
  const auto cols = rollout::api::VariedColumns(*spec, info);
  REQUIRE(cols.size() == 4);
  CHECK(cols[0].name == "x0[0]");
  CHECK(cols[0].unit == "m");
  CHECK(cols[2].name == "x0[2]");
  CHECK(cols[2].unit == "rad");
  CHECK(cols[3].name == "t_f");
  const auto m1 = rollout::api::ExpandMember(*spec, info, 1);
  CHECK(std::get<std::vector<double>>(m1.params.at("x0")) == std::vector<double>{-5, 1, 0.5});
  CHECK(std::get<double>(m1.params.at("t_f")) == 4.0);
  const Json v = rollout::api::VariedValues(cols, m1);
  CHECK(v == Json{{"x0[0]", -5.0}, {"x0[1]", 1.0}, {"x0[2]", 0.5}, {"t_f", 4.0}});
}

TEST_CASE("seeds repeat each point with distinct deterministic noise seeds", "[api][study]") {
  std::vector<FieldError> errors;
  const std::string text =
      R"({"scenario":"ball_plate.simultaneous_perturbed","seed":7,"seeds":3,
          "vary":{"grid":[{"param":"seed","values":[1]}]}})";
  // Varying `seed` and repeating with noise seeds contradict each other.
  CHECK(OnlyStudyError(text).pointer == "/seeds");
  auto spec = ParseStudyText(
      R"({"scenario":"ball_plate.simultaneous_perturbed","seed":7,"seeds":3,
          "vary":{"grid":[{"param":"duration","values":[5,6]}]}})",
      errors);
  REQUIRE(spec);
  CHECK(spec->members() == 6);
  const auto& info = StudyScenarioInfo("ball_plate.simultaneous_perturbed");
  std::set<std::uint64_t> seeds;
  for (int i = 0; i < 6; ++i) {
    const auto m = rollout::api::ExpandMember(*spec, info, i);
    CHECK(m.point == i / 3);
    CHECK(m.replica == i % 3);
    CHECK(m.seed == rollout::api::MemberSeed(7, i));
    CHECK(m.seed < (std::uint64_t{1} << 53));  // exact as the double `seed` parameter
    CHECK(std::get<double>(m.params.at("seed")) == static_cast<double>(m.seed));
    seeds.insert(m.seed);
  }
  CHECK(seeds.size() == 6);
  // The derivation is a fixed function: the same (seed, index) always, another seed differs.
  CHECK(rollout::api::MemberSeed(7, 4) == rollout::api::MemberSeed(7, 4));
  CHECK(rollout::api::MemberSeed(7, 4) != rollout::api::MemberSeed(8, 4));
  const auto cols = rollout::api::VariedColumns(*spec, info);
  REQUIRE(cols.size() == 2);
  CHECK(cols[1].name == "seed");
}

TEST_CASE("random points are reproducible, in range, and roughly uniform", "[api][study]") {
  std::vector<FieldError> errors;
  auto spec = ParseStudyText(
      R"({"scenario":"unicycle.circle_start","vary":{"random":{"samples":4000,"seed":42,
          "dists":{"start_angle_deg":{"uniform":[10,20]},"t_f":{"loguniform":[0.5,8]}}}}})",
      errors);
  REQUIRE(spec);
  CHECK(spec->members() == 4000);
  const auto& info = StudyScenarioInfo("unicycle.circle_start");
  double sum = 0, log_sum = 0;
  for (int i = 0; i < 4000; ++i) {
    const auto m = rollout::api::ExpandMember(*spec, info, i);
    const double a = std::get<double>(m.params.at("start_angle_deg"));
    const double t = std::get<double>(m.params.at("t_f"));
    REQUIRE(a >= 10.0);
    REQUIRE(a <= 20.0);
    REQUIRE(t >= 0.5);
    REQUIRE(t <= 8.0);
    sum += a;
    log_sum += std::log2(t);
    CHECK(rollout::api::ExpandMember(*spec, info, i).params == m.params);
  }
  // Means: 15 and log2 = 1 (log-uniform on [2^-1, 2^3]); the standard error of 4000 uniform
  // draws of width 10 is 10 / sqrt(12 * 4000) = 0.046 and of width 4 is 0.018: 5 sigma bounds.
  CHECK(std::abs(sum / 4000 - 15.0) < 0.23);
  CHECK(std::abs(log_sum / 4000 - 1.0) < 0.09);
}

TEST_CASE("normal samples outside the bounds are refused before anything runs", "[api][study]") {
  const FieldError e = OnlyStudyError(
      R"({"scenario":"unicycle.circle_start","vary":{"random":{"samples":1000,
          "dists":{"start_angle_deg":{"normal":[5,10]}}}}})");
  CHECK(e.pointer == "/vary/random/dists/start_angle_deg");
  CHECK_THAT(e.message, Catch::Contains("[0, 360) deg"));
  CHECK(OnlyStudyError(R"({"scenario":"unicycle.circle_start","vary":{"random":{"samples":3,
          "dists":{"start_angle_deg":{"normal":[5,0]}}}}})")
            .pointer == "/vary/random/dists/start_angle_deg/normal/1");
}

TEST_CASE("bad studies name the pointer and the bound", "[api][study]") {
  const std::string head = R"({"scenario":"unicycle.circle_start","vary":)";
  auto err = [&](const std::string& vary) { return OnlyStudyError(head + vary + "}"); };

  FieldError e = err(R"({"grid":[{"param":"t_f","values":[1,2,3,-1]}]})");
  CHECK(e.pointer == "/vary/grid/0/values/3");
  CHECK_THAT(e.message, Catch::Contains("[0.001, 100] s"));

  e = err(R"({"grid":[{"param":"t_f","values":[1]},{"param":"radius","range":{"from":1,"to":2,"steps":1}}]})");
  CHECK(e.pointer == "/vary/grid/1/range/steps");
  CHECK_THAT(e.message, Catch::Contains(">= 2"));
  CHECK(err(R"({"grid":[{"param":"radius","range":{"from":1,"to":2,"steps":2.5}}]})").pointer ==
        "/vary/grid/0/range/steps");
  CHECK(err(R"({"grid":[{"param":"radius","range":{"from":1,"to":2000,"steps":3}}]})").pointer ==
        "/vary/grid/0/range/to");
  CHECK(err(R"({"grid":[{"param":"radius","range":{"from":0,"to":2,"steps":3,"log":true}}]})")
            .pointer == "/vary/grid/0/range/from");
  CHECK(err(R"({"grid":[{"param":"colour","values":[1]}]})").pointer == "/vary/grid/0/param");
  CHECK(err(R"({"grid":[{"param":"t_f","values":[]}]})").pointer == "/vary/grid/0/values");
  CHECK(err(R"({"grid":[]})").pointer == "/vary/grid");
  e = err(R"({"grid":[{"param":"t_f","values":[1]},{"param":"t_f","values":[2]}]})");
  CHECK(e.pointer == "/vary/grid/1/param");
  CHECK_THAT(e.message, Catch::Contains("/vary/grid/0"));
  CHECK(err(R"({"zip":[{"param":"t_f","values":[1,2]},{"param":"radius","values":[1]}]})").pointer ==
        "/vary/zip/1");
  CHECK(err(R"({"grid":[{"param":"gamma_mode","values":["exact","nope"]}]})").pointer ==
        "/vary/grid/0/values/1");
  CHECK(err(R"({"grid":[{"param":"gamma_mode","range":{"from":1,"to":2,"steps":2}}]})").pointer ==
        "/vary/grid/0/range");
  CHECK(err(R"({"sweep":[]})").pointer == "/vary/sweep");
  CHECK(err(R"({"grid":[],"zip":[]})").pointer == "/vary");

  // A vector of the wrong length, an element out of bounds.
  const std::string straight = R"({"scenario":"unicycle.straight","vary":{"grid":[{"param":"x0","values":)";
  e = OnlyStudyError(straight + R"([[1,2,3],[1,2]]}]}})");
  CHECK(e.pointer == "/vary/grid/0/values/1");
  CHECK_THAT(e.message, Catch::Contains("3"));
  CHECK(OnlyStudyError(straight + R"([[1,2e9,3]]}]}})").pointer == "/vary/grid/0/values/0/1");

  // seeds, keep, unknown fields, scenario.
  CHECK(OnlyStudyError(head + R"({"grid":[{"param":"t_f","values":[1]}]},"seeds":0})").pointer ==
        "/seeds");
  CHECK(OnlyStudyError(head + R"({"grid":[{"param":"t_f","values":[1]}]},"seeds":2})").pointer ==
        "/seeds");  // no noise in this scenario
  CHECK(OnlyStudyError(head + R"({"grid":[{"param":"t_f","values":[1]}]},"keep":"all"})").pointer ==
        "/keep");
  CHECK(OnlyStudyError(head + R"({"grid":[{"param":"t_f","values":[1]}]},"colour":1})").pointer ==
        "/colour");
  CHECK(OnlyStudyError(R"({"scenario":"nope","vary":{"grid":[]}})").pointer == "/scenario");
  CHECK(OnlyStudyError(R"({"scenario":"unicycle.straight"})").pointer == "/vary");
  CHECK(OnlyStudyError(head + R"({"grid":[{"param":"t_f","values":[1]}]},"params":{"t_f":0}})")
            .pointer == "/params/t_f");
}

TEST_CASE("a study over the cap is refused without generating it", "[api][study]") {
  // 10^5 x 10^5 = 10^10 points: refused from the axis lengths alone.
  FieldError e = OnlyStudyError(
      R"({"scenario":"unicycle.circle_start","vary":{"grid":[
          {"param":"t_f","range":{"from":1,"to":2,"steps":100000}},
          {"param":"radius","range":{"from":1,"to":2,"steps":100000}}]}})");
  CHECK(e.pointer == "/vary");
  CHECK_THAT(e.message, Catch::Contains("over the cap of 100000"));
  e = OnlyStudyError(R"({"scenario":"unicycle.circle_start","vary":{"grid":[
          {"param":"t_f","range":{"from":1,"to":2,"steps":4}},
          {"param":"radius","values":[1,2,3]}]}})", 10);
  CHECK(e.pointer == "/vary");
  CHECK_THAT(e.message, Catch::Contains("12 members, over the cap of 10"));
  e = OnlyStudyError(R"({"scenario":"unicycle.circle_start","vary":{"grid":[
          {"param":"t_f","range":{"from":1,"to":2,"steps":1000000000}}]}})");
  CHECK(e.pointer == "/vary/grid/0/range/steps");
  e = OnlyStudyError(R"({"scenario":"ball_plate.simultaneous_perturbed","seeds":6,
          "vary":{"grid":[{"param":"duration","values":[5,6]}]}})", 10);
  CHECK(e.pointer == "/seeds");
  CHECK_THAT(e.message, Catch::Contains("12 members"));
}

TEST_CASE("the members table sorts, writes CSV and summarises figures", "[api][study]") {
  using rollout::api::StudyMemberRow;
  std::vector<StudyMemberRow> rows(4);
  const double errs[4] = {3e-12, 1e-12, 4e-12, 2e-12};
  for (int i = 0; i < 4; ++i) {
    rows[i].member = i;
    rows[i].run_id = "r" + std::to_string(i);
    rows[i].status = i == 3 ? "failed" : "succeeded";
    rows[i].varied = {{"t_f", 1.0 + i}};
    rows[i].summary = {{"arrival_error", errs[i]}, {"end_t", 1.2 * (1 + i)}};
  }
  const auto figures = rollout::api::FigureNames("unicycle.circle_start", rows);
  // Catalogue order: end_t comes before arrival_error in a unicycle summary.
  CHECK(figures == std::vector<std::string>{"end_t", "arrival_error"});
  const auto cols = rollout::api::MembersColumns(
      "unicycle.circle_start", {{"t_f", "s", "t_f", -1}}, figures);
  REQUIRE(cols.size() == 6);
  CHECK(cols[5].unit == "m");
  // Succeeded members only: arrival_error over {3, 1, 4} e-12.
  const Json stats = rollout::api::SummaryStatistics("unicycle.circle_start", rows);
  CHECK(stats["arrival_error"]["min"] == 1e-12);
  CHECK(stats["arrival_error"]["median"] == 3e-12);
  CHECK(stats["arrival_error"]["max"] == 4e-12);
  CHECK(stats["arrival_error"]["count"] == 3);
  CHECK(stats["arrival_error"]["unit"] == "m");
  CHECK(stats["end_t"]["median"] == Approx(2.4));

  auto sorted = rows;
  REQUIRE(rollout::api::SortMemberRows(sorted, cols, "arrival_error", true));
  CHECK(sorted[0].member == 2);
  CHECK(sorted[3].member == 1);
  CHECK_FALSE(rollout::api::SortMemberRows(sorted, cols, "colour", false));

  std::ostringstream csv;
  rollout::api::WriteMembersCsvHeader(csv, {"a study"}, cols);
  rollout::api::WriteMembersCsvRow(csv, rows[1], cols);
  CHECK(csv.str() ==
        "# a study\n# units: t_f=s, end_t=s, arrival_error=m\n"
        "member,run_id,status,t_f,end_t,arrival_error\n1,r1,succeeded,2,2.4,1e-12\n");
}

TEST_CASE("every scenario lists its summary figures with units", "[api][study]") {
  for (const auto& s : rollout::core::Scenarios()) {
    INFO(s.info.id);
    const auto& figures = rollout::core::SummaryFigures(s.info.id);
    CHECK(figures.size() >= 5);
    for (const auto& f : figures) {
      INFO(f.name);
      CHECK_FALSE(f.unit.empty());
      CHECK_FALSE(f.description.empty());
    }
    const Json j = rollout::api::ToJson(s.info);
    CHECK(j["summary"].size() == figures.size());
  }
  CHECK(rollout::core::DescribeSummaryFigure("unicycle.circle_start", "peak_v").unit == "m/s");
  CHECK(rollout::core::DescribeSummaryFigure("unicycle.circle_start", "peak_v_t").unit == "s");
  CHECK(rollout::core::DescribeSummaryFigure("unicycle.circle_start", "arrival_error").unit == "m");
}
