#include "kinematics/rotation.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/kinematics/kinematics_test_util.h"

namespace freedog {
namespace {

using testing_util::Sci;

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

TEST(RotationTest, HatVeeAreInverse) {
  const Eigen::Vector3d w(0.3, -1.2, 2.5);
  // Pure data movement: exact.
  EXPECT_EQ(Vee<double>(Hat<double>(w)), w);
  const Eigen::Vector3d v(-0.7, 0.1, 0.4);
  // W v = w x v to round-off (a few ulps of numbers of order 1).
  EXPECT_LT((Hat<double>(w) * v - w.cross(v)).norm(), 1e-15);
}

TEST(RotationTest, ExpLogRoundTripAllAngles) {
  std::mt19937 rng(7);
  // Angles from 1e-12 (Taylor branch) through pi - 1e-9 (near-pi branch).
  const std::vector<double> angles = {0.0, 1e-12, 1e-8, 1e-5,       1e-4,       0.1,
                                      1.0, 2.0,   3.0,  kPi - 1e-3, kPi - 1e-6, kPi - 1e-9};
  double worst = 0.0;
  for (double angle : angles) {
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d w = RandomUnit(rng) * angle;
      const Eigen::Matrix3d R = ExpSO3<double>(w);
      // Orthonormal to round-off.
      EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-14);
      worst = std::max(worst, (LogSO3<double>(R) - w).norm());
    }
  }
  // Near pi the angle comes from atan2 and the axis from the symmetric part of R, both
  // well conditioned, so only round-off remains (measured ~3e-15); 1e-9 leaves margin for
  // other compilers and flags.
  EXPECT_LT(worst, 1e-9);
  RecordProperty("exp_log_worst", Sci(worst));
}

TEST(RotationTest, LogAtExactlyPi) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -2).normalized();
  const Eigen::Matrix3d R = ExpSO3<double>(Eigen::Vector3d(axis * kPi));
  const Eigen::Vector3d w = LogSO3<double>(R);
  // At pi, w and -w are the same rotation; either is right. Angle to 1e-12.
  EXPECT_NEAR(w.norm(), kPi, 1e-12);
  EXPECT_LT(std::min((w - axis * kPi).norm(), (w + axis * kPi).norm()), 1e-7);
  EXPECT_LT((ExpSO3<double>(w) - R).norm(), 1e-12);
}

TEST(RotationTest, QuaternionExpMatchesMatrixExp) {
  std::mt19937 rng(3);
  for (double angle : {0.0, 1e-9, 0.5, 3.0}) {
    const Eigen::Vector3d w = RandomUnit(rng) * angle;
    // Two closed forms of the same rotation: round-off only.
    EXPECT_LT((QuaternionExp<double>(w).toRotationMatrix() - ExpSO3<double>(w)).norm(), 1e-14);
    EXPECT_LT((QuaternionLog<double>(QuaternionExp<double>(w)) - w).norm(), 1e-13);
  }
}

// Central differences of Exp, compared with the right and left Jacobians:
// Log(Exp(w)^T Exp(w + h e_i)) / h -> Jr e_i, Log(Exp(w + h e_i) Exp(w)^T) / h -> Jl e_i.
TEST(RotationTest, JacobiansMatchCentralDifferences) {
  std::mt19937 rng(11);
  const double h = 1e-6;
  double worst = 0.0;
  for (double angle : {1e-7, 0.3, 1.5, 3.0}) {
    const Eigen::Vector3d w = RandomUnit(rng) * angle;
    const Eigen::Matrix3d R = ExpSO3<double>(w);
    Eigen::Matrix3d Jr_num, Jl_num;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d d = Eigen::Vector3d::Unit(i) * h;
      const Eigen::Matrix3d Rp = ExpSO3<double>(Eigen::Vector3d(w + d));
      const Eigen::Matrix3d Rm = ExpSO3<double>(Eigen::Vector3d(w - d));
      Jr_num.col(i) = (LogSO3<double>(Eigen::Matrix3d(R.transpose() * Rp)) -
                       LogSO3<double>(Eigen::Matrix3d(R.transpose() * Rm))) /
                      (2 * h);
      Jl_num.col(i) = (LogSO3<double>(Eigen::Matrix3d(Rp * R.transpose())) -
                       LogSO3<double>(Eigen::Matrix3d(Rm * R.transpose()))) /
                      (2 * h);
    }
    worst = std::max(worst, (Jr_num - RightJacobianSO3<double>(w)).cwiseAbs().maxCoeff());
    worst = std::max(worst, (Jl_num - LeftJacobianSO3<double>(w)).cwiseAbs().maxCoeff());
    // Inverses: products with the Jacobians are the identity to round-off.
    EXPECT_LT((RightJacobianInverseSO3<double>(w) * RightJacobianSO3<double>(w) - Eigen::Matrix3d::Identity())
                  .norm(),
              1e-12);
    EXPECT_LT(
        (LeftJacobianInverseSO3<double>(w) * LeftJacobianSO3<double>(w) - Eigen::Matrix3d::Identity()).norm(),
        1e-12);
  }
  // Central differences with h = 1e-6: truncation O(h^2) ~ 1e-12, round-off eps / h ~ 1e-10.
  EXPECT_LT(worst, 1e-8);
}

