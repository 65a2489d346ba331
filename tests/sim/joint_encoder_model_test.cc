#include "datasets/sim/joint_encoder_model.h"

#include <cmath>

#include <gtest/gtest.h>

namespace freedog {
namespace {

TEST(SimJointEncoderModel, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(JointEncoderOptions().IsValid(&error)) << error;
  JointEncoderOptions bad;
  bad.backlash_rad = -0.1;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("backlash_rad"), std::string::npos);
}

TEST(SimJointEncoderModel, BacklashWidthsFollowOptions) {
  JointEncoderOptions options;
  options.backlash_rad = 0.035;
  options.backlash_spread = 0.3;
  JointEncoderModel model(options, 1200, 7);
  const Eigen::VectorXd& b = model.backlash_rad();
  EXPECT_GE(b.minCoeff(), 0.035 * 0.7);
  EXPECT_LE(b.maxCoeff(), 0.035 * 1.3);
  // Uniform on [0.7 b, 1.3 b]: mean b, standard deviation 0.6 b / sqrt(12).
  const double mean = b.mean();
  const double sd = std::sqrt((b.array() - mean).square().mean());
  EXPECT_NEAR(mean, 0.035, 0.035 * 0.02);
  EXPECT_NEAR(sd, 0.6 * 0.035 / std::sqrt(12.0), 0.035 * 0.02);
}

TEST(SimJointEncoderModel, BacklashIsADirectionDependentDeadband) {
  JointEncoderOptions options;
  options.backlash_spread = 0.0;
  options.resolution_rad = 0.0;
  JointEncoderModel model(options, 1, 1);
  Eigen::VectorXd q(1), tau(1);
  q << 0.3;
  // Load in + direction: the motor leads by b/2.
  tau << 0.5;
  EXPECT_NEAR(model.Measure(q, tau, 0.01)[0], 0.3 + 0.0175, 1e-12);
  // Small loads of either sign keep the teeth on the same flank (hysteresis).
  tau << -0.01;
  EXPECT_NEAR(model.Measure(q, tau, 0.01)[0], 0.3 + 0.0175, 1e-12);
  // A load reversal moves the reading by the full width b.
  tau << -0.5;
  EXPECT_NEAR(model.Measure(q, tau, 0.01)[0], 0.3 - 0.0175, 1e-12);
  EXPECT_NEAR(model.backlash_offset_rad()[0], -0.0175, 1e-12);
}

TEST(SimJointEncoderModel, QuantisesToResolution) {
  JointEncoderOptions options;
  options.backlash_rad = 0.0;
  options.resolution_rad = 1e-3;
  JointEncoderModel model(options, 1, 1);
  Eigen::VectorXd q(1), tau = Eigen::VectorXd::Zero(1);
  double max_error = 0.0;
  for (int i = 0; i < 1000; ++i) {
    q << -0.5 + i * 1.234567e-3;
    const double r = model.Measure(q, tau, 0.01)[0];
    max_error = std::max(max_error, std::abs(r - q[0]));
    EXPECT_NEAR(std::round(r / 1e-3) * 1e-3, r, 1e-12);
  }
  EXPECT_LE(max_error, 0.5e-3 + 1e-12);
  EXPECT_GT(max_error, 0.4e-3);
}

TEST(SimJointEncoderModel, MissedCountsOffByDefaultAndAtTheirRateWhenOn) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(12), tau = Eigen::VectorXd::Zero(12);
  {
    JointEncoderModel model(JointEncoderOptions(), 12, 3);
    for (int i = 0; i < 6000; ++i) model.Measure(q, tau, 0.01);
    EXPECT_EQ(model.missed_offset_rad().cwiseAbs().maxCoeff(), 0.0);
  }
  JointEncoderOptions options;
  options.backlash_rad = 0.0;
  options.missed_count_rate_hz = 0.5;
  options.missed_count_max = 1;  // every event is exactly one count
  JointEncoderModel model(options, 12, 3);
  // Count events by watching the offsets change: 12 joints x 200 s x 0.5 Hz = 1200 events.
  Eigen::VectorXd previous = model.missed_offset_rad();
  int events = 0;
  for (int i = 0; i < 20000; ++i) {
    model.Measure(q, tau, 0.01);
    const Eigen::VectorXd now = model.missed_offset_rad();
    for (int j = 0; j < 12; ++j) {
      if (now[j] != previous[j]) {
        ++events;
        EXPECT_NEAR(std::abs(now[j] - previous[j]), options.resolution_rad, 1e-12);
      }
    }
    previous = now;
  }
  // Poisson with mean 1200: sigma ~ 35.
  EXPECT_NEAR(events, 1200, 150);
}

TEST(SimJointEncoderModel, SameSeedSameReadings) {
  JointEncoderOptions options;
  options.missed_count_rate_hz = 1.0;
  JointEncoderModel a(options, 12, 42), b(options, 12, 42), c(options, 12, 43);
  EXPECT_EQ(a.backlash_rad(), b.backlash_rad());
  EXPECT_NE(a.backlash_rad(), c.backlash_rad());
  Eigen::VectorXd q = Eigen::VectorXd::Constant(12, 0.1), tau = Eigen::VectorXd::Ones(12);
  for (int i = 0; i < 500; ++i) EXPECT_EQ(a.Measure(q, tau, 0.01), b.Measure(q, tau, 0.01));
}

}  // namespace
}  // namespace freedog
