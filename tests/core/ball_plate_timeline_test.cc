// The nominal presets against the verified timelines (ball-plate.md sections 4-6, 10, 12).
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "ball_plate_support.h"

using namespace rollout;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using test::EventValue;
using test::RunBallPlate;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// A row of the recording at time t exactly (samples every period: t = k Ts).
const Eigen::VectorXd& RowAt(const test::RecordingSink& s, double t) {
  for (const auto& r : s.rows) {
    if (std::abs(r[0] - t) < 1e-9) return r;
  }
  FAIL("no sample at t = " << t);
  return s.rows.front();
}

// The reference trajectories (section 12) are given to 10 digits; RK4 with the same step and a
// different re-orthonormalisation agrees to ~1e-12, so 1e-9 leaves room for rounding only.
constexpr double kTrajectoryTol = 1e-9;

}  // namespace

TEST_CASE("position control: timeline, accuracy and inputs", "[ball_plate]") {
  const test::RecordingSink s = RunBallPlate("ball_plate.position");
  REQUIRE(s.status.reason == core::EndReason::kReachedEnd);
  CHECK_THAT(s.status.t, WithinAbs(20.0, 1e-9));  // stop after 2 cycles
  const auto reversals = s.of_type("reversal");
  REQUIRE(reversals.size() == 3);                   // 5 s, 10 s, 15 s; the stop at 20 s
  CHECK_THAT(reversals[1]->t, WithinAbs(10.0, 1e-9));
  CHECK_THAT(EventValue(*reversals[1], "e_c"), WithinRel(4.513e-2, 0.01));  // +-1 %
  const auto stops = s.of_type("stop");
  REQUIRE(stops.size() == 1);
  CHECK(stops[0]->detail == "converged");
  CHECK_THAT(EventValue(*stops[0], "e_c"), WithinRel(4.96e-4, 0.02));  // +-2 %
  CHECK(s.of_type("coordinate_change").empty());
  // At the stop: max(|b|, |p|) = 2.89e-5 m (< 5e-5), phi = 0 (< 1e-9).
  CHECK(s.summary_value("final_max_abs_bp") < 5e-5);
  CHECK_THAT(s.summary_value("final_max_abs_bp"), WithinRel(2.89e-5, 0.01));
  CHECK(std::abs(s.rows.back()[s.col("phi")]) < 1e-9);
  CHECK(s.summary_value("stop_reason") == 1.0);
  CHECK(s.summary_value("reversal_count") == 3.0);
  CHECK(s.summary_value("time_scale_switchings") == 4.0);
  // Peak inputs at t = 0: |xp_dot| 0.473, |yp_dot| 1.559 m/s (3 digits), |phi_dot| 1 rad/s.
  CHECK_THAT(s.summary_value("peak_xp_dot"), WithinAbs(0.473, 5e-4));
  CHECK_THAT(s.summary_value("peak_yp_dot"), WithinAbs(1.559, 5e-4));
  CHECK(s.summary_value("peak_xp_dot_t") == 0.0);
  CHECK_THAT(s.summary_value("peak_phi_dot"), WithinAbs(1.0, 1e-12));
  // phi ramps 0 -> 5 rad in 5 s and back (Fig. 4 shape).
  CHECK_THAT(RowAt(s, 5.0)[s.col("phi")], WithinAbs(5.0, 1e-9));
  CHECK_THAT(RowAt(s, 2.5)[s.col("tau_ref")], WithinAbs(2.5, 1e-9));
  // Section 12 state at t = 1 s.
  const Eigen::VectorXd& r = RowAt(s, 1.0);
  CHECK_THAT(r[s.col("xb")], WithinAbs(0.0942516229, kTrajectoryTol));
  CHECK_THAT(r[s.col("yb")], WithinAbs(-0.1248189784, kTrajectoryTol));
  CHECK_THAT(r[s.col("xp")], WithinAbs(-0.0341901359, kTrajectoryTol));
  CHECK_THAT(r[s.col("yp")], WithinAbs(-0.2161084662, kTrajectoryTol));
}

