// Closed-loop runs of the arm presets against tbg-arm-unicycle.md sections 3.2, 4.4-4.6: the
// analytic task motion, the joint tables, the terminal hold, invariants and a virtual-time oracle.
#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "arm_test_support.h"
#include "recording_sink.h"
#include "rollout/core/arm/planar_arm.h"
#include "rollout/core/arm/task_space.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"
#include "rollout/core/time_base_generator.h"

using namespace rollout;
using namespace rollout::core::arm;
using rollout::test::RecordingSink;
using rollout::test::arm::FourLinkTable;
using rollout::test::arm::kPi;
using rollout::test::arm::ThreeLinkTable;

namespace {

using Overrides = std::map<std::string, core::ParamValue>;

RecordingSink Run(const std::string& id, const Overrides& overrides = {}) {
  auto model = core::BuildScenario(id, overrides);
  REQUIRE(model.ok());
  RecordingSink sink;
  const core::SimStatus status = core::Simulate(*model, sink);
  REQUIRE(status.ok());
  return sink;
}

core::TimeBaseGenerator Tbg(double t_f = 5.0, double beta = 0.75,
                            core::GammaMode mode = core::GammaMode::kExact) {
  core::TbgParams p;
  p.t_f = t_f;
  p.beta1 = p.beta2 = beta;
  p.eps = 1e-4;
  p.gamma_mode = mode;
  return core::TimeBaseGenerator(p);
}

// Index of the sample at time t (samples are at exactly k * 0.01 s).
size_t SampleAt(const RecordingSink& sink, double t) {
  const auto k = static_cast<size_t>(std::lround(t / sink.layout.output_dt));
  REQUIRE(k < sink.rows.size());
  REQUIRE(std::abs(sink.rows[k][0] - t) < 1e-9);
  return k;
}

Eigen::VectorXd Joints(const RecordingSink& sink, size_t k, int n, const char* prefix = "q") {
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = sink.rows[k][sink.col(prefix + std::to_string(i + 1))];
  return q;
}

// Section 3.2: x - x* = (x0 - x*) phi(xi), phi = (1 - (p/2) ln u) u^(p/2), u = xi/xi0, and
// x' = (x0 - x*) phi'(xi) xi' with phi'(xi) = -(p/2)^2 u^(p/2) ln(u) / xi.
struct ClosedForm {
  core::TimeBaseGenerator tbg;
  double p = 8.0;
  double Phi(double t) const {
    const double u = tbg.XiAt(t) / tbg.xi0();
    if (u <= 0) return 0.0;
    return (1 - 0.5 * p * std::log(u)) * std::pow(u, 0.5 * p);
  }
  double PhiRate(double t) const {  // d phi / dt
    const double xi = tbg.XiAt(t);
    if (xi <= 0) return 0.0;
    const double u = xi / tbg.xi0();
    return -0.25 * p * p * std::pow(u, 0.5 * p) * std::log(u) / xi * tbg.Rate(xi);
  }
};

const Eigen::Vector2d kX0_3(0.8024421301, 0.0346751771);
const Eigen::Vector2d kTarget3(0.0, 1.5);

struct JointTable {
  std::string id;
  double q[4][3];   // q at 1, 2, 3, 4 s
  double q_tf[3];   // q(t_f)
  double q2_tf, q3_tf;
};

const JointTable kTables[] = {
    {"arm3.no_subtask",
     {{3.148176, -2.867969, -1.072166},
      {3.349032, -2.468835, -1.345327},
      {3.409202, -2.322972, -0.102925},
      {3.394158, -2.323467, -0.021183}},
     {3.3941571060, -2.3234666394, -0.0211784198},
     0.3012147,
     1.4997508},
    {"arm3.joint1_target",
     {{3.128823, -2.859098, -1.073776},
      {2.765050, -2.166567, -1.938284},
      {2.541390, -1.397504, -2.268860},
      {2.556081, -1.385869, -2.220879}},
     {2.5561734679, -1.3859249403, -2.2206848134},
     0.0019109,
     1.4347985},
    {"arm3.manipulability",
     {{3.143098, -2.865650, -1.072545},
      {3.023576, -2.288933, -1.652511},
      {2.898909, -1.676684, -1.571366},
      {2.889835, -1.656295, -1.569011}},
     {2.8897864195, -1.6562485742, -1.5691036008},
     0.0369356,
     1.7816638},
};

}  // namespace

