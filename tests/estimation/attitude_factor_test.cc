#include "estimation/attitude_factor.h"

#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "estimation/leg_kinematics_factor.h"
#include "estimation/state_blocks.h"
#include "kinematics/gravity.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/robot_model.h"
#include "kinematics/rotation.h"
#include "tests/estimation/jacobian_check.h"

namespace freedog {
namespace {

Eigen::Quaterniond RandomRotation(std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(*rng), n(*rng), n(*rng), n(*rng)).normalized();
}

TEST(AttitudeFactorTest, ZeroAtTheMeasuredRotationAndJacobiansCheck) {
  std::mt19937 rng(7);
  PoseManifold manifold;
  AttitudeNoiseOptions noise;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Quaterniond q_i = RandomRotation(&rng);
    const Eigen::Quaterniond q_j = q_i * QuaternionExp<double>(Eigen::Vector3d(0.01, -0.02, 0.05 * trial));
    const Eigen::Matrix3d L = noise.RelativeSqrtInformation(0.1, q_i.conjugate() * Eigen::Vector3d::UnitZ());
    std::unique_ptr<ceres::CostFunction> cost(MakeRelativeAttitudeFactor(q_i.conjugate() * q_j, L));
    double pi[kPoseSize], pj[kPoseSize];
    SetPoseBlock(Rigid3d(q_i, Eigen::Vector3d(1, 2, 3)), pi);
    SetPoseBlock(Rigid3d(q_j, Eigen::Vector3d(-1, 0, 3)), pj);
    const double* blocks[] = {pi, pj};
    Eigen::Vector3d r;
    ASSERT_TRUE(cost->Evaluate(blocks, r.data(), nullptr));
    EXPECT_LT(r.norm(), 1e-9);  // rounding only
    // Perturbed off the measurement the residual is non-zero and the Jacobians check.
    SetPoseBlock(
        Rigid3d(q_j * QuaternionExp<double>(Eigen::Vector3d(0.003, 0.0, -0.002)), Eigen::Vector3d::Zero()),
        pj);
    const JacobianCheck check = CheckJacobians(*cost, {&manifold, &manifold}, blocks);
    ASSERT_TRUE(check.evaluated) << check.log;
    EXPECT_LT(check.max_relative_error, 1e-7);  // central differences, ~1e-9 truncation
  }
}

TEST(AttitudeFactorTest, YawIsWeightedByTheRandomWalkAndTiltByTheMarkovChange) {
  AttitudeNoiseOptions noise;
  const double dt = 0.1;
  const Eigen::Matrix3d L = noise.RelativeSqrtInformation(dt, Eigen::Vector3d::UnitZ());
  // Yaw: 1 / (1e-3 sqrt(0.1)); tilt: 1 / (3e-3 sqrt(2 (1 - exp(-0.02)))).
  EXPECT_NEAR(L(2, 2), 1.0 / (1e-3 * std::sqrt(dt)), 1e-6);
  EXPECT_NEAR(L(0, 0), 1.0 / (3e-3 * std::sqrt(2.0 * (1.0 - std::exp(-dt / 5.0)))), 1e-6);
  EXPECT_NEAR(L(0, 1), 0.0, 1e-12);
  // The floor keeps a zero interval finite.
  const Eigen::Matrix3d L0 = noise.RelativeSqrtInformation(0.0, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(L0(2, 2), 1.0 / noise.min_sigma, 1e-6);
}

TEST(BacklashCompensationTest, StanceLoadPicksTheFlankAndShrinksTheCovariance) {
  // A foot carrying a third of the weight: the actuator torques are -J^T F and their signs
  // say which gear flank carries the load; the compensated FK is FK(q - s b/2).
  const RobotModel robot = RobotModel::LittleDog();
  const Eigen::Vector3d q = LegJoints<double>(robot, 0, robot.NominalStanceJoints());
  const Eigen::Vector3d F(0.0, 0.0, robot.total_mass() * kGravity / 3.0);
  LegNoiseOptions noise;
  const LegKinematicsMeasurement plain = MakeLegKinematicsMeasurement(robot.leg(0), q, noise);
  const LegKinematicsMeasurement comp = MakeLegKinematicsMeasurement(robot.leg(0), q, noise, &F);
  const Eigen::Vector3d tau = -FootJacobian<double>(robot.leg(0), q).transpose() * F;
  Eigen::Vector3d q_link = q;
  int compensated = 0;
  for (int j = 0; j < 3; ++j) {
    if (std::abs(tau[j]) > noise.backlash_torque_nm) {
      q_link[j] -= 0.5 * noise.backlash_rad * (tau[j] > 0 ? 1.0 : -1.0);
      ++compensated;
    }
  }
  EXPECT_GE(compensated, 2);  // hip pitch and knee carry the weight in this stance
  EXPECT_LT((comp.p_b_f - FootPosition<double>(robot.leg(0), q_link)).norm(), 1e-15);
  EXPECT_GT((comp.p_b_f - plain.p_b_f).norm(), 1e-3);  // b/2 through ~0.1 m levers
  // The compensated joints keep only the spread of b: (0.3 b)^2 / 12 instead of b^2 / 12.
  EXPECT_LT(comp.covariance.trace(), plain.covariance.trace());
  // Off: identical to the uncompensated measurement.
  noise.backlash_compensation = false;
  const LegKinematicsMeasurement off = MakeLegKinematicsMeasurement(robot.leg(0), q, noise, &F);
  EXPECT_EQ((off.p_b_f - plain.p_b_f).norm(), 0.0);
}

}  // namespace
}  // namespace freedog
