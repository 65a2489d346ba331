#include "estimation/odometry/slip_detection.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/estimation/odometry/synthetic_crawl.h"
#include "tests/estimation/odometry/trials_for_tests.h"

namespace freedog {
namespace testing_util {
namespace {

// FL slides 1 cm over 0.1 s (0.1 m/s) at t = 8 s, while in stance (FR swings then). Rolling
// is subtracted, so the other stance feet read ~0 contact speed; with the 0.03 m/s threshold
// and two consecutive ticks, FL must be flagged from the second slip tick to the end of the
// slip and nothing else anywhere in the trial.
TEST(SlipDetector, FlagsInjectedSlipOnly) {
  SyntheticCrawlOptions options;
  options.num_steps = 8;
  options.slip_leg = 0;
  options.slip_start_s = 8.0;
  options.slip_duration_s = 0.1;
  options.slip_distance_m = 0.01;
  options.roll_amplitude_rad = 0.03;
  options.pitch_amplitude_rad = 0.03;
  const SyntheticTrial trial = MakeSyntheticCrawl(TestRobot(), options);
  SlipDetector detector(TestRobot());
  int flagged_in_slip = 0, slip_ticks = 0, false_flags = 0;
  double max_speed_outside = 0.0;
  for (size_t k = 0; k < trial.ticks.size(); ++k) {
    const SyntheticTick& tick = trial.ticks[k];
    const SlipFlags& flags = detector.Update(tick.t_ns, tick.T_w_b, tick.q, tick.stance);
    if (k == 0) {
      EXPECT_FALSE(flags.valid);
      continue;
    }
    ASSERT_TRUE(flags.valid);
    EXPECT_FALSE(flags.tilt) << k;
    const bool slipping_now = tick.slipping[0] && trial.ticks[k - 1].slipping[0];
    for (int i = 0; i < 4; ++i) {
      if (i == 0 && tick.slipping[0]) continue;
      max_speed_outside = std::max(max_speed_outside, flags.contact_speed_mps[i]);
      if (flags.slip[i] && !(i == 0 && trial.ticks[k - 1].slipping[0])) ++false_flags;
    }
    if (slipping_now) {
      ++slip_ticks;
      flagged_in_slip += flags.slip[0];
    }
  }
  EXPECT_EQ(false_flags, 0);
  EXPECT_GE(slip_ticks, 8);
  EXPECT_EQ(flagged_in_slip, slip_ticks);
  // Rolling explained to second order: < 1 mm/s where no slip happens.
  EXPECT_LT(max_speed_outside, 1e-3);
}

// A sudden roll at 3 rad/s (a foot giving way) raises the tilt flag after two ticks; the
// crawl's 0.03 rad wiggle (< 0.1 rad/s) never does.
TEST(SlipDetector, FlagsSuddenTilt) {
  const SyntheticTrial& trial = RollingFootCrawl();
  SlipDetector detector(TestRobot());
  int tilt_flags = 0;
  for (size_t k = 0; k < 400; ++k) {
    SyntheticTick tick = trial.ticks[k];
    if (k >= 300 && k < 310) {
      const double angle = 3.0 * 0.01 * (k - 299);
      tick.T_w_b.q = tick.T_w_b.q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()));
    } else if (k >= 310) {
      tick.T_w_b.q = tick.T_w_b.q * Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
    }
    const SlipFlags& flags = detector.Update(tick.t_ns, tick.T_w_b, tick.q, tick.stance);
    if (flags.tilt) {
      ++tilt_flags;
      EXPECT_GE(k, 301u);
      EXPECT_LT(k, 310u);
    }
  }
  EXPECT_EQ(tilt_flags, 9);  // ticks 301..309: rate > 1 rad/s from 300, two in a row from 301
}

TEST(SlipDetector, BadInputIsIgnored) {
  SlipDetector detector(TestRobot());
  const SyntheticTick& t0 = RollingFootCrawl().ticks[0];
  detector.Update(t0.t_ns, t0.T_w_b, t0.q, t0.stance);
  Eigen::VectorXd q = t0.q;
  q(0) = NAN;
  EXPECT_FALSE(detector.Update(t0.t_ns + 10'000'000, t0.T_w_b, q, t0.stance).valid);
  EXPECT_FALSE(detector.Update(t0.t_ns, t0.T_w_b, t0.q, t0.stance).valid);  // same stamp
}

}  // namespace
}  // namespace testing_util
}  // namespace freedog
