#include "estimation/imu_factor.h"

#include <cmath>
#include <memory>
#include <random>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "estimation/imu_preintegration.h"
#include "estimation/state_blocks.h"
#include "kinematics/gravity.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

using Vector15 = Eigen::Matrix<double, 15, 1>;
using Vector9 = Eigen::Matrix<double, 9, 1>;
using Vector7 = Eigen::Matrix<double, 7, 1>;

Eigen::Vector3d Gauss3(std::mt19937* rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  return Eigen::Vector3d(n(*rng), n(*rng), n(*rng));
}

// 50 samples at 200 Hz of random rates (~0.5 rad/s) and specific forces (gravity plus
// ~1 m/s^2), about random linearisation biases.
std::shared_ptr<ImuPreintegration> RandomPreintegration(std::mt19937* rng) {
  auto pre = std::make_shared<ImuPreintegration>(Gauss3(rng, 0.01), Gauss3(rng, 0.05), ImuNoiseOptions());
  for (int k = 0; k < 50; ++k) {
    pre->Integrate(0.005, Gauss3(rng, 0.5), Eigen::Vector3d(0, 0, kGravity) + Gauss3(rng, 1.0));
  }
  return pre;
}

Vector7 RandomPose(std::mt19937* rng) {
  Vector7 x;
  std::normal_distribution<double> n(0.0, 1.0);
  x.head<3>() << n(*rng), n(*rng), n(*rng);
  Eigen::Quaterniond q(n(*rng), n(*rng), n(*rng), n(*rng));
  x.tail<4>() = q.normalized().coeffs();
  return x;
}

// Jacobian of the whitened residual with respect to the tangent of block k: analytic
// (Ceres's ambient Jacobian times PlusJacobian for the pose blocks) and by central
// differences through PoseManifold::Plus.
struct TangentJacobians {
  Eigen::MatrixXd analytic, numeric;
};

TangentJacobians JacobiansOfBlock(const ceres::CostFunction& cost, std::vector<double*> blocks, int k) {
  const PoseManifold manifold;
  const bool is_pose = (k == 0 || k == 2);
  const int ambient = is_pose ? kPoseSize : kSpeedBiasSize;
  const int tangent = is_pose ? kPoseTangentSize : kSpeedBiasSize;

  std::vector<Eigen::Matrix<double, 15, Eigen::Dynamic, Eigen::RowMajor>> J_ambient;
  std::vector<double*> jacobians;
  for (int b = 0; b < 4; ++b) {
    const int size = (b == 0 || b == 2) ? kPoseSize : kSpeedBiasSize;
    J_ambient.emplace_back(15, size);
  }
  for (auto& J : J_ambient) jacobians.push_back(J.data());
  Vector15 r;
  cost.Evaluate(blocks.data(), r.data(), jacobians.data());

  TangentJacobians out;
  if (is_pose) {
    Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus_jacobian;
    manifold.PlusJacobian(blocks[k], plus_jacobian.data());
    out.analytic = J_ambient[k] * plus_jacobian;
  } else {
    out.analytic = J_ambient[k];
  }

  const double h = 1e-6;
  out.numeric.resize(15, tangent);
  const Eigen::VectorXd x0 = Eigen::Map<const Eigen::VectorXd>(blocks[k], ambient);
  Eigen::VectorXd x_plus(ambient), x_minus(ambient);
  for (int c = 0; c < tangent; ++c) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(tangent);
    d[c] = h;
    if (is_pose) {
      manifold.Plus(x0.data(), d.data(), x_plus.data());
      d = -d;
      manifold.Plus(x0.data(), d.data(), x_minus.data());
    } else {
      x_plus = x0 + d;
      x_minus = x0 - d;
    }
    Vector15 r_plus, r_minus;
    std::vector<double*> b = blocks;
    b[k] = x_plus.data();
    cost.Evaluate(b.data(), r_plus.data(), nullptr);
    b[k] = x_minus.data();
    cost.Evaluate(b.data(), r_minus.data(), nullptr);
    out.numeric.col(c) = (r_plus - r_minus) / (2 * h);
  }
  return out;
}

TEST(ImuFactorTest, JacobiansMatchCentralDifferencesOnTangentSpaces) {
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const auto pre = RandomPreintegration(&rng);
    std::unique_ptr<ceres::CostFunction> cost(MakeImuFactor(pre));
    ASSERT_EQ(cost->num_residuals(), 15);
    ASSERT_EQ(cost->parameter_block_sizes(), (std::vector<int32_t>{7, 9, 7, 9}));

    // Random states near (but not at) the prediction, and biases away from the
    // linearisation point so that the bias-correction terms are exercised.
    Vector7 pose_i = RandomPose(&rng);
    Vector9 sb_i, sb_j;
    sb_i << Gauss3(&rng, 1.0), pre->linearization_gyro_bias() + Gauss3(&rng, 0.01),
        pre->linearization_accel_bias() + Gauss3(&rng, 0.05);
    Rigid3d T_j;
    Eigen::Vector3d v_j;
    pre->Predict(PoseFromBlock(pose_i.data()), sb_i.head<3>(), sb_i.segment<3>(3), sb_i.tail<3>(), &T_j,
                 &v_j);
    Vector7 pose_j, tangent_offset_pose;
    Eigen::Matrix<double, 6, 1> offset;
    offset << Gauss3(&rng, 0.05), Gauss3(&rng, 0.05);
    SetPoseBlock(T_j, tangent_offset_pose.data());
    PoseManifold().Plus(tangent_offset_pose.data(), offset.data(), pose_j.data());
    sb_j << v_j + Gauss3(&rng, 0.05), sb_i.segment<3>(3) + Gauss3(&rng, 1e-3),
        sb_i.tail<3>() + Gauss3(&rng, 1e-2);

    const std::vector<double*> blocks = {pose_i.data(), sb_i.data(), pose_j.data(), sb_j.data()};
    for (int k = 0; k < 4; ++k) {
      const TangentJacobians J = JacobiansOfBlock(*cost, blocks, k);
      ASSERT_TRUE(J.analytic.allFinite());
      const double rel = (J.analytic - J.numeric).cwiseAbs().maxCoeff() / J.analytic.cwiseAbs().maxCoeff();
      worst = std::max(worst, rel);
      // Central differences with h = 1e-6: truncation ~h^2 and rounding ~eps |r| / h, both
      // below 1e-8 of the largest entry here; 1e-6 catches any wrong sign or frame.
      EXPECT_LT(rel, 1e-6) << "trial " << trial << " block " << k;
    }
  }
  std::printf("IMU factor Jacobians: max relative error vs central differences %.3e\n", worst);
}