TEST_CASE("3-link presets: task motion is the analytic straight-line bell", "[arm]") {
  const ClosedForm cf{Tbg()};
  // Section 4.5's EE table (10 decimals; the note's 1e-8 position tolerance).
  const double table_t[] = {1, 2, 2.5, 3, 4};
  const Eigen::Vector2d table_x[] = {{0.7927452419, 0.0523824862},
                                     {0.4238186273, 0.7260725954},
                                     {0.1197747245, 1.2812815772},
                                     {0.0114696074, 1.4790555608},
                                     {7.2511e-7, 1.4999986759}};
  for (const JointTable& tab : kTables) {
    INFO(tab.id);
    const RecordingSink sink = Run(tab.id);
    REQUIRE(sink.rows.size() == 601);  // 0 .. 6 s every 0.01 s (duration t_f + 1)
    const int cx = sink.col("ee_x"), cy = sink.col("ee_y"), cph = sink.col("phase");
    const int cdq1 = sink.col("dq1");
    CHECK((Eigen::Vector2d(sink.rows[0][cx], sink.rows[0][cy]) - kX0_3).norm() < 1e-10);
    for (int i = 0; i < 5; ++i) {
      const auto& row = sink.rows[SampleAt(sink, table_t[i])];
      // The last entry is printed with 5 significant digits only (7.2511e-7): 1e-10 there.
      CHECK(std::abs(row[cx] - table_x[i].x()) < (i == 4 ? 1e-10 : 1e-8));
      CHECK(std::abs(row[cy] - table_x[i].y()) < 1e-8);
    }
    // Every sample while the law is active: position within 1e-8, velocity within 1e-7 of the
    // closed form (section 4.6), and on the segment x0-x* within 1e-8 m.
    const Eigen::Vector2d dir = (kTarget3 - kX0_3).normalized();
    double max_pos = 0, max_vel = 0, max_off = 0;
    const core::arm::PlanarArm arm(ThreeLinkTable(), 0.0);
    for (const auto& row : sink.rows) {
      if (row[cph] != 0.0) continue;
      const double t = row[0];
      const Eigen::Vector2d x(row[cx], row[cy]);
      max_pos = std::max(max_pos, (x - (kTarget3 + (kX0_3 - kTarget3) * cf.Phi(t))).norm());
      core::arm::ArmKinematics kin;
      const Eigen::VectorXd q = row.segment(sink.col("q1"), 3);
      const Eigen::VectorXd qd = row.segment(cdq1, 3);
      arm.CalcKinematics(q, qd, kin);
      max_vel = std::max(max_vel, (kin.J * qd - (kX0_3 - kTarget3) * cf.PhiRate(t)).norm());
      const Eigen::Vector2d rel = x - kX0_3;
      max_off = std::max(max_off, (rel - rel.dot(dir) * dir).norm());
    }
    CHECK(max_pos < 1e-8);
    CHECK(max_vel < 1e-7);
    CHECK(max_off < 1e-8);
    // Peak EE speed 1.4621123 m/s at 2.0427265 s: 1e-3 relative, one sample in time.
    CHECK(sink.summary_value("peak_ee_speed") == Approx(1.4621123).epsilon(1e-3));
    CHECK(std::abs(sink.summary_value("peak_ee_speed_t") - 2.0427265) <= 0.01);
    // Bell: one interior local maximum among samples above 1e-6 of the peak; 0 at t = 0 and
    // below 1e-12 at t_f.
    const int cs = sink.col("ee_speed");
    const double peak = sink.summary_value("peak_ee_speed");
    int maxima = 0;
    for (size_t k = 1; k + 1 < sink.rows.size(); ++k) {
      const double v = sink.rows[k][cs];
      if (v > 1e-6 * peak && v > sink.rows[k - 1][cs] && v >= sink.rows[k + 1][cs]) ++maxima;
    }
    CHECK(maxima == 1);
    CHECK(sink.rows[0][cs] == 0.0);
    CHECK(sink.rows[SampleAt(sink, 5.0)][cs] < 1e-12);
  }
}