TEST(RotationTest, SlerpEndpointsAndMidpoint) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, -0.5, 1.0).normalized();
  const Eigen::Quaterniond a = QuaternionExp<double>(Eigen::Vector3d(0.1, 0.2, -0.3));
  const Eigen::Quaterniond b = a * QuaternionExp<double>(Eigen::Vector3d(axis * 1.2));
  // Endpoints and midpoint are exact up to round-off (1e-14 on unit-norm coefficients).
  EXPECT_LT(QuaternionSlerp(a, b, 0.0).angularDistance(a), 1e-14);
  EXPECT_LT(QuaternionSlerp(a, b, 1.0).angularDistance(b), 1e-7);  // acos-based distance: ~sqrt(eps)
  const Eigen::Quaterniond mid = QuaternionSlerp(a, b, 0.5);
  const Eigen::Quaterniond expected = a * QuaternionExp<double>(Eigen::Vector3d(axis * 0.6));
  EXPECT_LT((mid.toRotationMatrix() - expected.toRotationMatrix()).norm(), 1e-14);
  // Agrees with Eigen's own slerp.
  EXPECT_LT((mid.toRotationMatrix() - a.slerp(0.5, b).toRotationMatrix()).norm(), 1e-14);
  // Shortest arc: b and -b give the same path.
  Eigen::Quaterniond b_neg = b;
  b_neg.coeffs() = -b.coeffs();
  EXPECT_LT(
      (QuaternionSlerp(a, b_neg, 0.3).toRotationMatrix() - QuaternionSlerp(a, b, 0.3).toRotationMatrix())
          .norm(),
      1e-14);
}

TEST(RotationTest, AverageRecoversMeanOfSymmetricPerturbations) {
  const Eigen::Quaterniond mean = QuaternionExp<double>(Eigen::Vector3d(0.4, -0.8, 1.1));
  std::vector<Eigen::Quaterniond> samples;
  for (int i = 0; i < 3; ++i) {
    for (double sign : {1.0, -1.0}) {
      Eigen::Quaterniond q =
          mean * QuaternionExp<double>(Eigen::Vector3d(Eigen::Vector3d::Unit(i) * 0.3 * sign));
      if (i == 1) q.coeffs() = -q.coeffs();  // sign ambiguity must not matter
      samples.push_back(q);
    }
  }
  // Perturbations in +-pairs along the axes: the chordal and Karcher means equal the centre
  // exactly by symmetry; only round-off remains.
  EXPECT_LT(AverageRotations(samples).angularDistance(mean), 1e-7);
  RotationAverageOptions options;
  options.karcher_iterations = 10;
  const Eigen::Quaterniond karcher = AverageRotations(samples, {}, options);
  EXPECT_LT((karcher.toRotationMatrix() - mean.toRotationMatrix()).norm(), 1e-12);
  // Weights: a single weighted sample dominates.
  const std::vector<double> weights = {1, 0, 0, 0, 0, 0};
  EXPECT_LT((AverageRotations(samples, weights).toRotationMatrix() - samples[0].toRotationMatrix()).norm(),
            1e-12);
  EXPECT_THROW(AverageRotations({}), std::invalid_argument);
}

TEST(RotationTest, RotationAboutAxis) {
  // A quarter turn about z maps x to y (exact up to round-off).
  const Eigen::Matrix3d R = RotationAboutAxis<double>(Eigen::Vector3d(0, 0, 2), kPi / 2);
  EXPECT_LT((R * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
}

}  // namespace
}  // namespace freedog