TEST(ImuFactorTest, EmptyPreintegrationGivesFiniteFactor) {
  // No sample: zero covariance, regularised by kImuCovarianceFloor.
  auto pre = std::make_shared<ImuPreintegration>(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                                 ImuNoiseOptions());
  const Eigen::Matrix<double, 15, 15> W = ImuSqrtInformation(*pre);
  EXPECT_TRUE(W.allFinite());
  // Largest whitening 1 / sqrt(floor), to rounding.
  EXPECT_NEAR(W.cwiseAbs().maxCoeff(), 1.0 / std::sqrt(kImuCovarianceFloor), 1.0);
  std::unique_ptr<ceres::CostFunction> cost(MakeImuFactor(pre));
  Vector7 pose;
  SetPoseBlock(Rigid3d(), pose.data());
  Vector9 sb = Vector9::Zero();
  const double* blocks[] = {pose.data(), sb.data(), pose.data(), sb.data()};
  Vector15 r;
  Eigen::Matrix<double, 15, 7, Eigen::RowMajor> J0;
  double* jacobians[] = {J0.data(), nullptr, nullptr, nullptr};
  ASSERT_TRUE(cost->Evaluate(blocks, r.data(), jacobians));
  EXPECT_EQ(r.norm(), 0.0);  // identical states, nothing integrated
  EXPECT_TRUE(J0.allFinite());
}

TEST(ImuFactorTest, WhiteningInvertsCovariance) {
  std::mt19937 rng(3);
  const auto pre = RandomPreintegration(&rng);
  const Eigen::Matrix<double, 15, 15> W = ImuSqrtInformation(*pre);
  const Eigen::Matrix<double, 15, 15> P = W.transpose() * W * pre->covariance();
  // W^T W cov = I up to the conditioning of cov (~1e6 here) times eps.
  EXPECT_LT((P - Eigen::Matrix<double, 15, 15>::Identity()).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(ImuFactorTest, SolveRecoversPredictedEndState) {
  // Ceres owns the factor and the manifolds; with node i fixed, the optimum of a single IMU
  // factor is the prediction (zero residual).
  std::mt19937 rng(11);
  const auto pre = RandomPreintegration(&rng);
  Vector7 pose_i = RandomPose(&rng), pose_j;
  Vector9 sb_i, sb_j;
  sb_i << 0.3, -0.2, 0.1, pre->linearization_gyro_bias() + Gauss3(&rng, 0.005),
      pre->linearization_accel_bias() + Gauss3(&rng, 0.02);
  Rigid3d T_expected;
  Eigen::Vector3d v_expected;
  pre->Predict(PoseFromBlock(pose_i.data()), sb_i.head<3>(), sb_i.segment<3>(3), sb_i.tail<3>(), &T_expected,
               &v_expected);
  // Start j away from the answer.
  Eigen::Matrix<double, 6, 1> offset;
  offset << 0.1, -0.1, 0.05, 0.05, -0.03, 0.02;
  Vector7 expected_block;
  SetPoseBlock(T_expected, expected_block.data());
  PoseManifold().Plus(expected_block.data(), offset.data(), pose_j.data());
  sb_j << v_expected + Eigen::Vector3d(0.1, 0.1, -0.1), sb_i.tail<6>();

  ceres::Problem problem;
  problem.AddResidualBlock(MakeImuFactor(pre), nullptr, pose_i.data(), sb_i.data(), pose_j.data(),
                           sb_j.data());
  problem.SetManifold(pose_i.data(), new PoseManifold);
  problem.SetManifold(pose_j.data(), new PoseManifold);
  problem.SetParameterBlockConstant(pose_i.data());
  problem.SetParameterBlockConstant(sb_i.data());
  ceres::Solver::Options options;
  options.max_num_iterations = 20;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const Rigid3d T_j = PoseFromBlock(pose_j.data());
  const double e_rot = QuaternionLog<double>(T_expected.q.conjugate() * T_j.q).norm();
  // Gauss-Newton on a residual that is exactly solvable converges to rounding; 1e-9 leaves
  // room for the whitening's ~1e3 scale in the final step.
  EXPECT_LT((T_j.t - T_expected.t).norm(), 1e-9);
  EXPECT_LT(e_rot, 1e-9);
  EXPECT_LT((sb_j.head<3>() - v_expected).norm(), 1e-9);
}

}  // namespace
}  // namespace freedog
