#include "kinematics/joint_velocity_filter.h"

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
  EXPECT_FALSE(filter.Add(0, Eigen::VectorXd::Ones(2)));            // same time
  EXPECT_FALSE(filter.Add(kDtNs, Eigen::VectorXd::Ones(3)));        // wrong size
  EXPECT_FALSE(filter.Add(kDtNs, Eigen::VectorXd::Constant(2, NAN)));  // not finite
  EXPECT_FALSE(filter.has_estimate());
  EXPECT_TRUE(filter.Add(kDtNs, Eigen::VectorXd::Ones(2)));
  EXPECT_NEAR(filter.velocity()(0), 100.0, 1e-9);
  JointVelocityFilterOptions bad;
  bad.method = Method::kSavitzkyGolay;
  bad.window = 2;
  EXPECT_THROW(JointVelocityFilter(2, bad), std::invalid_argument);
}

}  // namespace
}  // namespace freedog
