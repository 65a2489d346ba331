#include "estimation/odometry/backlash_flank_tracker.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/odometry/backlash_compensation.h"

namespace freedog {
namespace {

// One joint as the simulator models it (datasets/sim/joint_encoder_model.h): the link swings
// slowly (at most 4 mrad per 100 Hz tick), the gear rests on the flank its torque pushed past
// +-0.02 N m last, the motor-side reading is q_link + s b / 2 with b = 0.05 rad (the nominal is
// 0.035), and the reported torque carries N(0, 0.02 N m) noise. The torque spends long spells
// between 0.02 and 0.06 N m, where the gear has switched but no single reading is confident.
struct Joint {
  std::vector<double> q_link, reading, tau;
};

Joint Simulate(unsigned seed) {
  constexpr double kWidth = 0.05, kSwitch = 0.02, kDt = 0.01;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.02);
  Joint j;
  double s = 1.0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * kDt;
    const double q = 0.3 + 0.15 * std::sin(2.0 * M_PI * 0.4 * t);
    // Torque: +-0.04 N m plateaus (inside the confident band) with brief +-0.2 N m pulses.
    const double phase = std::fmod(t, 4.0);
    const double tau = phase < 1.5 ? 0.04 : phase < 1.7 ? 0.2 : phase < 3.5 ? -0.04 : -0.2;
    if (tau > kSwitch) s = 1.0;
    if (tau < -kSwitch) s = -1.0;
    j.q_link.push_back(q);
    j.reading.push_back(q + 0.5 * kWidth * s);
    j.tau.push_back(tau + noise(rng));
  }
  return j;
}

TEST(BacklashFlankTracker, HoldsTheFlankAndLearnsTheWidth) {
  const Joint joint = Simulate(3);
  BacklashFlankTrackerOptions options;  // nominal width 0.035, confident above 0.06 N m
  BacklashFlankTracker tracker(3, options);
  BacklashModel nominal;
  int ticks = 0, tracked_ok = 0, per_tick_ok = 0;
  for (size_t k = 0; k < joint.q_link.size(); ++k) {
    const Eigen::Vector3d q(joint.reading[k], 0.0, 0.0), tau(joint.tau[k], 0.0, 0.0);
    tracker.Update(q, tau, {true, true, true});
    // Scored once the width is learned (three switches, 6 s); before that the nominal 0.035
    // leaves 7.5 mrad.
    if (!tracker.width_learned(0)) continue;
    Eigen::Vector3d q_link, variance;
    tracker.Compensate(q, 0, &q_link, &variance);
    const double per_tick = CompensateBacklash(q, tau, nominal, options.confident_torque_nm).q[0];
    ++ticks;
    // Within 2 mrad: the learned width's error plus the quantisation-free motion.
    tracked_ok += std::abs(q_link[0] - joint.q_link[k]) < 2e-3;
    // The per-tick decision with the nominal width: right flank means within 2 mrad plus half
    // the width's error (7.5 mrad).
    per_tick_ok += std::abs(per_tick - joint.q_link[k]) < 2e-3 + 0.5 * (0.05 - 0.035);
  }
  // Each 4 s cycle has two switches, each a one-tick step of 0.05 rad the tracker sees.
  EXPECT_GE(tracker.switches(), 10u);
  ASSERT_TRUE(tracker.width_learned(0));
  EXPECT_NEAR(tracker.width(0), 0.05, 1e-3);
  // The tracked angle is right on (nearly) every tick (measured: all of them); deciding from
  // each tick's torque gets the flank right only where that torque is confident: the pulses
  // (10 % of the time) and the plateau ticks whose noise crosses 0.06 N m (16 % of them),
  // 29 % measured.
  std::printf("tracked %d, per tick %d of %d ticks\n", tracked_ok, per_tick_ok, ticks);
  EXPECT_GE(tracked_ok, 0.98 * ticks);
  EXPECT_LT(per_tick_ok, 0.4 * ticks);
}

// Without torques the flank stays unknown and the reading keeps the whole deadband; a leg
// not in stance does not teach the width; bad input changes nothing.
TEST(BacklashFlankTracker, UnknownFlankAndSwingLegs) {
  const Joint joint = Simulate(4);
  BacklashFlankTracker no_torque(3, {}), swing(3, {});
  for (size_t k = 0; k < joint.q_link.size(); ++k) {
    const Eigen::Vector3d q(joint.reading[k], 0.0, 0.0), tau(joint.tau[k], 0.0, 0.0);
    no_torque.Update(q, Eigen::VectorXd(), {true, true, true});
    swing.Update(q, tau, {false, false, false});
  }
  EXPECT_EQ(no_torque.flank(0), 0.0);
  Eigen::Vector3d q_link, variance;
  no_torque.Compensate(Eigen::Vector3d(0.1, 0.2, 0.3), 0, &q_link, &variance);
  EXPECT_EQ(q_link, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_NEAR(variance[0], 0.035 * 0.035 / 12.0, 1e-6);
  EXPECT_NE(swing.flank(0), 0.0);
  EXPECT_FALSE(swing.width_learned(0));
  EXPECT_DOUBLE_EQ(swing.width(0), 0.035);
  swing.Update(Eigen::VectorXd::Constant(5, 0.0), Eigen::VectorXd(), {});  // wrong size: ignored
  EXPECT_NE(swing.flank(0), 0.0);
}

}  // namespace
}  // namespace freedog
