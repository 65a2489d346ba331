#include "estimation/leg_kinematics_factor.h"

#include <memory>
#include <random>

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "estimation/prior_factors.h"
#include "estimation/state_blocks.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/robot_model.h"
#include "tests/estimation/jacobian_check.h"

namespace freedog {
namespace {

Rigid3d RandomPose(std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(*rng), n(*rng), n(*rng), n(*rng));
  return Rigid3d(q.normalized(), Eigen::Vector3d(n(*rng), n(*rng), 0.2 + 0.1 * n(*rng)));
}

TEST(LegKinematicsFactorTest, ZeroAtTheTrueFootholdAndWhitened) {
  const RobotModel robot = RobotModel::LittleDog();
  std::mt19937 rng(4);
  LegNoiseOptions noise;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d q = LegJoints<double>(robot, k, robot.NominalStanceJoints());
    const LegKinematicsMeasurement m = MakeLegKinematicsMeasurement(robot.leg(k), q, noise);
    // L^T L must be Sigma^-1 (to rounding).
    EXPECT_LT(
        (m.sqrt_information.transpose() * m.sqrt_information * m.covariance - Eigen::Matrix3d::Identity())
            .norm(),
        1e-9);
    const Rigid3d T = RandomPose(&rng);
    double pose[kPoseSize];
    SetPoseBlock(T, pose);
    const Eigen::Vector3d d_roll(0.001, -0.002, 0.0);
    Eigen::Vector3d foothold = T * m.p_b_f - d_roll;
    std::unique_ptr<ceres::CostFunction> cost(MakeLegKinematicsFactor(m, d_roll));
    const double* blocks[] = {pose, foothold.data()};
    double r[3];
    ASSERT_TRUE(cost->Evaluate(blocks, r, nullptr));
    EXPECT_LT(Eigen::Map<Eigen::Vector3d>(r).norm(), 1e-9);  // exact up to rounding
    // A 1 mm foothold error along x gives the whitened residual L (R^T e).
    foothold.x() += 1e-3;
    ASSERT_TRUE(cost->Evaluate(blocks, r, nullptr));
    const Eigen::Vector3d expected = m.sqrt_information * (T.q.conjugate() * Eigen::Vector3d(1e-3, 0, 0));
    EXPECT_LT((Eigen::Map<Eigen::Vector3d>(r) - expected).norm(), 1e-9);
  }
}

TEST(LegKinematicsFactorTest, CovarianceGrowsWithBacklashAndHasTheFootFloor) {
  const RobotModel robot = RobotModel::LittleDog();
  const Eigen::Vector3d q = LegJoints<double>(robot, 0, robot.NominalStanceJoints());
  LegNoiseOptions none;
  none.encoder_resolution_rad = 0.0;
  none.backlash_rad = 0.0;
  const LegKinematicsMeasurement floor = MakeLegKinematicsMeasurement(robot.leg(0), q, none);
  // Only the foot term is left: sigma_foot^2 I exactly.
  EXPECT_LT((floor.covariance - none.foot_sigma_m * none.foot_sigma_m * Eigen::Matrix3d::Identity()).norm(),
            1e-15);
  const LegKinematicsMeasurement with = MakeLegKinematicsMeasurement(robot.leg(0), q, LegNoiseOptions());
  const Eigen::Matrix3d J = FootJacobian<double>(robot.leg(0), q);
  const double var = (1e-4 * 1e-4 + 0.035 * 0.035) / 12.0;
  EXPECT_LT((with.covariance - floor.covariance - var * J * J.transpose()).norm(), 1e-15);
}

