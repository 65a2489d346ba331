#include "estimation/state_blocks.h"

#include <random>

#include <gtest/gtest.h>

#include "kinematics/rotation.h"

namespace freedog {
namespace {

Eigen::Matrix<double, 7, 1> RandomPose(std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix<double, 7, 1> x;
  x.head<3>() << n(*rng), n(*rng), n(*rng);
  Eigen::Quaterniond q(n(*rng), n(*rng), n(*rng), n(*rng));
  q.normalize();
  x.tail<4>() = q.coeffs();
  return x;
}

TEST(PoseManifoldTest, MinusInvertsPlus) {
  // Minus(Plus(x, d), x) = d exactly up to rounding for |dphi| < pi.
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 0.5);
  PoseManifold m;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Matrix<double, 7, 1> x = RandomPose(&rng);
    Eigen::Matrix<double, 6, 1> d;
    for (int i = 0; i < 6; ++i) d[i] = n(rng);
    Eigen::Matrix<double, 7, 1> y;
    Eigen::Matrix<double, 6, 1> back;
    ASSERT_TRUE(m.Plus(x.data(), d.data(), y.data()));
    ASSERT_TRUE(m.Minus(y.data(), x.data(), back.data()));
    EXPECT_LT((back - d).norm(), 1e-12);
  }
}

TEST(PoseManifoldTest, RotationIsPerturbedOnTheRight) {
  PoseManifold m;
  std::mt19937 rng(2);
  const Eigen::Matrix<double, 7, 1> x = RandomPose(&rng);
  Eigen::Matrix<double, 6, 1> d;
  d << 0.1, 0.2, 0.3, 0.01, -0.02, 0.03;
  Eigen::Matrix<double, 7, 1> y;
  m.Plus(x.data(), d.data(), y.data());
  const Eigen::Quaterniond expected =
      Eigen::Quaterniond(x.tail<4>()) * QuaternionExp<double>(Eigen::Vector3d(d.tail<3>()));
  EXPECT_LT((Eigen::Quaterniond(y.tail<4>()).coeffs() - expected.coeffs()).norm(), 1e-15);
  EXPECT_LT((y.head<3>() - x.head<3>() - d.head<3>()).norm(), 1e-15);
}

TEST(PoseManifoldTest, JacobiansMatchCentralDifferences) {
  // Bound 1e-8: central differences with h = 1e-6 have O(h^2) truncation error.
  PoseManifold m;
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix<double, 7, 1> x = RandomPose(&rng);
    Eigen::Matrix<double, 7, 6, Eigen::RowMajor> J;
    m.PlusJacobian(x.data(), J.data());
    Eigen::Matrix<double, 6, 7, Eigen::RowMajor> Jm;
    m.MinusJacobian(x.data(), Jm.data());
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      Eigen::Matrix<double, 7, 1> yp, ym;
      d[k] = h;
      m.Plus(x.data(), d.data(), yp.data());
      d[k] = -h;
      m.Plus(x.data(), d.data(), ym.data());
      EXPECT_LT(((yp - ym) / (2 * h) - J.col(k)).norm(), 1e-8) << "column " << k;
    }
    // MinusJacobian is a left inverse of PlusJacobian.
    EXPECT_LT((Jm * J - Eigen::Matrix<double, 6, 6>::Identity()).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace freedog
