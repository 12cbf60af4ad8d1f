// The ball-plate scenario schemas, cross-field validation, channel layout and an honest
// divergence (ball-plate.md section 13).
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "ball_plate_support.h"

using namespace rollout;
using Catch::Matchers::WithinAbs;

namespace {

const std::vector<std::string> kIds = {
    "ball_plate.position", "ball_plate.orientation", "ball_plate.simultaneous",
    "ball_plate.simultaneous_radius_error", "ball_plate.simultaneous_perturbed"};

// The field a rejected build names.
std::string RejectedField(const std::string& id,
                          const std::map<std::string, core::ParamValue>& overrides) {
  auto model = core::BuildScenario(id, overrides);
  if (model.ok()) return "";
  CHECK(model.status().code() == core::StatusCode::kInvalidArgument);
  return model.status().field();
}

}  // namespace

TEST_CASE("ball-plate scenarios: registered with every preset value as a parameter",
          "[ball_plate]") {
  for (const auto& id : kIds) {
    INFO(id);
    const core::Scenario* s = core::FindScenario(id);
    REQUIRE(s != nullptr);
    CHECK(s->info.system == "ball_plate");
    for (const char* name : {"xb0", "yb0", "xp0", "yp0", "phi0", "u0", "v0", "psi0", "rho_n",
                             "rho_true", "Q", "R", "alpha", "L", "Th", "Ts", "eps_stop",
                             "max_cycles", "n_min", "T_avg", "noise_std", "seed", "duration",
                             "output_dt"}) {
      INFO(name);
      CHECK(s->info.FindParam(name) != nullptr);
    }
    CHECK((s->info.FindParam("l") != nullptr) == (id.find("simultaneous") != std::string::npos));
    auto model = core::BuildScenario(id, {});
    REQUIRE(model.ok());
    // RK4 with h = 1 ms = Ts (section 1.3).
    CHECK(model->integration.fixed_step == 1e-3);
  }
  // The perturbed preset is the noisy one and its seed reaches the model.
  const core::ParamSpec* noise =
      core::FindScenario("ball_plate.simultaneous_perturbed")->info.FindParam("noise_std");
  CHECK(std::get<double>(noise->default_value) == 0.002);
  auto seeded = core::BuildScenario("ball_plate.simultaneous_perturbed", {{"seed", 17.0}});
  REQUIRE(seeded.ok());
  CHECK(seeded->seed == 17u);
}

TEST_CASE("ball-plate scenarios: channel layout of section 13", "[ball_plate]") {
  const std::vector<std::string> common = {
      "t",       "xb",      "yb",      "xp",  "yp",  "phi", "u",   "v",           "psi",
      "att_err", "xp_dot",  "yp_dot",  "phi_dot", "tau", "tau_ref", "eta", "e_c", "e_u",
      "coord_angle", "phase"};
  for (const auto& id : kIds) {
    INFO(id);
    auto model = core::BuildScenario(id, {});
    REQUIRE(model.ok());
    const core::RunLayout layout = model->Layout();
    std::vector<std::string> names;
    for (const auto& c : layout.channels) names.push_back(c.name);
    std::vector<std::string> expected = common;
    if (id.find("simultaneous") != std::string::npos) {
      expected.push_back("cx");
      expected.push_back("cy");
    }
    expected.push_back("e_phys");
    CHECK(names == expected);
    CHECK(layout.settable_states ==
          std::vector<std::string>{"xb", "yb", "xp", "yp", "phi", "u", "v", "psi"});
    CHECK(layout.output_dt == Approx(0.01));  // default output_dt
  }
}

