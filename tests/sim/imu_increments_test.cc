#include "datasets/sim/imu_increments.h"
#include "kinematics/gravity.h"

#include <cmath>

#include <gtest/gtest.h>

namespace freedog {
namespace {

// A body spinning at a constant rate about a tilted axis while accelerating at a constant
// rate in W, sampled at 1 kHz like the physics: the increments over 10 steps give the rate
// exactly (the rotation per step is the rate) and the specific force R^T (a - g) to second
// order in the step (midpoint rotation): |w| dt = 0.5 mrad per step, so ~1e-7 relative.
TEST(SimImuIncrements, ConstantRateAndAccelerationAreRecovered) {
  const Eigen::Vector3d w_b(0.3, -0.2, 0.4);  // rad/s, in the sensor frame
  const Eigen::Vector3d a_w(0.5, -0.1, 0.2);  // m/s^2, in W
  const Eigen::Vector3d g(0.0, 0.0, -kGravity);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  auto q_at = [&](double t) {
    return q0 * Eigen::Quaterniond(Eigen::AngleAxisd(w_b.norm() * t, w_b.normalized()));
  };
  ImuIncrements inc;
  inc.set_gravity(g);
  EXPECT_FALSE(inc.has_interval());
  for (int k = 0; k <= 10; ++k) {
    const double t = 1e-3 * k;
    inc.Add(t, q_at(t), a_w * t);
  }
  ASSERT_TRUE(inc.has_interval());
  EXPECT_LT((inc.mean_rate() - w_b).norm(), 1e-9);
  // The mean of R(t)^T (a - g) over [0, 10 ms], by fine quadrature.
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  const int n = 10000;
  for (int i = 0; i < n; ++i) f += q_at(0.01 * (i + 0.5) / n).conjugate() * (a_w - g) / n;
  EXPECT_LT((inc.mean_specific_force() - f).norm(), 1e-5 * f.norm());

  // Reset starts the next interval at the last state; an unchanged state gives -g rotated.
  inc.Reset();
  EXPECT_FALSE(inc.has_interval());
  inc.Add(0.011, q_at(0.01), a_w * 0.01);
  EXPECT_LT((inc.mean_rate()).norm(), 1e-12);
  EXPECT_LT((inc.mean_specific_force() - q_at(0.01).conjugate() * (-g)).norm(), 1e-9);
}

// The sign of a quaternion does not matter: q and -q are the same orientation.
TEST(SimImuIncrements, QuaternionSignDoesNotFlipTheRate) {
  ImuIncrements inc;
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.001, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(0.002, Eigen::Vector3d::UnitZ()));
  inc.Add(0.0, q0, Eigen::Vector3d::Zero());
  inc.Add(0.001, Eigen::Quaterniond(-q1.coeffs()), Eigen::Vector3d::Zero());
  EXPECT_NEAR(inc.mean_rate().z(), 1.0, 1e-9);  // 1 mrad in 1 ms
  EXPECT_LT(inc.mean_rate().head<2>().norm(), 1e-12);
}

}  // namespace
}  // namespace freedog