TEST_CASE("3-link presets: joint tables, arrival and the terminal hold", "[arm]") {
  std::map<std::string, double> q3_tf;
  for (const JointTable& tab : kTables) {
    INFO(tab.id);
    const RecordingSink sink = Run(tab.id);
    // q at 1..4 s and t_f within 1e-6 rad (section 4.6; the tables print 6 decimals).
    for (int i = 0; i < 4; ++i) {
      const Eigen::VectorXd q = Joints(sink, SampleAt(sink, i + 1.0), 3);
      CHECK((q - Eigen::Vector3d(tab.q[i][0], tab.q[i][1], tab.q[i][2])).cwiseAbs().maxCoeff() <
            1e-6);
    }
    const size_t k_tf = SampleAt(sink, 5.0);
    CHECK((Joints(sink, k_tf, 3) - Eigen::Vector3d(tab.q_tf[0], tab.q_tf[1], tab.q_tf[2]))
              .cwiseAbs()
              .maxCoeff() < 1e-6);
    // Arrival within 1e-9 m (measured at most 1.3e-15 in the note).
    CHECK(sink.summary_value("arrival_error") < 1e-9);
    // Joints still after t_f, and the EE stays on target.
    CHECK(sink.summary_value("max_qdot_after_t_f") < 1e-8);
    for (size_t k = k_tf; k < sink.rows.size(); ++k) {
      const Eigen::Vector2d x(sink.rows[k][sink.col("ee_x")], sink.rows[k][sink.col("ee_y")]);
      CHECK((x - kTarget3).norm() < 1e-9);
    }
    // Events: one hold at t_sw = 4.909859 s (section 2.5), t_f reached once at 5 s.
    REQUIRE(sink.of_type("terminal_hold").size() == 1);
    CHECK(sink.of_type("terminal_hold")[0]->t == Approx(4.909859).margin(1e-6));
    REQUIRE(sink.of_type("t_f_reached").size() == 1);
    CHECK(sink.of_type("t_f_reached")[0]->t == Approx(5.0).margin(1e-12));
    CHECK(sink.summary_value("t_sw") == Approx(4.909859).margin(1e-6));
    // Q2 and Q3 at 0 and t_f (7 significant digits: 1e-6).
    CHECK(sink.summary_value("initial_Q2") == Approx(0.1370778).margin(1e-6));
    CHECK(sink.summary_value("initial_Q3") == Approx(0.7146139).margin(1e-6));
    CHECK(sink.summary_value("final_Q2") == Approx(tab.q2_tf).margin(1e-6));
    CHECK(sink.summary_value("final_Q3") == Approx(tab.q3_tf).margin(1e-6));
    q3_tf[tab.id] = sink.summary_value("final_Q3");
    if (tab.id == "arm3.joint1_target") {
      CHECK(sink.summary_value("final_Q2") < sink.summary_value("initial_Q2"));
    }
  }
  CHECK(q3_tf["arm3.manipulability"] > q3_tf["arm3.no_subtask"]);
}

TEST_CASE("3-link presets: sampled peaks of section 4.5", "[arm]") {
  // Sampled peaks are accurate to the sampling interval; the note prints 3-4 digits, so the
  // tolerances are half a printed unit plus the sampling error (a 0.01 s grid near a smooth
  // maximum errs by ~1e-4 relative).
  struct Peaks {
    std::string id;
    double qdot_sq, qdot_sq_t, min_q3, max_q3;
    double tau0[3], tau9[3];
  };
  const Peaks cases[] = {
      {"arm3.no_subtask", 2.734, 2.48, 0.7146139, 1.4997508, {1.583, 2.490, 0.172},
       {13.24, 14.22, 0.880}},
      {"arm3.joint1_target", 3.842, 1.96, 0.7146139, 1.4347985, {1.359, 2.086, 0.047},
       {10.70, 14.89, 0.705}},
      {"arm3.manipulability", 1.982, 1.94, 0.7146139, 1.7818231, {1.194, 2.167, 0.074},
       {13.55, 14.61, 0.926}},
  };
  for (const Peaks& c : cases) {
    INFO(c.id);
    const RecordingSink sink = Run(c.id);
    CHECK(sink.summary_value("peak_qdot_sq") == Approx(c.qdot_sq).margin(1.5e-3));
    CHECK(std::abs(sink.summary_value("peak_qdot_sq_t") - c.qdot_sq_t) <= 0.0151);
    CHECK(sink.summary_value("min_Q3") == Approx(c.min_q3).margin(1e-6));
    if (c.id == "arm3.manipulability") {
      // Max 1.7818231 along the path: sampled within 1e-5 (0.01 s grid, quadratic error).
      CHECK(sink.summary_value("max_Q3") == Approx(c.max_q3).margin(1e-5));
    } else {
      CHECK(sink.summary_value("max_Q3") == Approx(c.max_q3).margin(1e-6));
    }
    const RecordingSink heavy = Run(c.id, {{"g0", 9.81}});
    for (int i = 0; i < 3; ++i) {
      const std::string key = "peak_tau" + std::to_string(i + 1);
      CHECK(sink.summary_value(key) == Approx(c.tau0[i]).margin(1.5e-3));
      CHECK(heavy.summary_value(key) == Approx(c.tau9[i]).margin(c.tau9[i] > 1 ? 1.5e-2 : 1.5e-3));
    }
  }
}

