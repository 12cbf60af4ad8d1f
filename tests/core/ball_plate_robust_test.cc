// Robustness (ball-plate.md sections 9-10): radius +50 %, measurement noise of std 0.002 and the
// negative "variance 0.002" reading, determinism of the seeded noise, the section 10 sweeps of the
// radius and of larger initial states.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "ball_plate_support.h"

using namespace rollout;
using Catch::Matchers::WithinAbs;
using test::RunBallPlate;

namespace {

// e_phys at the tau = 0 instants (t = k * 2 Th = k * 5 s) with t >= t_min.
std::vector<double> PhysicalErrorsAtTauZero(const test::RecordingSink& s, double t_min) {
  std::vector<double> out;
  const int c = s.col("e_phys");
  for (const auto& r : s.rows) {
    const double k = r[0] / 5.0;
    if (r[0] >= t_min - 1e-9 && std::abs(k - std::round(k)) < 1e-9) out.push_back(r[c]);
  }
  return out;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST_CASE("robustness: radius +50 % without noise keeps the nominal timeline", "[ball_plate]") {
  const test::RecordingSink s = RunBallPlate("ball_plate.simultaneous_radius_error");
  const auto changes = s.of_type("coordinate_change");
  REQUIRE(changes.size() == 2);
  CHECK_THAT(changes[0]->t, WithinAbs(10.0, 1e-9));
  CHECK_THAT(changes[1]->t, WithinAbs(20.0, 1e-9));
  // +90.0 deg and -84.1 deg (section 9, 3 digits).
  CHECK_THAT(test::EventValue(*changes[0], "angle") * 180 / std::numbers::pi, WithinAbs(90.0, 0.1));
  CHECK_THAT(test::EventValue(*changes[1], "angle") * 180 / std::numbers::pi, WithinAbs(-84.1, 0.1));
  CHECK_THAT(s.status.t, WithinAbs(25.0, 1e-9));
  CHECK(s.summary_value("stop_reason") == 1.0);
  CHECK(s.summary_value("final_e_phys") < 1e-3);  // 3.8e-4
}

TEST_CASE("robustness: noise std 0.002 converges into a noise band", "[ball_plate]") {
  // Statistical checks only (the reference's random numbers differ): section 10.
  for (double seed : {0.0, 1.0, 2.0, 3.0}) {
    INFO("seed " << seed);
    const test::RecordingSink s = RunBallPlate("ball_plate.simultaneous_perturbed",
                                               {{"seed", seed}, {"output_dt", 0.01}});
    const auto changes = s.of_type("coordinate_change");
    REQUIRE(!changes.empty());
    CHECK_THAT(changes[0]->t, WithinAbs(10.0, 1e-9));  // first change at 10 s in every seed
    CHECK(changes.size() <= 4);
    // The 1e-3 stop test is never met: the run ends at max_cycles = 16 (t = 80 s).
    CHECK_THAT(s.status.t, WithinAbs(80.0, 1e-9));
    CHECK(s.summary_value("stop_reason") == 2.0);
    CHECK(s.summary_value("time_scale_switchings") == 32.0);
    const std::vector<double> after25 = PhysicalErrorsAtTauZero(s, 25.0);
    REQUIRE(after25.size() == 12);
    CHECK(*std::max_element(after25.begin(), after25.end()) < 5e-2);
    CHECK(Median(PhysicalErrorsAtTauZero(s, 30.0)) < 1.5e-2);
  }
}

TEST_CASE("robustness: noise of variance 0.002 (std 0.0447) does not converge", "[ball_plate]") {
  // Negative test of section 9: e_phys at the tau = 0 instants stays above 3e-2 at most
  // instants after 25 s (the reference saw ~0.1-0.54).
  for (double seed : {0.0, 1.0, 2.0}) {
    INFO("seed " << seed);
    const test::RecordingSink s =
        RunBallPlate("ball_plate.simultaneous_perturbed",
                     {{"seed", seed}, {"noise_std", std::sqrt(0.002)}, {"output_dt", 0.01}});
    const std::vector<double> after25 = PhysicalErrorsAtTauZero(s, 25.0);
    REQUIRE(!after25.empty());
    const auto above = std::count_if(after25.begin(), after25.end(),
                                     [](double e) { return e > 3e-2; });
    CHECK(2 * above > static_cast<long>(after25.size()));
    CHECK(Median(after25) > 5e-2);
    CHECK(s.summary_value("stop_reason") != 1.0);
  }
}

TEST_CASE("determinism: the same seeded request gives bit-identical samples", "[ball_plate]") {
  const std::map<std::string, core::ParamValue> request{{"seed", 42.0}, {"output_dt", 0.0}};
  const test::RecordingSink a = RunBallPlate("ball_plate.simultaneous_perturbed", request);
  const test::RecordingSink b = RunBallPlate("ball_plate.simultaneous_perturbed", request);
  REQUIRE(a.rows.size() == b.rows.size());
  REQUIRE(a.rows.size() > 1000);
  for (size_t i = 0; i < a.rows.size(); ++i) {
    // Bitwise: == on doubles (no NaN can be emitted).
    REQUIRE((a.rows[i].array() == b.rows[i].array()).all());
  }
  REQUIRE(a.events.size() == b.events.size());
  for (size_t i = 0; i < a.events.size(); ++i) {
    CHECK(a.events[i].t == b.events[i].t);
    CHECK(a.events[i].type == b.events[i].type);
    CHECK(a.events[i].values == b.events[i].values);
  }
  // A different seed gives a different run.
  const test::RecordingSink c =
      RunBallPlate("ball_plate.simultaneous_perturbed", {{"seed", 43.0}, {"output_dt", 0.0}});
  CHECK((c.rows[100].array() != a.rows[100].array()).any());
}

TEST_CASE("robustness: radius -50 % converges after a large excursion", "[ball_plate]") {
  // Section 10: rho_true = 0.5 rho_n converges, with e_phys 5.5e-2 at the tau = 0 instants
  // before the last change and extra changes (3 instead of 2).
  const test::RecordingSink s =
      RunBallPlate("ball_plate.simultaneous", {{"rho_true", 0.025}, {"output_dt", 0.01}});
  const auto changes = s.of_type("coordinate_change");
  REQUIRE(changes.size() == 3);
  CHECK_THAT(changes[0]->t, WithinAbs(10.0, 1e-9));
  CHECK_THAT(changes[1]->t, WithinAbs(20.0, 1e-9));
  CHECK_THAT(changes[2]->t, WithinAbs(30.0, 1e-9));
  CHECK(s.at("e_phys", 15.0) > 1.0);  // the excursion: 3.37
  CHECK_THAT(s.at("e_phys", 25.0), WithinAbs(5.5e-2, 5e-4));  // 5.523e-2
  CHECK_THAT(s.at("e_phys", 30.0), WithinAbs(5.5e-2, 5e-4));  // 5.501e-2
  CHECK_THAT(s.status.t, WithinAbs(35.0, 1e-9));
  CHECK(s.summary_value("stop_reason") == 1.0);
  CHECK(s.summary_value("final_e_phys") < 9e-4);  // 4.04e-4
}

TEST_CASE("simultaneous control: larger initial states converge by 45 s", "[ball_plate]") {
  // Section 10: states with |positions| <= 0.1 m and |u, v, psi| <= 0.7 rad stop by 15-45 s
  // with 1-4 changes. Several of these pass near a pole of the chart during the first cycles,
  // where psi swings through +-pi: it must be taken as the angle it is (section 2).
  const std::vector<std::array<double, 7>> states = {{
      {0.091, 0.09, -0.089, -0.083, 0.47, 0.33, 0.24},
      {-0.038, 0.021, 0.021, 0.016, -0.48, -0.1, -0.15},
      {0.045, 0.099, 0.09, 0.009, -0.08, -0.32, -0.65},
      {-0.095, -0.007, -0.036, -0.024, 0.55, 0.04, 0.08},
      {-0.053, -0.095, -0.035, -0.073, 0.01, 0.7, 0.24},
      {-0.064, 0.079, 0.059, 0.047, 0.57, 0.37, 0.41},
      {-0.029, 0.096, 0.092, -0.068, 0.36, 0.3, -0.05},
      {0.006, -0.002, 0.085, 0, 0.46, -0.2, 0.54},
      {0.08, -0.008, 0.014, 0.084, 0.31, -0.02, -0.39},
      {-0.035, 0.04, -0.067, 0.082, -0.32, 0.58, -0.27},
      {0.091, 0.041, 0.001, 0.004, 0.21, 0.12, -0.26},
      {-0.058, 0.002, 0.087, 0.025, -0.59, 0.45, 0.32},
      {0.082, -0.062, 0.049, -0.088, 0.21, -0.32, -0.38},
      {0.075, -0.079, 0.004, 0.071, -0.36, -0.41, 0.53},
      {-0.015, 0.043, -0.094, -0.028, -0.46, 0.24, -0.58},
      {0.091, -0.095, 0.046, -0.096, -0.34, 0.44, -0.48},
  }};
  const std::array<const char*, 7> names = {"xb0", "yb0", "xp0", "yp0", "u0", "v0", "psi0"};
  for (const auto& x0 : states) {
    std::map<std::string, core::ParamValue> request{{"duration", 100.0}, {"output_dt", 0.01}};
    for (size_t i = 0; i < names.size(); ++i) request[names[i]] = x0[i];
    INFO("x0 = (" << x0[0] << ", " << x0[1] << ", " << x0[2] << ", " << x0[3] << ", " << x0[4]
                  << ", " << x0[5] << ", " << x0[6] << ")");
    const test::RecordingSink s = RunBallPlate("ball_plate.simultaneous", request);
    CHECK(s.summary_value("stop_reason") == 1.0);
    CHECK(s.status.t <= 45.0 + 1e-9);  // 15-35 s
    const auto n_changes = s.of_type("coordinate_change").size();
    CHECK(n_changes >= 1);
    CHECK(n_changes <= 4);  // 1-3
    CHECK(s.summary_value("final_e_phys") < 1e-3);  // at most 8.6e-4
  }
}
