#include "estimation/odometry/joint_velocity_filter.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace freedog {
namespace {

using Method = JointVelocityFilterOptions::Method;

constexpr int64_t kDtNs = 10'000'000;  // 100 Hz

// q_j(t) = a_j + b_j t + c_j t^2: the mean rate over [t_{k-1}, t_k] is the derivative at the
// interval midpoint, exactly. Raw differences and the quadratic Savitzky-Golay fit both
// reproduce it (1e-9 rad/s covers round-off of differences of O(1) angles / 0.01 s).
TEST(JointVelocityFilter, RawAndSavitzkyGolayExactForQuadratics) {
  for (Method method : {Method::kRawDifference, Method::kSavitzkyGolay}) {
    JointVelocityFilterOptions options;
    options.method = method;
    JointVelocityFilter filter(2, options);
    EXPECT_FALSE(filter.has_estimate());
    for (int k = 0; k < 30; ++k) {
      const double t = 0.01 * k;
      Eigen::VectorXd q(2);
      q << 0.3 + 0.5 * t + 0.2 * t * t, -1.0 - 2.0 * t + 1.5 * t * t;
      ASSERT_TRUE(filter.Add(k * kDtNs, q));
      if (k < 1) continue;
      const double t_mid = 0.01 * (k - 0.5);
      EXPECT_NEAR(filter.velocity()(0), 0.5 + 0.4 * t_mid, 1e-9);
      EXPECT_NEAR(filter.velocity()(1), -2.0 + 3.0 * t_mid, 1e-9);
    }
  }
}

// The low-pass settles to the slope of a ramp (a constant rate) after ~10 time constants:
// 1e-6 relative after 100 ticks at tau = 16 ms (exp(-100 x 0.01 / 0.026) ~ 1e-17).
TEST(JointVelocityFilter, LowPassSettlesOnRamp) {
  JointVelocityFilterOptions options;
  options.method = Method::kLowPass;
  JointVelocityFilter filter(1, options);
  for (int k = 0; k < 100; ++k) filter.Add(k * kDtNs, Eigen::VectorXd::Constant(1, 0.7 * 0.01 * k));
  EXPECT_NEAR(filter.velocity()(0), 0.7, 1e-6);
}

// White angle noise sigma: raw differences have std sqrt(2) sigma / dt; both filters reduce
// it (asserted: at least 2x smaller for the 9-sample window and the 10 Hz low-pass).
TEST(JointVelocityFilter, FiltersReduceNoise) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<double> samples;
  for (int k = 0; k < 2000; ++k) samples.push_back(noise(rng));
  auto rms = [&](const JointVelocityFilterOptions& options) {
    JointVelocityFilter filter(1, options);
    double sum = 0.0;
    int n = 0;
    for (int k = 0; k < 2000; ++k) {
      filter.Add(k * kDtNs, Eigen::VectorXd::Constant(1, samples[k]));
      if (k >= 20) {
        sum += filter.velocity()(0) * filter.velocity()(0);
        ++n;
      }
    }
    return std::sqrt(sum / n);
  };
  JointVelocityFilterOptions raw, sg, lp;
  sg.method = Method::kSavitzkyGolay;
  sg.window = 9;
  lp.method = Method::kLowPass;
  const double r = rms(raw);
  EXPECT_NEAR(r, std::sqrt(2.0) * 0.01 / 0.01, 0.1);  // 2000 samples: ~3 % sampling error
  EXPECT_LT(rms(sg), 0.5 * r);
  EXPECT_LT(rms(lp), 0.5 * r);
}

TEST(JointVelocityFilter, RejectsBadSamples) {
  JointVelocityFilter filter(2);
  EXPECT_TRUE(filter.Add(0, Eigen::VectorXd::Zero(2)));
  EXPECT_FALSE(filter.Add(0, Eigen::VectorXd::Ones(2)));               // same time
  EXPECT_FALSE(filter.Add(kDtNs, Eigen::VectorXd::Ones(3)));           // wrong size
  EXPECT_FALSE(filter.Add(kDtNs, Eigen::VectorXd::Constant(2, NAN)));  // not finite
  EXPECT_FALSE(filter.has_estimate());
  EXPECT_TRUE(filter.Add(kDtNs, Eigen::VectorXd::Ones(2)));
  EXPECT_NEAR(filter.velocity()(0), 100.0, 1e-9);
  JointVelocityFilterOptions bad;
  bad.method = Method::kSavitzkyGolay;
  bad.window = 2;
  EXPECT_THROW(JointVelocityFilter(2, bad), std::invalid_argument);
}

