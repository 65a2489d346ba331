#include "estimation/odometry/naive_odometry.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "tests/estimation/odometry/odometry_test_util.h"
#include "tests/estimation/odometry/trials_for_tests.h"
#include "tests/kinematics/kinematics_test_util.h"

namespace freedog {
namespace testing_util {
namespace {

void Record(const char* name, const OdometryScore& s) {
  ::testing::Test::RecordProperty(std::string(name) + "_final_m", Sci(s.final_error_m));
  ::testing::Test::RecordProperty(std::string(name) + "_max_m", Sci(s.max_error_m));
  std::printf("%s: final %.3g m, max %.3g m, rotation %.3g rad\n", name, s.final_error_m, s.max_error_m,
              s.final_rotation_error_rad);
}

// Point feet that never move are exactly the model's assumption (§4.1.1), and registration
// of exact correspondences is exact, so the only error is round-off accumulated through the
// 40 touchdowns: 1e-9 m (the figure is ~2e-15 m), far inside the required 1 mm.
TEST(NaiveOdometry, ExactOnPointFootCrawl) {
  for (bool closed_form : {true, false}) {
    NaiveOdometryOptions options;
    options.closed_form_for_three = closed_form;
    NaiveOdometry odometry(TestRobot(), options);
    const OdometryScore s = RunOdometry(&odometry, PointFootCrawl(), false);
    Record(closed_form ? "naive_closed_form" : "naive_least_squares", s);
    EXPECT_EQ(s.not_ok_ticks, 0);
    EXPECT_LT(s.final_error_m, 1e-9);
    EXPECT_LT(s.max_error_m, 1e-9);
    EXPECT_LT(s.final_rotation_error_rad, 1e-9);
    EXPECT_LT(s.max_foot_error_m, 1e-9);
  }
}

// On rolling feet the naive model misses the roll r theta of every stance phase (§4.1.2 1a):
// each foot rolls a few mm per step, so after 40 steps the error is centimetres (the figure
// is ~5.5 cm; the thesis saw 14 cm on the real robot, where slip adds to it).
TEST(NaiveOdometry, RollingFeetBreakThePointContactAssumption) {
  NaiveOdometry odometry(TestRobot());
  const OdometryScore s = RunOdometry(&odometry, RollingFootCrawl(), false);
  Record("naive_on_rolling_feet", s);
  EXPECT_GT(s.final_error_m, 0.02);
  EXPECT_LT(s.final_error_m, 0.12);
}

// A trot has two stance feet: the model reports it cannot run and holds the initial pose.
TEST(NaiveOdometry, ReportsTooFewStanceFeetOnTrot) {
  NaiveOdometryOptions options;
  options.support_rule = SupportRule::kStanceAtPreviousTick;
  NaiveOdometry odometry(TestRobot(), options);
  const SyntheticTrial& trial = RollingFootTrot();
  ASSERT_EQ(
      odometry.Initialize(trial.ticks[0].t_ns, trial.ticks[0].T_w_b, trial.ticks[0].q, trial.ticks[0].stance),
      LegOdometryStatus::kOk);
  for (size_t k = 1; k < 200; ++k) {
    EXPECT_EQ(odometry.Update(InputFor(trial.ticks[k], false)), LegOdometryStatus::kTooFewStanceFeet) << k;
  }
  EXPECT_FALSE(odometry.state().message.empty());
  EXPECT_EQ(odometry.state().held_ticks, 199);
  EXPECT_LT((odometry.state().T_w_b.t - trial.ticks[0].T_w_b.t).norm(), 1e-15);
}

// 0.01 rad of white joint noise moves each forward-kinematics foot by ~1.7 mm (0.17 m legs),
// so each pose has mm-level error and every touchdown anchors the new foot with the current
// error: a random walk over 40 touchdowns. Bound: 5 cm, several times the expected
// sqrt(40) x ~2 mm ~ 1.3 cm, and finite.
TEST(NaiveOdometry, JointNoiseGivesBoundedError) {
  NaiveOdometry odometry(TestRobot());
  const OdometryScore s = RunOdometry(&odometry, WithJointNoise(PointFootCrawl(), 0.01, 7), false);
  Record("naive_joint_noise_0.01", s);
  EXPECT_TRUE(std::isfinite(s.max_error_m));
  EXPECT_GT(s.max_error_m, 1e-4);
  EXPECT_LT(s.max_error_m, 0.05);
}

}  // namespace
}  // namespace testing_util
}  // namespace freedog
