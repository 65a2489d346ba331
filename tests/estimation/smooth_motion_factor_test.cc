// The smooth-motion prior: zero on a constant-velocity, constant-rate motion (also with
// unequal intervals), the acceleration it reads off a known one, and its Jacobians.
#include "estimation/smooth_motion_factor.h"

#include <memory>
#include <stdexcept>

#include <gtest/gtest.h>

#include "estimation/state_blocks.h"
#include "kinematics/rigid_transform.h"
#include "kinematics/rotation.h"
#include "tests/estimation/jacobian_check.h"

namespace freedog {
namespace {

// p(t) = p0 + v t + a t² / 2, R(t) = R0 Exp(ω t) (a constant body rate).
Rigid3d PoseAt(double t, const Eigen::Vector3d& a) {
  const Eigen::Quaterniond R0 = QuaternionExp<double>(Eigen::Vector3d(0.3, -0.2, 1.0));
  return Rigid3d(R0 * QuaternionExp<double>(Eigen::Vector3d(0.2, -0.1, 0.3) * t),
                 Eigen::Vector3d(0.1, 0.2, 0.3) + Eigen::Vector3d(0.05, -0.02, 0.01) * t + 0.5 * a * t * t);
}

TEST(SmoothMotionFactorTest, ZeroAtConstantVelocityAndReadsTheAcceleration) {
  for (const auto& [dt1, dt2] : {std::pair<double, double>{1.0 / 120, 1.0 / 120}, {0.008, 0.011}}) {
    const Eigen::Vector3d a(0.4, -0.2, 0.1);
    for (const Eigen::Vector3d& acceleration : {Eigen::Vector3d::Zero().eval(), a}) {
      double x0[kPoseSize], x1[kPoseSize], x2[kPoseSize];
      SetPoseBlock(PoseAt(-dt1, acceleration), x0);
      SetPoseBlock(PoseAt(0.0, acceleration), x1);
      SetPoseBlock(PoseAt(dt2, acceleration), x2);
      std::unique_ptr<ceres::CostFunction> cost(MakeSmoothMotionFactor(dt1, dt2, 0.5, 2.0));
      const double* blocks[] = {x0, x1, x2};
      Eigen::Matrix<double, 6, 1> r;
      ASSERT_TRUE(cost->Evaluate(blocks, r.data(), nullptr));
      // The second difference of a quadratic is exact; the rotation part is zero up to
      // rounding of the logarithms.
      EXPECT_LT((r.head<3>() * 0.5 - acceleration).norm(), 1e-9) << dt1 << " " << dt2;
      EXPECT_LT(r.tail<3>().norm(), 1e-9);
    }
  }
}

TEST(SmoothMotionFactorTest, JacobiansCheckNumerically) {
  PoseManifold pose;
  double x0[kPoseSize], x1[kPoseSize], x2[kPoseSize];
  SetPoseBlock(PoseAt(-0.008, Eigen::Vector3d(1, 2, 3)), x0);
  SetPoseBlock(
      Rigid3d(QuaternionExp<double>(Eigen::Vector3d(0.31, -0.2, 1.0)), Eigen::Vector3d(0.1, 0.2, 0.31)), x1);
  SetPoseBlock(PoseAt(0.009, Eigen::Vector3d(-1, 0, 2)), x2);
  std::unique_ptr<ceres::CostFunction> cost(MakeSmoothMotionFactor(0.008, 0.009, 1.0, 10.0));
  const double* blocks[] = {x0, x1, x2};
  const JacobianCheck check = CheckJacobians(*cost, {&pose, &pose, &pose}, blocks);
  ASSERT_TRUE(check.evaluated) << check.log;
  // Residuals ~1e2-1e4 (a second difference over 8 ms): central differences with h = 1e-6
  // agree to ~1e-7 relative; a wrong sign or frame gives O(1).
  EXPECT_LT(check.max_relative_error, 1e-5);
}

TEST(SmoothMotionFactorTest, NonPositiveArgumentsAreRefused) {
  EXPECT_THROW(MakeSmoothMotionFactor(0.0, 0.01, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(MakeSmoothMotionFactor(0.01, 0.01, 0.0, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace freedog