// A flank switch on a moving stance joint: the reading steps by +-b within one sample while the
// link keeps its constant rate. Both steps are removed and the corrected angles are the link's
// up to the constant from the start (1e-12 rad: round-off of O(1) sums; with a constant rate
// the expected increment is exact). An untracked joint (a swing leg's) passes through.
TEST(EncoderStepFilter, RemovesFlankStepsOfTrackedJoints) {
  EncoderStepFilter filter(2);
  const double b = 0.035;
  auto reading = [&](int k) {
    const double flank = (k >= 20 && k < 60) ? b : 0.0;
    return Eigen::Vector2d(0.3 + 0.004 * k + flank, -0.5 + 0.004 * k + flank);
  };
  ASSERT_TRUE(filter.Reset(reading(0)));
  const std::vector<bool> tracked = {true, false};
  for (int k = 1; k < 80; ++k) {
    ASSERT_TRUE(filter.Add(reading(k), tracked));
    EXPECT_NEAR(filter.corrected()(0), 0.3 + 0.004 * k, 1e-12) << "tick " << k;
    EXPECT_EQ(filter.corrected()(1), reading(k)(1));
  }
  EXPECT_EQ(filter.steps_removed(), 2);
  EXPECT_EQ(filter.steps_restored(), 0);
  EXPECT_NEAR(filter.offset()(0), 0.0, 1e-12);
}

// A rate that really changes (0 -> 0.025 rad per sample, a trot's touchdown) first looks like a
// step; the next increment does not return to the old rate, so the removal is undone and from
// then on the corrected angle is the reading again (exactly: the offset is restored to 0).
TEST(EncoderStepFilter, RestoresPersistentRateChange) {
  EncoderStepFilter filter(1);
  auto reading = [](int k) { return Eigen::VectorXd::Constant(1, k < 10 ? 0.1 : 0.1 + 0.025 * (k - 9)); };
  ASSERT_TRUE(filter.Reset(reading(0)));
  for (int k = 1; k < 30; ++k) {
    ASSERT_TRUE(filter.Add(reading(k), {true}));
    if (k == 10) {
      EXPECT_NEAR(filter.corrected()(0), 0.1, 1e-12);  // taken for a step at first
    }
    if (k > 10) {
      EXPECT_EQ(filter.corrected()(0), reading(k)(0)) << "tick " << k;
    }
  }
  EXPECT_EQ(filter.steps_removed(), 1);
  EXPECT_EQ(filter.steps_restored(), 1);
}

// A joint's flank can only change sides, so two steps the same way within one stance phase
// are not both flank switches: the second would bring the total removal to 0.07 rad, above
// max_offset_rad (0.063), and is passed on (the corrected angle steps with the reading). What
// follows is ambiguous (the rate before or after?), but the total removal stays bounded by
// max_offset_rad throughout, and leaving stance forgets the correction.
TEST(EncoderStepFilter, BoundsTotalRemovalAndForgetsOnLiftOff) {
  EncoderStepFilter filter(1);
  auto reading = [](int k) { return Eigen::VectorXd::Constant(1, 0.035 * (k >= 5) + 0.035 * (k >= 10)); };
  ASSERT_TRUE(filter.Reset(reading(0)));
  double max_offset = 0.0;
  for (int k = 1; k < 30; ++k) {
    ASSERT_TRUE(filter.Add(reading(k), {true}));
    max_offset = std::max(max_offset, std::abs(filter.offset()(0)));
    if (k == 9) {
      EXPECT_NEAR(filter.corrected()(0), 0.0, 1e-12);  // first step removed
    }
    if (k == 10) {
      EXPECT_NEAR(filter.corrected()(0), 0.035, 1e-12);  // second passed on
    }
  }
  EXPECT_LE(max_offset, filter.options().max_offset_rad);
  ASSERT_TRUE(filter.Add(reading(30), {false}));
  EXPECT_EQ(filter.offset()(0), 0.0);
  EXPECT_EQ(filter.corrected()(0), reading(30)(0));
}

TEST(EncoderStepFilter, DisabledAndBadInput) {
  EncoderStepFilterOptions off;
  off.step_threshold_rad = 0.0;
  EncoderStepFilter filter(1, off);
  ASSERT_TRUE(filter.Reset(Eigen::VectorXd::Zero(1)));
  ASSERT_TRUE(filter.Add(Eigen::VectorXd::Constant(1, 0.035), {true}));
  EXPECT_EQ(filter.corrected()(0), 0.035);
  EXPECT_EQ(filter.steps_removed(), 0);
  EXPECT_FALSE(filter.Add(Eigen::VectorXd::Zero(2), {true}));           // wrong size
  EXPECT_FALSE(filter.Add(Eigen::VectorXd::Constant(1, NAN), {true}));  // not finite
  EXPECT_FALSE(filter.Add(Eigen::VectorXd::Zero(1), {true, true}));     // mask size
  EncoderStepFilterOptions bad;
  bad.max_offset_rad = 0.01;  // below the threshold
  EXPECT_THROW(EncoderStepFilter(1, bad), std::invalid_argument);
}

}  // namespace
}  // namespace freedog