TEST_CASE("q(t_f) does not depend on g0, beta or the gamma mode", "[arm]") {
  // Section 4.4: only M enters the closed loop (through Jbar), and the joint path is a function
  // of xi alone; the note measured differences below 3e-14 (g0) and 2e-11 (beta, mode).
  for (const JointTable& tab : kTables) {
    INFO(tab.id);
    const RecordingSink base = Run(tab.id);
    const Eigen::VectorXd q_tf = Joints(base, SampleAt(base, 5.0), 3);
    const Overrides variants[] = {{{"g0", 9.81}},
                                  {{"beta", 0.5}},
                                  {{"gamma_mode", std::string("paper")}}};
    for (const Overrides& v : variants) {
      const RecordingSink other = Run(tab.id, v);
      CHECK((Joints(other, SampleAt(other, 5.0), 3) - q_tf).cwiseAbs().maxCoeff() < 1e-8);
    }
  }
  // Paper mode: the peak moves to 1.5454688 m/s at 1.9325498 s and xi = 0 at 4.730320 s.
  const RecordingSink paper = Run("arm3.no_subtask", {{"gamma_mode", std::string("paper")}});
  CHECK(paper.summary_value("peak_ee_speed") == Approx(1.5454688).epsilon(1e-3));
  CHECK(std::abs(paper.summary_value("peak_ee_speed_t") - 1.9325498) <= 0.01);
  CHECK(paper.of_type("terminal_hold")[0]->t < 4.730320);
  CHECK(paper.at("xi", 4.74) == 0.0);
}

namespace {

// Section 4.4's virtual-time oracle, written independently of the controller: in s the closed
// loop is autonomous and non-singular,
//   dq/ds = q_s,  dq_s/ds = Jbar (-K_d e - K2^-1 J q_s - [J'q']_(q_s))
//                           - (I - Jbar J) K3^-1 (q_s + zeta(s) dQ/dq),  zeta = sign k_c e^(-2s/p).
// K1 = 0.25 I, K2 = K3 = I, p = 8, k_c = 1 (the presets).
struct Oracle {
  core::arm::PlanarArm arm;
  core::arm::TaskSpace task;
  Eigen::Vector2d target;
  int subtask;  // 1, 2, 3 for Q1, Q2, Q3
  double phi_prev = 0.0;
  double p = 8.0;

  void Rhs(const std::vector<double>& y, std::vector<double>& dy, double s) const {
    const int n = arm.num_links();
    const Eigen::Map<const Eigen::VectorXd> q(y.data(), n), qs(y.data() + n, n);
    core::arm::ArmKinematics kin;
    arm.CalcKinematics(q, qs, kin);  // drift evaluated with q_s in place of q'
    core::arm::TaskValues tv;
    task.Evaluate(kin, qs, phi_prev, tv);
    Eigen::MatrixXd M(n, n);
    arm.CalcMassMatrix(q, M);
    const Eigen::MatrixXd J = tv.J;
    const Eigen::MatrixXd MinvJt = M.ldlt().solve(J.transpose());
    const Eigen::MatrixXd Jbar = MinvJt * (J * MinvJt).inverse();
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(n);
    double sign = 1.0;
    if (subtask == 2) grad[0] = q[0] - 5 * kPi / 6;
    if (subtask == 3) {
      arm.CalcManipulabilityGradient(kin, grad);
      sign = -1.0;
    }
    const double zeta = sign * std::exp(-2 * s / p);
    const Eigen::Vector2d task_acc = -0.25 * (tv.x - target) - tv.x_dot - tv.drift;
    const Eigen::VectorXd qss =
        Jbar * task_acc -
        (Eigen::MatrixXd::Identity(n, n) - Jbar * J) * (Eigen::VectorXd(qs) + zeta * grad);
    for (int i = 0; i < n; ++i) {
      dy[static_cast<size_t>(i)] = qs[i];
      dy[static_cast<size_t>(n + i)] = qss[i];
    }
  }

