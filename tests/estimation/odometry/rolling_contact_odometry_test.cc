#include "estimation/odometry/rolling_contact_odometry.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "tests/estimation/odometry/odometry_test_util.h"
#include "tests/estimation/odometry/trials_for_tests.h"
#include "tests/kinematics/kinematics_test_util.h"

namespace freedog {
namespace testing_util {
namespace {

using Options = RollingContactOdometryOptions;

void Record(const char* name, const OdometryScore& s) {
  ::testing::Test::RecordProperty(std::string(name) + "_final_m", Sci(s.final_error_m));
  ::testing::Test::RecordProperty(std::string(name) + "_max_m", Sci(s.max_error_m));
  std::printf("%s: final %.3g m, max %.3g m\n", name, s.final_error_m, s.max_error_m);
}

// With the true orientation and feet that roll without slip the model is exact up to the
// discretisation of the roll: the truth integrates the roll 4x finer than the 100 Hz model,
// and the per-tick difference is second order in the ~0.01 rad foot rotation per tick, times
// r = 1 cm. Bound 10 um (figures: ~1 um for kContactArc, ~2e-8 m for kIncrementalRotation),
// well inside the required 1 mm.
TEST(RollingContactOdometry, ExactOnRollingFootCrawl) {
  for (auto update : {Options::RollUpdate::kContactArc, Options::RollUpdate::kIncrementalRotation}) {
    Options options;
    options.roll_update = update;
    RollingContactOdometry odometry(TestRobot(), options);
    const OdometryScore s = RunOdometry(&odometry, RollingFootCrawl(), true);
    Record(update == Options::RollUpdate::kContactArc ? "rolling_arc" : "rolling_incremental", s);
    EXPECT_EQ(s.not_ok_ticks, 0);
    EXPECT_LT(s.final_error_m, 1e-5);
    EXPECT_LT(s.max_error_m, 1e-5);
    EXPECT_LT(s.max_foot_error_m, 1e-5);
  }
}

// The plane fitted to the initial stance centres is the true one (centres at z = r): exact
// up to the 1e-9 m IK acceptance of the generator.
TEST(RollingContactOdometry, FitsGroundNormalAtInitialisation) {
  RollingContactOdometry odometry(TestRobot());
  const SyntheticTick& t0 = RollingFootCrawl().ticks[0];
  ASSERT_EQ(odometry.Initialize(t0.t_ns, t0.T_w_b, t0.q, t0.stance), LegOdometryStatus::kOk);
  EXPECT_LT((odometry.ground_normal_w() - Eigen::Vector3d::UnitZ()).norm(), 1e-8);
}

// One support foot is enough (§4.2.2): the trot, two diagonal feet, stays within 1 mm. Its
// support pairs swap exactly at a tick, hence kStanceAtPreviousTick (leg_odometry.h); the
// normal is given because only two feet are down at the start. Same 10 um discretisation
// bound as the crawl (figure ~1 um), and the required 1 mm.
TEST(RollingContactOdometry, TracksTrotWithTwoStanceFeet) {
  Options options;
  options.support_rule = SupportRule::kStanceAtPreviousTick;
  options.ground_normal = Options::GroundNormal::kGiven;
  RollingContactOdometry odometry(TestRobot(), options);
  const OdometryScore s = RunOdometry(&odometry, RollingFootTrot(), true);
  Record("rolling_trot", s);
  EXPECT_EQ(s.not_ok_ticks, 0);
  EXPECT_LT(s.final_error_m, 1e-3);
  EXPECT_LT(s.max_error_m, 1e-3);
  EXPECT_LT(s.max_error_m, 1e-5);
}

TEST(RollingContactOdometry, NeedsThreeFeetToFitThePlane) {
  RollingContactOdometry odometry(TestRobot());
  const SyntheticTick& t0 = RollingFootTrot().ticks[0];
  EXPECT_EQ(odometry.Initialize(t0.t_ns, t0.T_w_b, t0.q, t0.stance), LegOdometryStatus::kTooFewStanceFeet);
  EXPECT_EQ(odometry.Update(InputFor(RollingFootTrot().ticks[1], true)), LegOdometryStatus::kNotInitialized);
}

// 0.01 rad of joint noise: each tick's position is a mean of FK through noisy joints
// (~1.7 mm per foot), and the rolled centres pick up r x (noise rotation ~0.014 rad per
// tick) ~ 0.14 mm of random walk per tick per foot, 5500 ticks -> ~1 cm. Bound 5 cm.
TEST(RollingContactOdometry, JointNoiseGivesBoundedError) {
  RollingContactOdometry odometry(TestRobot());
  const OdometryScore s = RunOdometry(&odometry, WithJointNoise(RollingFootCrawl(), 0.01, 7), true);
  Record("rolling_joint_noise_0.01", s);
  EXPECT_TRUE(std::isfinite(s.max_error_m));
  EXPECT_GT(s.max_error_m, 1e-4);
  EXPECT_LT(s.max_error_m, 0.05);
}

}  // namespace
}  // namespace testing_util
}  // namespace freedog
