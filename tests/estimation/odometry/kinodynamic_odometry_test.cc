#include "estimation/odometry/kinodynamic_odometry.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/SVD>

#include "tests/estimation/odometry/odometry_test_util.h"
#include "tests/estimation/odometry/trials_for_tests.h"
#include "tests/kinematics/kinematics_test_util.h"

namespace freedog {
namespace testing_util {
namespace {

using Options = KinodynamicOdometryOptions;

void Record(const std::string& name, const OdometryScore& s) {
  ::testing::Test::RecordProperty(name + "_final_m", Sci(s.final_error_m));
  ::testing::Test::RecordProperty(name + "_max_m", Sci(s.max_error_m));
  std::printf("%s: final %.3g m, max %.3g m, rotation %.3g rad\n", name.c_str(), s.final_error_m,
              s.max_error_m, s.final_rotation_error_rad);
}

OdometryScore RunModel(Options::Integrator integrator, Options::BodyPosition body,
                       const SyntheticTrial& trial, const JointVelocityFilterOptions& filter = {}) {
  Options options;
  options.integrator = integrator;
  options.body_position = body;
  options.joint_velocity = filter;
  KinodynamicOdometry odometry(TestRobot(), options);
  return RunOdometry(&odometry, trial, false);
}

// With raw joint differences (the exact mean rate over each tick) the only error left is the
// integrator's. The midpoint rule is second order: error ~ dt^2 (figures ~1e-7 m); Euler is
// first order and its per-tick error ~ dt^2 x (rate of change of the foot/body rates) sums over
// the trial; on this crawl it stays inside 1 mm (figure ~0.25 mm with the body placed on the
// integrated feet). Bounds: midpoint 10 um, Euler 1 mm, and midpoint at least 100x closer.
TEST(KinodynamicOdometry, BothIntegratorsWithinOneMillimetreOnRollingCrawl) {
  const OdometryScore euler =
      RunModel(Options::Integrator::kEuler, Options::BodyPosition::kFromFootCentres, RollingFootCrawl());
  const OdometryScore mid =
      RunModel(Options::Integrator::kMidpoint, Options::BodyPosition::kFromFootCentres, RollingFootCrawl());
  Record("kinodynamic_euler", euler);
  Record("kinodynamic_midpoint", mid);
  EXPECT_EQ(euler.not_ok_ticks, 0);
  EXPECT_EQ(mid.not_ok_ticks, 0);
  EXPECT_LT(euler.final_error_m, 1e-3);
  EXPECT_LT(euler.max_error_m, 1e-3);
  EXPECT_LT(mid.final_error_m, 1e-5);
  EXPECT_LT(mid.max_error_m, 1e-5);
  EXPECT_LT(mid.max_error_m * 100.0, euler.max_error_m);
}

// Integrating the body velocity itself instead of placing the body on the integrated feet:
// Euler's first-order error now enters the position directly (figure ~2 mm, above the 1 mm
// target, so asserted at 5 mm), while the midpoint rule stays exact (10 um).
TEST(KinodynamicOdometry, BodyVelocityIntegration) {
  const OdometryScore euler = RunModel(Options::Integrator::kEuler,
                                       Options::BodyPosition::kIntegrateBodyVelocity, RollingFootCrawl());
  const OdometryScore mid = RunModel(Options::Integrator::kMidpoint,
                                     Options::BodyPosition::kIntegrateBodyVelocity, RollingFootCrawl());
  Record("kinodynamic_euler_body_velocity", euler);
  Record("kinodynamic_midpoint_body_velocity", mid);
  EXPECT_LT(euler.max_error_m, 5e-3);
  EXPECT_LT(mid.max_error_m, 1e-5);
}

// The system exactly as §4.3.2 describes it (every foot chained to r_1, the nearest feet to
// r_2 and r_3, three rigid pairs: 18 equations for three feet, 21 for four) is rank
// deficient: a body rotation about the line from foot h's pivot to r_1 keeps every pairwise
// distance (the rigid rows) and v_1 unchanged, and so does the spin of each foot chained to
// r_1 only. Chaining every foot to every point restores full rank.
TEST(KinodynamicChainSolver, ThesisSystemIsRankDeficient) {
  const SyntheticTrial& trial = RollingFootCrawl();
  size_t index = 300;
  auto count = [](const FootFlags& f) { return f[0] + f[1] + f[2] + f[3]; };
  while (count(trial.ticks[index].stance) != 3) ++index;  // a three-foot tick
  const SyntheticTick& tick = trial.ticks[index];
  const Eigen::Vector3d n_b = tick.T_w_b.q.conjugate() * Eigen::Vector3d::UnitZ();
  for (auto chains :
       {KinodynamicChainOptions::Chains::kThesis, KinodynamicChainOptions::Chains::kAllChains}) {
    for (bool four : {false, true}) {
      KinodynamicChainOptions options;
      options.chains = chains;
      KinodynamicChainSolver solver(TestRobot(), options);
      FootFlags support = tick.stance;
      if (four) support = {true, true, true, true};
      const Eigen::MatrixXd N = solver.NormalMatrix(tick.q, support, n_b);
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(N);
      const Eigen::VectorXd sv = svd.singularValues();
      int rank = 0;
      for (int i = 0; i < sv.size(); ++i) rank += sv(i) > 1e-10 * sv(0);
      const bool thesis = chains == KinodynamicChainOptions::Chains::kThesis;
      std::printf("%s, %d feet: %d unknowns, rank %d\n", thesis ? "thesis chains" : "all chains",
                  four ? 4 : 3, static_cast<int>(N.rows()), rank);
      if (thesis) {
        // Three feet: one foot spin + one body rotation free; four feet: two foot spins + one.
        EXPECT_EQ(rank, static_cast<int>(N.rows()) - (four ? 3 : 2));
      } else {
        EXPECT_EQ(rank, static_cast<int>(N.rows()));
      }
    }
  }
}

// The rank deficiency is not harmless: the minimum-norm answer misses a body rotation and
// the thesis system drifts by decimetres on the same noise-free crawl (figure ~0.23 m; the
// thesis reports over 19 cm on the robot, to which this deficiency may have contributed).
// Bound: more than 5 cm, i.e. far outside what the full-rank system does (< 10 um).
TEST(KinodynamicOdometry, ThesisSystemDrifts) {
  Options options;
  options.chains.chains = KinodynamicChainOptions::Chains::kThesis;
  KinodynamicOdometry odometry(TestRobot(), options);
  const OdometryScore s = RunOdometry(&odometry, RollingFootCrawl(), false);
  Record("kinodynamic_thesis_chains", s);
  EXPECT_TRUE(std::isfinite(s.final_error_m));
  EXPECT_GT(s.final_error_m, 0.05);
}

// The thesis' literal ball joint at the foot centre (kFootCentre) ignores that a rolling
// foot's centre moves; the chains then disagree by the rolling velocity and the least-squares
// compromise drifts, while the contact-point pivot is exact (first test above).
TEST(KinodynamicOdometry, FootCentrePivotDrifts) {
  Options options;
  options.chains.pivot = KinodynamicChainOptions::Pivot::kFootCentre;
  KinodynamicOdometry odometry(TestRobot(), options);
  const OdometryScore s = RunOdometry(&odometry, RollingFootCrawl(), false);
  Record("kinodynamic_foot_centre_pivot", s);
  EXPECT_TRUE(std::isfinite(s.final_error_m));
  EXPECT_GT(s.max_error_m, 1e-3);
}

// The instantaneous solution against the truth: the body twist from the chains equals the
// finite-difference twist of the true trajectory to O(dt^2) (central difference at the
// interval midpoint, model evaluated at the interpolated joints). Bound 1e-4 m/s and rad/s
// against speeds of ~0.015 m/s and rates of ~0.1 rad/s.
TEST(KinodynamicChainSolver, BodyTwistMatchesTruth) {
  const SyntheticTrial& trial = RollingFootCrawl();
  KinodynamicChainSolver solver(TestRobot());
  double max_v = 0.0, max_w = 0.0;
  for (size_t k = 200; k < 1500; k += 37) {
    const SyntheticTick& a = trial.ticks[k];
    const SyntheticTick& b = trial.ticks[k + 1];
    const FootFlags support = SupportFeet(a.stance, b.stance, SupportRule::kStanceAtBothTicks);
    const double dt = 1e-9 * static_cast<double>(b.t_ns - a.t_ns);
    const Eigen::VectorXd q_mid = 0.5 * (a.q + b.q);
    const Eigen::VectorXd qdot = (b.q - a.q) / dt;
    const Eigen::Quaterniond q_mid_w_b = a.T_w_b.q.slerp(0.5, b.T_w_b.q);
    const KinodynamicVelocities vel =
        solver.Solve(q_mid, qdot, support, q_mid_w_b.conjugate() * Eigen::Vector3d::UnitZ());
    ASSERT_TRUE(vel.ok) << vel.message;
    const Eigen::Vector3d v_true_b = q_mid_w_b.conjugate() * ((b.T_w_b.t - a.T_w_b.t) / dt);
    const Eigen::Vector3d w_true_b =
        LogSO3<double>((a.T_w_b.q.conjugate() * b.T_w_b.q).toRotationMatrix()) / dt;
    max_v = std::max(max_v, (vel.v_b - v_true_b).norm());
    max_w = std::max(max_w, (vel.w_b - w_true_b).norm());
  }
  EXPECT_LT(max_v, 1e-4);
  EXPECT_LT(max_w, 1e-4);
}

// 0.01 rad of joint noise differenced at 100 Hz is ~1.4 rad/s of rate noise, which the
// model integrates (§4.4: "Euler integration of a function with high-magnitude
// derivatives"). But raw differences telescope: the integrated joint motion over any span is
// q_end - q_start, so the rate noise does not random-walk; what accumulates is its
// correlation with the configuration-dependent Jacobians and the orientation error, which
// moves the body placed on the feet by 0.15 m x angle. Figures: ~7 cm raw (either
// integrator), 6-9 cm filtered. This noise (its increments change by ~0.024 rad per tick) is
// far above the encoders' and trips the flank-step filter (EncoderStepFilter), whose bound on
// the total removal keeps it from adding more than ~2 cm (~5 cm raw with the filter off).
// Bound 0.2 m (a quarter of the 0.8 m travelled) and finite.
TEST(KinodynamicOdometry, JointNoiseGivesBoundedError) {
  const SyntheticTrial noisy = WithJointNoise(RollingFootCrawl(), 0.01, 7);
  const OdometryScore raw =
      RunModel(Options::Integrator::kMidpoint, Options::BodyPosition::kFromFootCentres, noisy);
  JointVelocityFilterOptions sg;
  sg.method = JointVelocityFilterOptions::Method::kSavitzkyGolay;
  sg.window = 9;
  const OdometryScore smooth =
      RunModel(Options::Integrator::kMidpoint, Options::BodyPosition::kFromFootCentres, noisy, sg);
  JointVelocityFilterOptions lp;
  lp.method = JointVelocityFilterOptions::Method::kLowPass;
  const OdometryScore low =
      RunModel(Options::Integrator::kMidpoint, Options::BodyPosition::kFromFootCentres, noisy, lp);
  const OdometryScore euler =
      RunModel(Options::Integrator::kEuler, Options::BodyPosition::kFromFootCentres, noisy);
  Record("kinodynamic_noise_raw", raw);
  Record("kinodynamic_noise_savitzky_golay9", smooth);
  Record("kinodynamic_noise_low_pass10", low);
  Record("kinodynamic_noise_euler_raw", euler);
  for (const OdometryScore* s : {&raw, &smooth, &low, &euler}) {
    EXPECT_TRUE(std::isfinite(s->max_error_m));
    EXPECT_LT(s->max_error_m, 0.2);
    EXPECT_GT(s->max_error_m, 1e-4);
  }
}

// Gear backlash on the noise-free crawl: every joint reads q + s b_j / 2 (b_j from 0.026 to
// 0.045 rad, the simulator's 0.035 +- 30%), s = -1 except, with switch_in_stance, in the middle
// third of each stance phase, where the stance leg's flanks switch (§4.5: the load on a stance
// leg reverses as the body shifts over it) while the links move on.
SyntheticTrial WithFlankSwitches(const SyntheticTrial& trial, bool switch_in_stance) {
  SyntheticTrial out = trial;
  const int n = static_cast<int>(out.ticks.size());
  for (int leg = 0; leg < kOdometryLegs; ++leg) {
    const int j0 = TestRobot().leg(leg).first_joint_index;
    std::vector<double> side(n, -1.0);
    for (int k = 0; k < n;) {
      if (!out.ticks[k].stance[leg]) {
        ++k;
        continue;
      }
      int end = k;
      while (end < n && out.ticks[end].stance[leg]) ++end;
      if (switch_in_stance) {
        for (int m = k + (end - k) / 3; m < k + 2 * (end - k) / 3; ++m) side[m] = 1.0;
      }
      k = end;
    }
    for (int k = 0; k < n; ++k) {
      for (int j = j0; j < j0 + 3; ++j) out.ticks[k].q(j) += side[k] * 0.5 * 0.035 * (0.75 + 0.05 * j);
    }
  }
  return out;
}

// Integrated as motion, the flank switches make either integrator drift (figures: Euler
// 6.5 cm, midpoint 7.5 cm; the midpoint is the worse one here too, as on the simulated walk:
// a step's second-order term (1/2) dJ/dq b^2 has the same sign for up and down steps, and the
// two integrators evaluate it at different configurations). With the steps removed (the
// default) both are left with exactly the error of the constant -b/2 offset alone (figures
// 1.48 and 1.49 cm, equal to 1%): what a step detector cannot see is the flank the readings
// start on, a joint calibration error of ~1 degree. Bounds: raw > 4 cm; removed within 5% of
// the offset-only error and below 30% of the raw one.
TEST(KinodynamicOdometry, FlankSwitchesRemovedForBothIntegrators) {
  const SyntheticTrial switching = WithFlankSwitches(RollingFootCrawl(), true);
  const SyntheticTrial offset_only = WithFlankSwitches(RollingFootCrawl(), false);
  for (auto integrator : {Options::Integrator::kEuler, Options::Integrator::kMidpoint}) {
    const std::string name =
        integrator == Options::Integrator::kEuler ? "kinodynamic_euler" : "kinodynamic_midpoint";
    Options options;
    options.integrator = integrator;
    KinodynamicOdometry removed(TestRobot(), options);
    const OdometryScore on = RunOdometry(&removed, switching, false);
    KinodynamicOdometry reference(TestRobot(), options);
    const OdometryScore constant = RunOdometry(&reference, offset_only, false);
    options.flank_steps.step_threshold_rad = 0.0;
    KinodynamicOdometry raw(TestRobot(), options);
    const OdometryScore off = RunOdometry(&raw, switching, false);
    Record(name + "_flank_switches_raw", off);
    Record(name + "_flank_switches_removed", on);
    Record(name + "_flank_offset_only", constant);
    EXPECT_EQ(on.not_ok_ticks, 0);
    EXPECT_GT(removed.flank_steps().steps_removed(), 0);
    EXPECT_EQ(removed.flank_steps().steps_restored(), 0);
    EXPECT_GT(off.max_error_m, 0.04);
    EXPECT_NEAR(on.max_error_m, constant.max_error_m, 0.05 * constant.max_error_m);
    EXPECT_LT(on.max_error_m, 0.3 * off.max_error_m);
  }
}

}  // namespace
}  // namespace testing_util
}  // namespace freedog