  // q at the virtual times s_obs (increasing), from s0 = -p ln xi0 with q_s = 0.
  std::vector<Eigen::VectorXd> Solve(const Eigen::VectorXd& q0, double xi0,
                                     const std::vector<double>& s_obs) {
    namespace odeint = boost::numeric::odeint;
    const int n = arm.num_links();
    std::vector<double> y(static_cast<size_t>(2 * n), 0.0);
    for (int i = 0; i < n; ++i) y[static_cast<size_t>(i)] = q0[i];
    phi_prev = task.InitialPhi(arm.EndEffector(q0));
    std::vector<double> times = {-p * std::log(xi0)};
    times.insert(times.end(), s_obs.begin(), s_obs.end());
    std::vector<Eigen::VectorXd> out;
    auto stepper = odeint::make_dense_output(1e-12, 1e-12, odeint::runge_kutta_dopri5<std::vector<double>>());
    odeint::integrate_times(
        stepper, [this](const std::vector<double>& yy, std::vector<double>& dy, double s) { Rhs(yy, dy, s); },
        y, times.begin(), times.end(), 0.01,
        [&](const std::vector<double>& yy, double) {
          const Eigen::Map<const Eigen::VectorXd> q(yy.data(), n);
          phi_prev = task.PolarAngle(arm.EndEffector(q), phi_prev);
          out.emplace_back(q);
        });
    out.erase(out.begin());
    return out;
  }
};

}  // namespace

TEST_CASE("Real-time runs agree with the virtual-time oracle", "[arm]") {
  // The note's tolerance is 1e-7 rad (it measured 7e-10). Observation points: every 0.01 s of
  // real time up to t_sw (mapped by s = -p ln xi(t)), which also keeps the oracle's polar branch
  // tracking dense, then s = 400 for q(t_f) = q(s -> infinity).
  const core::TimeBaseGenerator tbg = Tbg();
  struct Case {
    std::string id;
    bool polar;
    int subtask;
  };
  const Case cases[] = {{"arm3.no_subtask", false, 1},
                        {"arm3.joint1_target", false, 2},
                        {"arm3.manipulability", false, 3},
                        {"arm4.polar_circle", true, 3}};
  for (const Case& c : cases) {
    INFO(c.id);
    const RecordingSink sink = Run(c.id);
    const int n = c.polar ? 4 : 3;
    Oracle oracle{c.polar ? core::arm::PlanarArm(FourLinkTable(), 0.0)
                          : core::arm::PlanarArm(ThreeLinkTable(), 0.0),
                  c.polar ? core::arm::TaskSpace::Polar({0.0, 0.4})
                          : core::arm::TaskSpace::Cartesian(),
                  c.polar ? Eigen::Vector2d(2 * kPi, 0.2) : kTarget3, c.subtask};
    std::vector<double> s_obs;
    std::vector<size_t> rows;
    for (size_t k = 1; k < sink.rows.size() && sink.rows[k][0] < 4.9; ++k) {
      s_obs.push_back(-8.0 * std::log(tbg.XiAt(sink.rows[k][0])));
      rows.push_back(k);
    }
    s_obs.push_back(400.0);
    const Eigen::VectorXd q0 = Joints(sink, 0, n);
    const std::vector<Eigen::VectorXd> q_oracle = oracle.Solve(q0, tbg.xi0(), s_obs);
    REQUIRE(q_oracle.size() == s_obs.size());
    double max_diff = 0.0;
    for (size_t i = 0; i < rows.size(); ++i) {
      max_diff = std::max(max_diff, (Joints(sink, rows[i], n) - q_oracle[i]).cwiseAbs().maxCoeff());
    }
    CHECK(max_diff < 1e-7);
    CHECK((Joints(sink, SampleAt(sink, 5.0), n) - q_oracle.back()).cwiseAbs().maxCoeff() < 1e-7);
  }
}