TEST_CASE("orientation control: one change at 20 s, converged at 30 s", "[ball_plate]") {
  const test::RecordingSink s = RunBallPlate("ball_plate.orientation");
  REQUIRE(s.status.reason == core::EndReason::kReachedEnd);
  CHECK_THAT(s.status.t, WithinAbs(30.0, 1e-9));
  const auto changes = s.of_type("coordinate_change");
  REQUIRE(changes.size() == 1);
  CHECK_THAT(changes[0]->t, WithinAbs(20.0, 1e-9));
  CHECK_THAT(EventValue(*changes[0], "angle") * kDeg, WithinAbs(90.0, 0.1));
  CHECK_THAT(EventValue(*changes[0], "e_u"), WithinAbs(0.2163, 0.001));
  CHECK(EventValue(*changes[0], "e_u_after") < 1e-5);    // eta jumps to ~0 (1.3e-7)
  CHECK_THAT(EventValue(*changes[0], "u_after"), WithinAbs(0.2163, 0.001));  // u takes v's error
  // Before: the first tau = 0 at 10 s, e_c = 5.91e-4, e_u = 0.21634 (no change: n_min = 2).
  const auto reversals = s.of_type("reversal");
  REQUIRE(reversals.size() >= 2);
  CHECK_THAT(EventValue(*reversals[1], "e_c"), WithinRel(5.91e-4, 0.01));
  CHECK_THAT(EventValue(*reversals[1], "e_u"), WithinAbs(0.21634, 1e-4));
  const auto stops = s.of_type("stop");
  REQUIRE(stops.size() == 1);
  CHECK(stops[0]->detail == "converged");
  // Attitude error 6.34e-4 rad (< 1e-3), |b| = 1.0e-7 m (< 1e-6).
  const Eigen::VectorXd& last = s.rows.back();
  CHECK(last[s.col("att_err")] < 1e-3);
  CHECK_THAT(last[s.col("att_err")], WithinRel(6.34e-4, 0.01));
  CHECK(std::hypot(last[s.col("xb")], last[s.col("yb")]) < 1e-6);
  // The plate never rotates; peak |xp_dot| 0.421 m/s at t = 0, |yp_dot| 0.1 m/s.
  CHECK(s.summary_value("peak_phi_dot") == 0.0);
  CHECK_THAT(s.summary_value("peak_xp_dot"), WithinAbs(0.421, 5e-4));
  CHECK_THAT(s.summary_value("peak_yp_dot"), WithinAbs(0.1, 1e-9));
  // Section 12 state at t = 1 s.
  const Eigen::VectorXd& r = RowAt(s, 1.0);
  CHECK_THAT(r[s.col("xb")], WithinAbs(-0.021945518, kTrajectoryTol));
  CHECK_THAT(r[s.col("yb")], WithinAbs(0.05, kTrajectoryTol));
  CHECK_THAT(r[s.col("u")], WithinAbs(-0.2878973726, kTrajectoryTol));
  CHECK_THAT(r[s.col("v")], WithinAbs(-0.7120430334, kTrajectoryTol));
  CHECK_THAT(r[s.col("psi")], WithinAbs(0.2856560865, kTrajectoryTol));
}

TEST_CASE("orientation control: a non-zero v0 adds one change at t = 0", "[ball_plate]") {
  // Section 5, last paragraph: verified for these three starts, stop at 30 s, final error
  // <= 2.9e-4.
  for (const auto& [u0, v0, psi0] : {std::tuple{0.3, 0.4, 0.3}, std::tuple{0.0, 0.5, 0.0},
                                     std::tuple{-0.2, -0.6, 0.4}}) {
    INFO("(u0, v0, psi0) = (" << u0 << ", " << v0 << ", " << psi0 << ")");
    const test::RecordingSink s =
        RunBallPlate("ball_plate.orientation", {{"u0", u0}, {"v0", v0}, {"psi0", psi0}});
    const auto changes = s.of_type("coordinate_change");
    REQUIRE(changes.size() >= 1);
    CHECK(changes[0]->t == 0.0);
    CHECK(std::abs(EventValue(*changes[0], "v_after")) < 1e-15);  // v' = 0 exactly
    CHECK_THAT(s.status.t, WithinAbs(30.0, 1e-9));
    CHECK(s.summary_value("stop_reason") == 1.0);
    CHECK(s.summary_value("final_e_phys") <= 2.9e-4);
  }
}

