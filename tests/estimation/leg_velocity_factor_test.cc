#include "estimation/leg_velocity_factor.h"

#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "estimation/state_blocks.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/robot_model.h"
#include "tests/estimation/jacobian_check.h"

namespace freedog {
namespace {

struct Scene {
  Rigid3d T_w_b;
  Eigen::Vector3d v_w_b, w_b, gyro_bias, q_leg, dq_leg;
};

// A body moving and turning over a stance foot at rest in W: the joint rates are the ones
// that keep the foot still, dq = J^-1 (-(R^T v + w x p)).
Scene RestingFootScene(const RobotModel& robot, int leg, std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Scene s;
  s.T_w_b = Rigid3d(Eigen::Quaterniond(n(*rng), n(*rng), n(*rng), n(*rng)).normalized(),
                    Eigen::Vector3d(n(*rng), n(*rng), 0.2));
  s.v_w_b = 0.1 * Eigen::Vector3d(n(*rng), n(*rng), n(*rng));
  s.w_b = 0.3 * Eigen::Vector3d(n(*rng), n(*rng), n(*rng));
  s.gyro_bias = 0.01 * Eigen::Vector3d(n(*rng), n(*rng), n(*rng));
  s.q_leg = LegJoints<double>(robot, leg, robot.NominalStanceJoints()) +
            0.05 * Eigen::Vector3d(n(*rng), n(*rng), n(*rng));
  const Eigen::Vector3d p = FootPosition<double>(robot.leg(leg), s.q_leg);
  const Eigen::Vector3d v_f_b = -(s.T_w_b.q.conjugate() * s.v_w_b + s.w_b.cross(p));
  s.dq_leg = FootJacobian<double>(robot.leg(leg), s.q_leg).inverse() * v_f_b;
  return s;
}

void Blocks(const Scene& s, double* pose, double* speed_bias) {
  SetPoseBlock(s.T_w_b, pose);
  Eigen::Map<Eigen::Matrix<double, 9, 1>> sb(speed_bias);
  sb << s.v_w_b, s.gyro_bias, Eigen::Vector3d::Zero();
}

TEST(LegVelocityFactorTest, ZeroForAFootAtRestAndWhitened) {
  const RobotModel robot = RobotModel::LittleDog();
  std::mt19937 rng(11);
  const LegVelocityNoiseOptions noise;
  for (int k = 0; k < 4; ++k) {
    const Scene s = RestingFootScene(robot, k, &rng);
    const LegVelocityMeasurement m =
        MakeLegVelocityMeasurement(robot.leg(k), s.q_leg, s.dq_leg, 0.01, s.w_b + s.gyro_bias, noise);
    EXPECT_LT(
        (m.sqrt_information.transpose() * m.sqrt_information * m.covariance - Eigen::Matrix3d::Identity())
            .norm(),
        1e-9);
    double pose[kPoseSize], sb[kSpeedBiasSize];
    Blocks(s, pose, sb);
    std::unique_ptr<ceres::CostFunction> cost(MakeLegVelocityFactor(m));
    const double* blocks[] = {pose, sb};
    double r[3];
    ASSERT_TRUE(cost->Evaluate(blocks, r, nullptr));
    EXPECT_LT(Eigen::Map<Eigen::Vector3d>(r).norm(), 1e-9);  // exact up to rounding
    // The body 1 cm/s faster along W x than the legs say: r = L (R^T e).
    sb[0] += 0.01;
    ASSERT_TRUE(cost->Evaluate(blocks, r, nullptr));
    const Eigen::Vector3d expected =
        m.sqrt_information * (s.T_w_b.q.conjugate() * Eigen::Vector3d(0.01, 0, 0));
    EXPECT_LT((Eigen::Map<Eigen::Vector3d>(r) - expected).norm(), 1e-9);
  }
}

TEST(LegVelocityFactorTest, CovarianceHasItsThreeTerms) {
  // Foot-speed floor alone, then the encoder-rate and gyro terms added exactly.
  const RobotModel robot = RobotModel::LittleDog();
  const Eigen::Vector3d q = LegJoints<double>(robot, 1, robot.NominalStanceJoints());
  LegVelocityNoiseOptions floor_only;
  floor_only.gyro_noise_density = 0.0;
  floor_only.encoder_resolution_rad = 0.0;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const LegVelocityMeasurement f = MakeLegVelocityMeasurement(robot.leg(1), q, zero, 0.01, zero, floor_only);
  EXPECT_LT((f.covariance - 0.04 * 0.04 * Eigen::Matrix3d::Identity()).norm(), 1e-15);
  const LegVelocityNoiseOptions noise;
  const LegVelocityMeasurement m = MakeLegVelocityMeasurement(robot.leg(1), q, zero, 0.01, zero, noise);
  const Eigen::Matrix3d J = FootJacobian<double>(robot.leg(1), q);
  const Eigen::Matrix3d P = Hat<double>(FootPosition<double>(robot.leg(1), q));
  const double rate_var = 2.0 * 1e-8 / 12.0 / 1e-4;  // 2 s^2/12/dt^2, s = 1e-4 rad, dt = 10 ms
  const double gyro_var = 1.7e-3 * 1.7e-3 * 100.0;
  EXPECT_LT(
      (m.covariance - f.covariance - rate_var * J * J.transpose() - gyro_var * P * P.transpose()).norm(),
      1e-15);
}

TEST(LegVelocityFactorTest, JacobiansMatchNumericalDerivatives) {
  // Central differences on the PoseManifold tangent and the Euclidean speed-bias block;
  // 1e-6 relative is far above the step's truncation error.
  const RobotModel robot = RobotModel::LittleDog();
  std::mt19937 rng(12);
  PoseManifold manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&manifold, nullptr};
  for (int trial = 0; trial < 20; ++trial) {
    const int k = trial % 4;
    Scene s = RestingFootScene(robot, k, &rng);
    const LegVelocityMeasurement m = MakeLegVelocityMeasurement(robot.leg(k), s.q_leg, s.dq_leg * 1.3, 0.01,
                                                                s.w_b, LegVelocityNoiseOptions());
    std::unique_ptr<ceres::CostFunction> cost(MakeLegVelocityFactor(m));
    double pose[kPoseSize], sb[kSpeedBiasSize];
    Blocks(s, pose, sb);
    const double* blocks[] = {pose, sb};
    const JacobianCheck check = CheckJacobians(*cost, manifolds, blocks);
    ASSERT_TRUE(check.evaluated) << check.log;
    EXPECT_LT(check.max_relative_error, 1e-6) << check.log;
  }
}

TEST(LegVelocityFactorTest, InvalidOptionsAreRejected) {
  LegVelocityNoiseOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.foot_speed_sigma_mps = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("foot_speed_sigma_mps"), std::string::npos);
}

}  // namespace
}  // namespace freedog