TEST_CASE("4-link polar circle: one turn at d = 0.2 m", "[arm]") {
  const RecordingSink sink = Run("arm4.polar_circle");
  const ClosedForm cf{Tbg()};
  const int c1 = sink.col("task1"), c2 = sink.col("task2"), cph = sink.col("phase");
  // d stays 0.2 m within 1e-8 at every sample (measured 5e-12 in the note).
  double max_dd = 0.0, max_phi = 0.0;
  for (const auto& row : sink.rows) {
    max_dd = std::max(max_dd, std::abs(row[c2] - 0.2));
    const Eigen::Vector2d ee(row[sink.col("ee_x")], row[sink.col("ee_y")]);
    max_dd = std::max(max_dd, std::abs((ee - Eigen::Vector2d(0.0, 0.4)).norm() - 0.2));
    if (row[cph] == 0.0) {
      max_phi = std::max(max_phi, std::abs(row[c1] - 2 * kPi * (1 - cf.Phi(row[0]))));
    }
  }
  CHECK(max_dd < 1e-8);
  CHECK(max_phi < 1e-8);  // task position within 1e-8 of section 3.2 (in rad here)
  // phi(t) table (7 decimals).
  const double t_tab[] = {1, 2, 2.5, 3, 4};
  const double phi_tab[] = {0.0759274, 2.9646520, 5.3453397, 6.1933774, 6.2831796};
  for (int i = 0; i < 5; ++i) {
    CHECK(std::abs(sink.rows[SampleAt(sink, t_tab[i])][c1] - phi_tab[i]) < 1e-6);
  }
  CHECK(sink.summary_value("arrival_error") < 1e-9);
  CHECK(sink.summary_value("max_qdot_after_t_f") < 1e-8);
  CHECK(sink.summary_value("peak_ee_speed") == Approx(1.0997745).epsilon(1e-3));
  CHECK(std::abs(sink.summary_value("peak_ee_speed_t") - 2.0427265) <= 0.01);
  // Joint table (6 decimals) and q(t_f) (10 decimals), within 1e-6 rad.
  const double q_tab[4][4] = {{0.025425, 0.524748, 1.026130, 1.009502},
                              {0.491266, 1.089092, 1.078867, 0.239545},
                              {0.347834, -0.256622, 1.542533, 1.006799},
                              {0.377206, -0.265406, 1.529942, 0.949932}};
  for (int i = 0; i < 4; ++i) {
    const Eigen::VectorXd q = Joints(sink, SampleAt(sink, i + 1.0), 4);
    CHECK((q - Eigen::Vector4d(q_tab[i][0], q_tab[i][1], q_tab[i][2], q_tab[i][3]))
              .cwiseAbs()
              .maxCoeff() < 1e-6);
  }
  const Eigen::VectorXd q_tf = Joints(sink, SampleAt(sink, 5.0), 4);
  CHECK((q_tf - Eigen::Vector4d(0.3772099142, -0.2654575199, 1.5300267498, 0.9498333513))
            .cwiseAbs()
            .maxCoeff() < 1e-6);
  // Manipulability: 0.2046586 at the start, 0.1952526 at t_f (7 decimals), min 0.1168610 at
  // about 2.35 s and max 0.2227353 (sampled extremes: 1e-5).
  CHECK(sink.summary_value("initial_Q3") == Approx(0.2046586).margin(1e-6));
  CHECK(sink.summary_value("final_Q3") == Approx(0.1952526).margin(1e-6));
  CHECK(sink.summary_value("min_Q3") == Approx(0.1168610).margin(1e-5));
  CHECK(sink.summary_value("max_Q3") == Approx(0.2227353).margin(1e-5));
  // The polar-task measure sqrt(det(J_task J_task^T)) at t_f is 0.9762629.
  {
    const core::arm::PlanarArm arm(FourLinkTable(), 0.0);
    core::arm::ArmKinematics kin;
    arm.CalcKinematics(q_tf, Eigen::VectorXd::Zero(4), kin);
    core::arm::TaskValues tv;
    core::arm::TaskSpace::Polar({0.0, 0.4}).Evaluate(kin, Eigen::VectorXd::Zero(4), 2 * kPi, tv);
    const Eigen::Matrix2d JJt = tv.J * tv.J.transpose();
    CHECK(std::sqrt(JJt.determinant()) == Approx(0.9762629).margin(1e-6));
  }
  const RecordingSink heavy = Run("arm4.polar_circle", {{"g0", 9.81}});
  CHECK((Joints(heavy, SampleAt(heavy, 5.0), 4) - q_tf).cwiseAbs().maxCoeff() < 1e-8);
}