TEST_CASE("ball-plate scenarios: cross-field validation names the field", "[ball_plate]") {
  const std::string pos = "ball_plate.position", ori = "ball_plate.orientation",
                    sim = "ball_plate.simultaneous";
  CHECK(RejectedField(pos, {{"Th", 5.0005}, {"Ts", 0.001}}) == "Th");
  CHECK(RejectedField(sim, {{"Ts", 0.003}}) == "Th");          // 2.5 s is not a multiple
  CHECK(RejectedField(pos, {{"T_avg", 6.0}}) == "T_avg");      // longer than Th
  CHECK(RejectedField(pos, {{"T_avg", 0.0015}}) == "T_avg");   // fewer than 2 samples
  CHECK(RejectedField(pos, {{"output_dt", 0.0105}}) == "output_dt");
  CHECK(RejectedField(pos, {{"phi0", 5.5}}) == "phi0");        // tau must start below L
  CHECK(RejectedField(ori, {{"yb0", 0.3}}) == "yb0");          // tau = yb_c starts above L
  CHECK(RejectedField(pos, {{"Q", std::vector<double>{0, 0, 0, 0}}}) == "Q");  // no LQ design
  CHECK(RejectedField(pos, {{"duration", 2e4}, {"Ts", 1e-3}}) == "duration");
  // Plain bounds come from the schema.
  CHECK(RejectedField(pos, {{"R", std::vector<double>{0.03, 0.0}}}) == "R/1");
  CHECK(RejectedField(pos, {{"Q", std::vector<double>{1, 1, 1}}}) == "Q");  // wrong length
  CHECK(RejectedField(ori, {{"u0", 1.6}}) == "u0");
  CHECK(RejectedField(sim, {{"rho_true", 0.0}}) == "rho_true");
  CHECK(RejectedField(sim, {{"max_cycles", 2.5}}) == "max_cycles");
  CHECK(RejectedField(sim, {{"noise_std", -0.1}}) == "noise_std");
  // A control period that is not a multiple of 1 ms gets an RK4 step that divides it.
  auto odd = core::BuildScenario(sim, {{"Ts", 2.5e-3}});
  REQUIRE(odd.ok());
  CHECK_THAT(odd->integration.fixed_step, WithinAbs(2.5e-3 / 3, 1e-18));
}

TEST_CASE("ball-plate scenarios: an unstable sampled loop ends as diverged without NaN",
          "[ball_plate]") {
  // alpha = 10 per rad puts the closed-loop poles of position control beyond -10 rad^-1, i.e.
  // beyond -10 1/s at |phi_dot| = 1 rad/s. At Ts = 1 ms the sampled loop follows the continuous
  // design (it converges in one cycle); at Ts = 0.1 s the poles times Ts exceed the
  // zero-order-hold stability limit and the error grows by a factor > 1 every period until the
  // divergence limit (1e6) stops the run.
  const test::RecordingSink ok = test::RunBallPlate("ball_plate.position", {{"alpha", 10.0}});
  REQUIRE(ok.status.reason == core::EndReason::kReachedEnd);
  CHECK(ok.summary_value("stop_reason") == 1.0);
  const test::RecordingSink bad = test::RunBallPlate(
      "ball_plate.position", {{"alpha", 10.0}, {"Ts", 0.1}, {"T_avg", 0.2}});
  REQUIRE(bad.status.reason == core::EndReason::kDiverged);
  CHECK(bad.status.t < 5.0);
  CHECK(!bad.status.state_name.empty());
  CHECK(bad.status.message.find("diverged at t = ") != std::string::npos);
  REQUIRE(!bad.rows.empty());
  for (const auto& r : bad.rows) REQUIRE(r.allFinite());
}

TEST_CASE("ball-plate scenarios: the run ends at duration if the supervisor has not stopped",
          "[ball_plate]") {
  const test::RecordingSink s =
      test::RunBallPlate("ball_plate.position", {{"duration", 12.0}, {"output_dt", 0.5}});
  CHECK(s.status.reason == core::EndReason::kReachedEnd);
  CHECK_THAT(s.status.t, WithinAbs(12.0, 1e-9));
  CHECK(s.summary_value("stop_reason") == 0.0);
  CHECK(s.of_type("stop").empty());
  CHECK(s.rows.size() == 25);  // t = 0, 0.5, ..., 12
}

TEST_CASE("ball-plate scenarios: a disturbance of position and attitude is applied",
          "[ball_plate]") {
  // A scheduled reset at t = 3 s of xb and of the chart angle v (converted by the plant through
  // the chart). Position control is linear and global, so it still converges; it carries the
  // attitude along without controlling it.
  auto model = core::BuildScenario("ball_plate.position", {{"output_dt", 0.0}});
  REQUIRE(model.ok());
  model->resets.push_back({3.0, {{"xb", 0.05}, {"v", 0.1}}});
  test::RecordingSink s;
  core::Simulate(*model, s);
  const auto d = s.of_type("disturbance");
  REQUIRE(d.size() == 1);
  CHECK(d[0]->values.size() == 2);
  CHECK_THAT(s.at("xb", 3.0), WithinAbs(0.05, 1e-15));
  CHECK_THAT(s.at("v", 3.0), WithinAbs(0.1, 1e-12));
  REQUIRE(s.status.reason == core::EndReason::kReachedEnd);
  CHECK(s.summary_value("stop_reason") == 1.0);
  CHECK(s.summary_value("final_max_abs_bp") < 5e-5);
}