TEST_CASE("simultaneous control: changes at 10 s and 20 s, converged at 25 s", "[ball_plate]") {
  const test::RecordingSink s = RunBallPlate("ball_plate.simultaneous");
  REQUIRE(s.status.reason == core::EndReason::kReachedEnd);
  CHECK_THAT(s.status.t, WithinAbs(25.0, 1e-9));
  const auto changes = s.of_type("coordinate_change");
  REQUIRE(changes.size() == 2);
  CHECK_THAT(changes[0]->t, WithinAbs(10.0, 1e-9));
  CHECK_THAT(changes[1]->t, WithinAbs(20.0, 1e-9));
  CHECK_THAT(EventValue(*changes[0], "angle") * kDeg, WithinAbs(-90.0, 0.1));
  CHECK_THAT(EventValue(*changes[1], "angle") * kDeg, WithinAbs(90.0, 0.1));
  CHECK_THAT(EventValue(*changes[0], "e_u"), WithinAbs(0.5130, 0.002));
  CHECK_THAT(EventValue(*changes[1], "e_u"), WithinRel(1.778e-2, 0.02));
  CHECK(EventValue(*changes[0], "e_u_after") < 1e-5);  // 4.6e-7
  CHECK(EventValue(*changes[1], "e_u_after") < 1e-5);  // 1.5e-7
  // The cumulative angle returns to ~0.
  CHECK(std::abs(EventValue(*changes[1], "A")) < 1e-3);
  const auto stops = s.of_type("stop");
  REQUIRE(stops.size() == 1);
  CHECK_THAT(EventValue(*stops[0], "e_c"), WithinRel(1.11e-5, 0.02));
  CHECK_THAT(EventValue(*stops[0], "e_u"), WithinRel(2.37e-5, 0.02));
  // Physical error in the original frame: 1.74e-5 (< 1e-4), phi = 0 (< 1e-9).
  CHECK(s.summary_value("final_e_phys") < 1e-4);
  CHECK_THAT(s.summary_value("final_e_phys"), WithinRel(1.74e-5, 0.02));
  CHECK(std::abs(s.rows.back()[s.col("phi")]) < 1e-9);
  // Peak inputs: |xp_dot| 0.250, |yp_dot| 1.162 m/s, |phi_dot| 2 rad/s.
  CHECK_THAT(s.summary_value("peak_xp_dot"), WithinAbs(0.250, 1e-3));
  CHECK_THAT(s.summary_value("peak_yp_dot"), WithinAbs(1.162, 1e-3));
  CHECK_THAT(s.summary_value("peak_phi_dot"), WithinAbs(2.0, 1e-12));
  // At the target the virtual centre is at (-l, 0).
  CHECK_THAT(s.rows.back()[s.col("cx")], WithinAbs(-0.05, 1e-5));
  CHECK_THAT(s.rows.back()[s.col("cy")], WithinAbs(0.0, 1e-5));
  // Section 12 state at t = 1 s.
  const Eigen::VectorXd& r = RowAt(s, 1.0);
  CHECK_THAT(r[s.col("xb")], WithinAbs(0.0107941856, kTrajectoryTol));
  CHECK_THAT(r[s.col("yb")], WithinAbs(0.0627043496, kTrajectoryTol));
  CHECK_THAT(r[s.col("xp")], WithinAbs(-0.0785999379, kTrajectoryTol));
  CHECK_THAT(r[s.col("yp")], WithinAbs(0.0686976762, kTrajectoryTol));
  CHECK_THAT(r[s.col("phi")], WithinAbs(2.0, kTrajectoryTol));
  CHECK_THAT(r[s.col("u")], WithinAbs(0.0456147057, kTrajectoryTol));
  CHECK_THAT(r[s.col("v")], WithinAbs(-1.7624930185, kTrajectoryTol));
  CHECK_THAT(r[s.col("psi")], WithinAbs(-0.0337226742, kTrajectoryTol));
}

TEST_CASE("simultaneous control: a coordinate change leaves the plant state continuous",
          "[ball_plate]") {
  // At the change the controller-frame quantities jump (eta to ~0, coord_angle by a) while the
  // physical state only moves by what one 1-ms period of motion allows.
  const test::RecordingSink s = RunBallPlate("ball_plate.simultaneous");
  const auto changes = s.of_type("coordinate_change");
  REQUIRE(!changes.empty());
  const double tc = changes[0]->t;
  const Eigen::VectorXd* before = nullptr;
  const Eigen::VectorXd* at = nullptr;
  for (const auto& r : s.rows) {
    if (std::abs(r[0] - (tc - 1e-3)) < 1e-9) before = &r;
    if (std::abs(r[0] - tc) < 1e-9) at = &r;
  }
  REQUIRE(before != nullptr);
  REQUIRE(at != nullptr);
  for (const char* name : {"xb", "yb", "xp", "yp", "phi", "u", "v", "psi", "att_err"}) {
    INFO(name);
    // One 1-ms period of motion: phi moves by exactly |phi_dot| Ts = 2e-3 rad, the positions
    // and the attitude by less (the ball is almost at rest relative to the nominal motion), so
    // 2.5e-3 bounds every physical channel; the controller-frame jumps are O(0.5).
    CHECK(std::abs((*at)[s.col(name)] - (*before)[s.col(name)]) < 2.5e-3);
  }
  CHECK(std::abs((*before)[s.col("eta")]) / 0.05 > 0.5);  // e_u ~ 0.513 before
  CHECK(std::abs((*at)[s.col("eta")]) / 0.05 < 1e-5);     // ~0 after
  CHECK_THAT((*at)[s.col("coord_angle")] - (*before)[s.col("coord_angle")],
             WithinAbs(EventValue(*changes[0], "angle"), 1e-15));
}

TEST_CASE("simultaneous control: the sample-exact hold keeps accuracy at Ts = 10 ms",
          "[ball_plate]") {
  // Section 6.3: with the exact hold the nominal run reaches 4.1e-5 (Ts = 10 ms) with the same
  // switching times; the plain continuous formula would stall at 1.6e-3.
  const test::RecordingSink s = RunBallPlate("ball_plate.simultaneous", {{"Ts", 0.01}});
  CHECK_THAT(s.status.t, WithinAbs(25.0, 1e-9));
  CHECK(s.of_type("coordinate_change").size() == 2);
  CHECK_THAT(s.summary_value("final_e_phys"), WithinRel(4.1e-5, 0.03));
}