TEST_CASE("4-link polar circle: joint-rate peak and torques from the motion", "[arm]") {
  // The peak of Sum q'^2 (35.47 at 2.32 s) is sharp: a 0.01 s grid misses it by 0.03, so this
  // run samples every 1 ms (peak within half a printed unit, time within 5 ms).
  const RecordingSink sink = Run("arm4.polar_circle", {{"output_dt", 0.001}});
  CHECK(sink.summary_value("peak_qdot_sq") == Approx(35.47).margin(0.005));
  CHECK(std::abs(sink.summary_value("peak_qdot_sq_t") - 2.32) <= 0.005);
  // tau is the inverse dynamics of the simulated motion: M q'' + h + g with q'' from central
  // differences of the sampled q' (step 1 ms: error h^2 |d^4 q/dt^4| / 6 ~ 1e-3 N m at the
  // peak, measured 1.2e-3), checked while the TBG law is active.
  const core::arm::PlanarArm arm(FourLinkTable(), 0.0);
  const int cd = sink.col("dq1"), ct = sink.col("tau1"), cph = sink.col("phase");
  double max_err = 0.0, peak = 0.0;
  for (size_t k = 1; k + 1 < sink.rows.size(); ++k) {
    if (sink.rows[k + 1][cph] != 0.0) break;
    const Eigen::VectorXd q = Joints(sink, k, 4), qd = sink.rows[k].segment(cd, 4);
    const Eigen::VectorXd qdd =
        (sink.rows[k + 1].segment(cd, 4) - sink.rows[k - 1].segment(cd, 4)) / 0.002;
    Eigen::VectorXd tau(4);
    arm.InverseDynamics(q, qd, qdd, 0.0, tau);
    max_err = std::max(max_err, (tau - sink.rows[k].segment(ct, 4)).cwiseAbs().maxCoeff());
    peak = std::max(peak, tau.cwiseAbs().maxCoeff());
  }
  CHECK(max_err < 5e-3);
  CHECK(peak > 40.0);  // the check covered the large torques of the turn
}

TEST_CASE("4-link polar circle: peak |tau| as printed in section 4.5", "[arm]") {
  // Section 4.5 prints the peaks of |tau_i| at 1 ms sampling to two decimals:
  // (40.72, 44.43, 30.88, 10.48) N m with g0 = 0 and (45.04, 48.39, 36.77, 12.01) N m with
  // g0 = 9.81. Sampled on the same 1 ms grid, the peaks differ from the note's only by the
  // integration (rtol 1e-9: ~1e-7 N m), so the tolerance is the printed rounding, half a unit of
  // the last digit (0.005 N m), plus 1e-5 for the integration. The default 10 ms grid would
  // miss the peaks by up to 0.016 N m (45.024 instead of 45.045 for joint 1 with gravity).
  const double tau0[] = {40.72, 44.43, 30.88, 10.48};
  const double tau9[] = {45.04, 48.39, 36.77, 12.01};
  const double margin = 0.005 + 1e-5;
  const RecordingSink sink = Run("arm4.polar_circle", {{"output_dt", 0.001}});
  const RecordingSink heavy = Run("arm4.polar_circle", {{"output_dt", 0.001}, {"g0", 9.81}});
  for (int i = 0; i < 4; ++i) {
    const std::string key = "peak_tau" + std::to_string(i + 1);
    INFO(key);
    CHECK(sink.summary_value(key) == Approx(tau0[i]).margin(margin));
    CHECK(heavy.summary_value(key) == Approx(tau9[i]).margin(margin));
  }
}