TEST(LegKinematicsFactorTest, JacobiansMatchNumericalDerivatives) {
  // Central differences on the PoseManifold tangent; 1e-7 relative is far above the
  // ~1e-9 truncation error of the step.
  const RobotModel robot = RobotModel::LittleDog();
  std::mt19937 rng(5);
  PoseManifold manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&manifold, nullptr};
  for (int trial = 0; trial < 20; ++trial) {
    const int k = trial % 4;
    Eigen::Vector3d q = LegJoints<double>(robot, k, robot.NominalStanceJoints());
    q += Eigen::Vector3d::Constant(0.05 * (trial % 5));
    const LegKinematicsMeasurement m = MakeLegKinematicsMeasurement(robot.leg(k), q, LegNoiseOptions());
    std::unique_ptr<ceres::CostFunction> cost(MakeLegKinematicsFactor(m, Eigen::Vector3d(0.001, 0.0, 0.0)));
    double pose[kPoseSize];
    SetPoseBlock(RandomPose(&rng), pose);
    Eigen::Vector3d foothold(0.3, -0.1, 0.01);
    const double* blocks[] = {pose, foothold.data()};
    const JacobianCheck check = CheckJacobians(*cost, manifolds, blocks);
    ASSERT_TRUE(check.evaluated) << check.log;
    EXPECT_LT(check.max_relative_error, 1e-7);
  }
}

TEST(PriorFactorsTest, PosePriorIsMinusWhitenedAndJacobiansCheck) {
  std::mt19937 rng(6);
  PoseManifold manifold;
  const Rigid3d T0 = RandomPose(&rng);
  Matrix6d L = Matrix6d::Zero();
  L.diagonal() << 1, 2, 3, 4, 5, 6;
  std::unique_ptr<ceres::CostFunction> cost(MakePosePriorFactor(T0, L));
  double x0[kPoseSize], x[kPoseSize];
  SetPoseBlock(T0, x0);
  Eigen::Matrix<double, 6, 1> d;
  d << 0.01, -0.02, 0.03, 0.1, -0.05, 0.02;
  manifold.Plus(x0, d.data(), x);
  const double* blocks[] = {x};
  Eigen::Matrix<double, 6, 1> r;
  ASSERT_TRUE(cost->Evaluate(blocks, r.data(), nullptr));
  EXPECT_LT((r - L * d).norm(), 1e-12);  // Minus inverts Plus exactly

  const JacobianCheck check = CheckJacobians(*cost, {&manifold}, blocks);
  ASSERT_TRUE(check.evaluated) << check.log;
  EXPECT_LT(check.max_relative_error, 1e-7);  // central differences: ~1e-9 truncation
}

TEST(PriorFactorsTest, SpeedBiasAndGapFactorsJacobiansCheck) {
  Vector9d x0 = Vector9d::LinSpaced(9, -1.0, 1.0);
  Matrix9d L = Matrix9d::Identity() * 3.0;
  std::unique_ptr<ceres::CostFunction> prior(MakeSpeedBiasPriorFactor(x0, L));
  Vector9d x = x0 + Vector9d::Constant(0.1);
  const double* b1[] = {x.data()};
  Vector9d r;
  ASSERT_TRUE(prior->Evaluate(b1, r.data(), nullptr));
  EXPECT_LT((r - Vector9d::Constant(0.3)).norm(), 1e-12);

  // Gap factor: a 1 m/s velocity change over 1 s with density 0.5 is 2 sigma.
  std::unique_ptr<ceres::CostFunction> gap(MakeImuGapFactor(1.0, 0.5, 1e-4, 1e-3));
  Vector9d a = Vector9d::Zero(), b = Vector9d::Zero();
  b[0] = 1.0;
  const double* b2[] = {a.data(), b.data()};
  ASSERT_TRUE(gap->Evaluate(b2, r.data(), nullptr));
  EXPECT_NEAR(r[0], 2.0, 1e-12);
  const JacobianCheck check = CheckJacobians(*gap, {nullptr, nullptr}, b2);
  ASSERT_TRUE(check.evaluated) << check.log;
  EXPECT_LT(check.max_relative_error, 1e-7);
}

}  // namespace
}  // namespace freedog
