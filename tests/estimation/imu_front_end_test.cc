#include "estimation/imu_front_end.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "kinematics/rotation.h"

namespace freedog {
namespace {

constexpr int64_t kMs = 1000000;

ImuSample Sample(int64_t t_ns, const Eigen::Vector3d& gyro = Eigen::Vector3d::Zero()) {
  ImuSample s;
  s.t_ns = t_ns;
  s.gyro = gyro;
  s.accel = Eigen::Vector3d(0.0, 0.0, 9.81);  // at rest: the specific force balances gravity
  return s;
}

NodeState NodeAt(int64_t t_ns) {
  NodeState n;
  n.t_ns = t_ns;
  return n;
}

double Yaw(const Eigen::Quaterniond& q) { return 2.0 * std::atan2(q.z(), q.w()); }

TEST(ImuFrontEndTest, FlagsBadSamplesAndGaps) {
  ImuFrontEnd imu;
  EstimatorHealth health;
  imu.Reset(Eigen::Quaterniond::Identity(), AttitudeNoiseOptions(), &health);
  imu.StartInterval(NodeAt(0), ImuNoiseOptions());
  imu.Add(Sample(0));
  imu.Add(Sample(10 * kMs));
  imu.Add(Sample(10 * kMs));  // duplicate
  imu.Add(Sample(5 * kMs));   // out of order
  ImuSample nan = Sample(20 * kMs);
  nan.gyro.x() = std::numeric_limits<double>::quiet_NaN();
  imu.Add(nan);
  EXPECT_EQ(imu.health().duplicates, 1u);
  EXPECT_EQ(imu.health().out_of_order, 1u);
  EXPECT_EQ(imu.health().non_finite, 1u);
  EXPECT_EQ(health.rejected, 3u);
  EXPECT_EQ(health.notes.size(), 3u);
  EXPECT_EQ(imu.health().gaps, 0u);
  EXPECT_FALSE(imu.gap_in_interval());
  ASSERT_TRUE(imu.RecentGyro().has_value());

  // 60 ms without a sample, more than max_imu_gap_s = 50 ms: the interval is a gap.
  imu.Add(Sample(70 * kMs));
  EXPECT_EQ(imu.health().gaps, 1u);
  EXPECT_TRUE(imu.gap_in_interval());
  EXPECT_FALSE(imu.RecentGyro().has_value());
  // In a gap the newest node is not propagated.
  EXPECT_EQ(imu.PropagateToNewestSample(NodeAt(0)).t_ns, 0);

  // The next interval integrates again, and holds the last sample up to the node stamp.
  imu.StartInterval(NodeAt(100 * kMs), ImuNoiseOptions());
  imu.Add(Sample(110 * kMs));
  imu.Add(Sample(120 * kMs));
  EXPECT_EQ(imu.PropagateToNewestSample(NodeAt(100 * kMs)).t_ns, 120 * kMs);
  imu.ExtendTo(150 * kMs);
  EXPECT_FALSE(imu.gap_in_interval());
  const NodeState at_rest = imu.PropagateToNewestSample(NodeAt(100 * kMs));
  EXPECT_EQ(at_rest.t_ns, 150 * kMs);
  // At rest the propagated node stays put (1e-9 m and m/s: round-off only).
  EXPECT_LT(at_rest.T_w_b.t.norm(), 1e-9);
  EXPECT_LT(at_rest.v_w_b.norm(), 1e-9);
  EXPECT_EQ(imu.health().gaps, 1u);

  // A dropout shows at the node, before any later sample comes: counted once.
  imu.StartInterval(NodeAt(150 * kMs), ImuNoiseOptions());
  imu.ExtendTo(250 * kMs);
  EXPECT_TRUE(imu.gap_in_interval());
  EXPECT_EQ(imu.health().gaps, 2u);
  imu.Add(Sample(300 * kMs));
  EXPECT_EQ(imu.health().gaps, 2u);
}

TEST(ImuFrontEndTest, IntervalMeanAndPointSamplesIntegrateDifferently) {
  // The rate steps from 0 to 1 rad/s about z at the 20 ms sample. Held over the interval it
  // averages, the 10-20 ms interval turns by 0.01 rad; as point samples, by the midpoint
  // 0.5 rad/s x 10 ms = 0.005 rad. Exact up to round-off (1e-12 rad).
  for (bool interval_mean : {true, false}) {
    ImuFrontEndOptions options;
    options.imu_interval_mean = interval_mean;
    ImuFrontEnd imu(options);
    EstimatorHealth health;
    imu.Reset(Eigen::Quaterniond::Identity(), AttitudeNoiseOptions(), &health);
    imu.StartInterval(NodeAt(0), ImuNoiseOptions());
    imu.Add(Sample(0));
    imu.Add(Sample(10 * kMs));
    imu.Add(Sample(20 * kMs, Eigen::Vector3d(0.0, 0.0, 1.0)));
    const NodeState n = imu.Propagate(NodeAt(0));
    EXPECT_NEAR(Yaw(n.T_w_b.q), interval_mean ? 0.01 : 0.005, 1e-12) << interval_mean;
  }
}

TEST(ImuFrontEndTest, WithoutTheImuEveryIntervalIsAGap) {
  ImuFrontEndOptions options;
  options.use_imu = false;
  ImuFrontEnd imu(options);
  EstimatorHealth health;
  imu.Reset(Eigen::Quaterniond::Identity(), AttitudeNoiseOptions(), &health);
  imu.StartInterval(NodeAt(0), ImuNoiseOptions());
  imu.Add(Sample(10 * kMs));
  imu.ExtendTo(100 * kMs);
  EXPECT_TRUE(imu.gap_in_interval());
  EXPECT_EQ(imu.health().gaps, 0u);  // not a fault: the IMU is switched off
  EXPECT_EQ(health.rejected, 0u);
}

TEST(ImuFrontEndTest, OnboardOrientationIsRotatedIntoTheBodyFrame) {
  // R_w_b = R_w_i R_i_b: with the IMU turned 90 degrees about z in B and the unit reporting
  // R_w_i = Rz(90 deg), the body is level (1e-12).
  const Eigen::Quaterniond q_b_i(Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitZ()));
  ImuFrontEnd imu;
  EstimatorHealth health;
  imu.Reset(q_b_i, AttitudeNoiseOptions(), &health);
  ImuSample s = Sample(10 * kMs);
  s.orientation = q_b_i;
  imu.Add(s);
  const std::optional<Eigen::Quaterniond> q_w_b = imu.OrientationAt(20 * kMs);
  ASSERT_TRUE(q_w_b.has_value());
  EXPECT_LT(q_w_b->angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
  // Older than max_imu_gap_s, it is no longer used.
  EXPECT_FALSE(imu.OrientationAt(100 * kMs).has_value());
}

TEST(ImuFrontEndTest, MotionSinceIntegratesTheHeldSamplesFromANode) {
  // A constant turn w with a constant world velocity v (no acceleration): each sample is the
  // mean over its 10 ms, the specific force R^T (0 0 9.81) at the interval's middle. From a
  // node at 0.2 s, the pose at t must be (Exp(w dt), R_a^T v dt) to the first-order hold's
  // error (|w| g dt^2 per step: ~1e-6 m over 0.1 s), and times not covered are refused.
  ImuFrontEnd imu;
  EstimatorHealth health;
  imu.Reset(Eigen::Quaterniond::Identity(), AttitudeNoiseOptions(), &health);
  imu.StartInterval(NodeAt(0), ImuNoiseOptions());
  const Eigen::Vector3d w(0.3, -0.2, 0.5), v(0.1, 0.05, -0.02);
  const auto R = [&](double t) { return Eigen::Matrix3d(ExpSO3<double>(Eigen::Vector3d(w * t))); };
  for (int k = 0; k <= 40; ++k) {
    ImuSample s;
    s.t_ns = 10 * k * kMs;
    s.gyro = w;
    s.accel = R(0.01 * k - 0.005).transpose() * Eigen::Vector3d(0.0, 0.0, 9.81);
    imu.Add(s);
  }
  NodeState a = NodeAt(200 * kMs);
  a.T_w_b = Rigid3d(Eigen::Quaterniond(R(0.2)), Eigen::Vector3d(1.0, 2.0, 0.3));
  a.v_w_b = v;
  const std::optional<std::vector<Rigid3d>> T = imu.MotionSince(a, {203 * kMs, 250 * kMs, 300 * kMs});
  ASSERT_TRUE(T.has_value());
  for (size_t i = 0; i < 3; ++i) {
    const double dt = 1e-3 * std::vector<double>{3, 50, 100}[i];
    EXPECT_LT(Eigen::AngleAxisd(T->at(i).q.conjugate() *
                                Eigen::Quaterniond(ExpSO3<double>(Eigen::Vector3d(w * dt))))
                  .angle(),
              1e-9);
    EXPECT_LT((T->at(i).t - R(0.2).transpose() * v * dt).norm(), 2e-5) << dt;
  }
  EXPECT_FALSE(imu.MotionSince(a, {401 * kMs}).has_value());  // beyond the newest sample
  EXPECT_FALSE(imu.MotionSince(a, {150 * kMs}).has_value());  // before the node
}

}  // namespace
}  // namespace freedog