TEST_CASE("Arm scenarios reject bad parameters, naming them", "[arm]") {
  auto field_of = [](const std::string& id, const Overrides& o) {
    auto r = core::BuildScenario(id, o);
    return r.ok() ? std::string("<ok>") : r.status().field();
  };
  const std::string id = "arm3.no_subtask";
  CHECK(field_of(id, {}) == "<ok>");
  CHECK(field_of(id, {{"l", std::vector<double>{1.0, 1.5}}}) == "l");
  CHECK(field_of(id, {{"m", std::vector<double>{1.0, 1.5, 1.0, 1.0}}}) == "m");
  CHECK(field_of(id, {{"lc", std::vector<double>{0.4, 0.6}}}) == "lc");
  CHECK(field_of(id, {{"I", std::vector<double>{0.1, 0.1}}}) == "I");
  CHECK(field_of(id, {{"K3", std::vector<double>{1.0, 1.0}}}) == "K3");
  CHECK(field_of(id, {{"lc", std::vector<double>{0.4, 2.0, 0.25}}}) == "lc/1");
  CHECK(field_of(id, {{"beta", 1.0}}) == "beta");
  CHECK(field_of(id, {{"beta", 0.0}}) == "beta");
  CHECK(field_of(id, {{"t_f", 0.0}}) == "t_f");
  CHECK(field_of(id, {{"t_f", -1.0}}) == "t_f");
  // Section 3.3: with K1/K2 = 1/4 and beta = 0.75 the velocity condition is p > 0.5.
  CHECK(field_of(id, {{"p", 0.5}}) == "p");
  CHECK(field_of(id, {{"p", 0.51}}) == "<ok>");
  // With K1/K2 = 0.1 (real roots): p > 2.218.
  CHECK(field_of(id, {{"K1", std::vector<double>{0.1, 0.1}}, {"p", 2.2}}) == "p");
  CHECK(field_of(id, {{"K1", std::vector<double>{0.1, 0.1}}, {"p", 2.25}}) == "<ok>");
  // A 4-link table with a 3-joint q0 (wrong length against q0).
  CHECK(field_of("arm4.polar_circle", {{"q0", std::vector<double>{0.0, 0.5, 1.0}}}) == "l");
  // Changing the number of links consistently works.
  CHECK(field_of(id, {{"q0", std::vector<double>{kPi, -2.0}},
                      {"l", std::vector<double>{1.0, 1.5}},
                      {"m", std::vector<double>{0.8, 1.2}},
                      {"lc", std::vector<double>{0.4, 0.6}},
                      {"I", std::vector<double>{0.06666, 0.225}},
                      {"K3", std::vector<double>{1.0, 1.0}}}) == "<ok>");
  // An outstretched arm is singular for the task.
  CHECK(field_of(id, {{"q0", std::vector<double>{0.3, 0.0, 0.0}}}) == "q0");
}

TEST_CASE("Arm runs are deterministic", "[arm]") {
  const RecordingSink a = Run("arm3.manipulability");
  const RecordingSink b = Run("arm3.manipulability");
  REQUIRE(a.rows.size() == b.rows.size());
  for (size_t k = 0; k < a.rows.size(); ++k) CHECK((a.rows[k] - b.rows[k]).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("An unreachable target stops the run cleanly and singular postures are reported", "[arm]") {
  // x* = (0, 3.5) m lies beyond the reach sum(l) = 3 m: the arm stretches out and J loses rank.
  // The run must end with a failure status before t_f and never stream a non-finite sample.
  // (Measured: the joint rates grow so fast near the singularity that the integrator stalls,
  // "step_failed", at 2.51 s, before cond(J M^-1 J^T) reaches 1e12.)
  auto model = core::BuildScenario("arm3.no_subtask",
                                   {{"x_target", std::vector<double>{0.0, 3.5}}});
  REQUIRE(model.ok());
  RecordingSink sink;
  const core::SimStatus status = core::Simulate(*model, sink);
  CHECK((status.reason == core::EndReason::kNumericalFailure ||
         status.reason == core::EndReason::kStepFailed));
  CHECK(status.t < 5.0);
  for (const auto& row : sink.rows) CHECK(row.allFinite());
  // The numerical-failure check itself, at an outstretched (singular) posture.
  const auto& law = *model->law;
  const Eigen::VectorXd x = model->x0;
  Eigen::VectorXd singular = x;
  singular.head(3) = Eigen::Vector3d(0.3, 0.0, 0.0);
  auto mem = law.MakeMemory(x);
  std::vector<core::Event> events;
  CHECK(law.AfterStep(0.0, 0.01, x, *mem, events).empty());
  const std::string reason = law.AfterStep(0.0, 0.01, singular, *mem, events);
  CHECK(reason.find("cond(J M^-1 J^T)") != std::string::npos);
}
