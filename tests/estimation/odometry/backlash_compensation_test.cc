#include "estimation/odometry/backlash_compensation.h"

#include <cmath>

#include <gtest/gtest.h>

namespace freedog {
namespace {

TEST(BacklashCompensationTest, KnownFlankRemovesHalfTheDeadband) {
  // Readings q_motor = q_link + s b/2 with s = sign(tau): the link angle comes back exactly
  // where |tau| is above the threshold, and stays the reading elsewhere (or with a NaN torque).
  BacklashModel model;
  model.backlash_rad = 0.04;
  Eigen::VectorXd q_link(5), tau(5);
  q_link << 0.1, -0.2, 0.3, 0.4, 0.5;
  tau << 0.5, -0.3, 0.01, std::nan(""), -2.0;
  Eigen::VectorXd q_motor = q_link;
  for (int j = 0; j < 5; ++j) {
    if (std::isfinite(tau[j]) && std::abs(tau[j]) > 0.02) q_motor[j] += (tau[j] > 0 ? 0.02 : -0.02);
  }
  const CompensatedJoints c = CompensateBacklash(q_motor, tau, model, 0.06);
  EXPECT_EQ(c.compensated, 3);
  for (int j : {0, 1, 4}) EXPECT_NEAR(c.q[j], q_link[j], 1e-15) << j;
  EXPECT_EQ(c.q[2], q_motor[2]);  // |tau| below the threshold: flank unknown
  EXPECT_EQ(c.q[3], q_motor[3]);  // no torque
  // Variances: the spread of b (0.3 b wide) where known, the whole deadband elsewhere.
  const double quant = 1e-4 * 1e-4 / 12.0;
  EXPECT_NEAR(c.variance[0], quant + std::pow(0.3 * 0.04, 2) / 12.0, 1e-18);
  EXPECT_NEAR(c.variance[2], quant + 0.04 * 0.04 / 12.0, 1e-18);
}

TEST(BacklashCompensationTest, WithoutTorquesNothingChanges) {
  BacklashModel model;
  Eigen::VectorXd q(3);
  q << 1, 2, 3;
  const CompensatedJoints c = CompensateBacklash(q, Eigen::VectorXd(), model, 0.06);
  EXPECT_EQ(c.compensated, 0);
  EXPECT_EQ((c.q - q).norm(), 0.0);
  EXPECT_EQ((c.variance - UncompensatedVariance(3, model)).norm(), 0.0);
}

TEST(BacklashCompensationTest, SoftFlankIsTheExpectationUnderTorqueNoise) {
  // With sigma_tau set, the correction is E[s] b/2, E[s] = erf(tau / (sigma sqrt 2)): none at
  // zero torque (variance (b/2)^2, the gear at either flank), the hard answer far from zero,
  // and continuous in between (no b/2 toggles as a noisy torque crosses a threshold).
  BacklashModel model;
  model.backlash_rad = 0.04;
  model.torque_sigma_nm = 0.02;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(4), tau(4);
  tau << 0.0, 0.02, 0.2, -0.2;
  const CompensatedJoints c = CompensateBacklash(q, tau, model, 0.06);
  const double quant = 1e-4 * 1e-4 / 12.0;
  EXPECT_EQ(c.q[0], 0.0);
  EXPECT_NEAR(c.variance[0], quant + 0.02 * 0.02, 1e-15);
  EXPECT_NEAR(c.q[1], -0.02 * std::erf(1.0 / std::sqrt(2.0)), 1e-15);  // one sigma: 68 %
  EXPECT_NEAR(c.q[2], -0.02, 1e-12);                                   // ten sigma: hard
  EXPECT_NEAR(c.q[3], 0.02, 1e-12);
  EXPECT_EQ(c.compensated, 2);
  double previous = 1.0;
  for (double t = -0.1; t <= 0.1; t += 0.001) {
    Eigen::VectorXd one(1), torque(1);
    one << 0.0;
    torque << t;
    const double corrected = CompensateBacklash(one, torque, model, 0.06).q[0];
    EXPECT_LE(corrected, previous + 1e-15);  // monotone in the torque
    previous = corrected;
  }
}

TEST(BacklashCompensationTest, FlankSwitchNeedsTheTorqueToTurnTheStepsWay) {
  // A reading steps by +b when the torque turns positive (the hind knee before liftoff in
  // the simulated crawl: -0.009 -> +0.075 N m, the reading +0.072 rad) and by -b when it
  // turns negative; a step against the torque, or with the gear already held on that flank,
  // is no switch. Margin 0.06 N m (3 sigma of 0.02 N m torque noise). Exact: the function
  // returns +-b or 0.
  BacklashModel model;
  model.backlash_rad = 0.05;
  const double margin = 0.06;
  EXPECT_EQ(FlankSwitchStep(0.072, -0.009, 0.075, model, margin), 0.05);
  EXPECT_EQ(FlankSwitchStep(-0.072, 0.3, -0.2, model, margin), -0.05);
  // Noisy torques around zero on both sides still allow it (within the margin).
  EXPECT_EQ(FlankSwitchStep(0.06, 0.05, -0.05, model, margin), 0.05);
  // The gear was already on the + flank (0.3 N m before): a + step is no switch.
  EXPECT_EQ(FlankSwitchStep(0.072, 0.3, 0.3, model, margin), 0.0);
  // The torque pushes firmly the other way after the step: no switch into +.
  EXPECT_EQ(FlankSwitchStep(0.072, -0.3, -0.3, model, margin), 0.0);
  // Unknown torques or no backlash explain nothing.
  EXPECT_EQ(FlankSwitchStep(0.072, std::nan(""), 0.075, model, margin), 0.0);
  model.backlash_rad = 0.0;
  EXPECT_EQ(FlankSwitchStep(0.072, -0.009, 0.075, model, margin), 0.0);
}

}  // namespace
}  // namespace freedog
