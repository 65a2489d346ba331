#include "kinematics/rigid_registration.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "kinematics/rotation.h"

namespace freedog {
namespace {

Rigid3d RandomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d w(u(rng), u(rng), u(rng));
  return Rigid3d(QuaternionExp<double>(Eigen::Vector3d(w * 1.5)), Eigen::Vector3d(u(rng), u(rng), u(rng)));
}

// Four LittleDog-like foot centres in B (a 0.2 m x 0.12 m rectangle, 0.14 m below the body).
std::vector<Eigen::Vector3d> Feet() {
  return {Eigen::Vector3d(0.101, 0.06, -0.14), Eigen::Vector3d(0.101, -0.06, -0.14),
          Eigen::Vector3d(-0.101, 0.06, -0.14), Eigen::Vector3d(-0.09, -0.06, -0.13)};
}

double RotationError(const Rigid3d& a, const Rigid3d& b) { return a.q.angularDistance(b.q); }

// Exact data: both solvers are closed-form up to an SVD, so 1e-12 (m and rad) is a few
// hundred ulps of the unit-sized inputs.
TEST(RigidRegistration, ThreePointsClosedFormExact) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const Rigid3d T = RandomPose(rng);
    const std::vector<Eigen::Vector3d> b = Feet();
    Eigen::Vector3d p_b[3] = {b[0], b[1], b[3]}, p_a[3];
    for (int i = 0; i < 3; ++i) p_a[i] = T * p_b[i];
    const RigidRegistrationResult r = RegisterThreePoints(p_b, p_a);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_LT(RotationError(r.T_a_b, T), 1e-12);
    EXPECT_LT((r.T_a_b.t - T.t).norm(), 1e-12);
    EXPECT_LT(r.rms_error_m, 1e-12);
  }
}

TEST(RigidRegistration, LeastSquaresExactForThreeAndFour) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 50; ++trial) {
    const Rigid3d T = RandomPose(rng);
    for (int n : {3, 4}) {
      std::vector<Eigen::Vector3d> b = Feet(), a;
      b.resize(n);
      for (const auto& p : b) a.push_back(T * p);
      const RigidRegistrationResult r = RegisterPointsLeastSquares(b, a);
      ASSERT_TRUE(r.ok) << r.message;
      EXPECT_LT(RotationError(r.T_a_b, T), 1e-12) << n;
      EXPECT_LT((r.T_a_b.t - T.t).norm(), 1e-12) << n;
    }
  }
}

// Coplanar points are where a naive SVD solution returns a reflection; the result must be a
// proper rotation that maps the points.
TEST(RigidRegistration, CoplanarPointsGiveProperRotation) {
  std::mt19937 rng(3);
  const Rigid3d T = RandomPose(rng);
  std::vector<Eigen::Vector3d> b = Feet(), a;
  for (auto& p : b) p.z() = -0.14;
  for (const auto& p : b) a.push_back(T * p);
  const RigidRegistrationResult r = RegisterPointsLeastSquares(b, a);
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.T_a_b.Rotation().determinant(), 1.0, 1e-12);
  EXPECT_LT(RotationError(r.T_a_b, T), 1e-12);
}

// 1 mm isotropic noise on four feet spread over ~0.2 m x 0.12 m: the rotation error is about
// sigma / spread ~ 1e-2 rad and the translation error ~ sigma + 0.14 m x that. Bounds at
// three times those over 100 seeds; least squares must never leave a larger residual than
// the closed form on the same three points (it minimises exactly that).
TEST(RigidRegistration, NoisyRecoveryIsBounded) {
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 1e-3);
  double max_rot = 0.0, max_trans = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    const Rigid3d T = RandomPose(rng);
    const std::vector<Eigen::Vector3d> b = Feet();
    std::vector<Eigen::Vector3d> a;
    for (const auto& p : b) a.push_back(T * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    const RigidRegistrationResult r = RegisterPointsLeastSquares(b, a);
    ASSERT_TRUE(r.ok);
    max_rot = std::max(max_rot, RotationError(r.T_a_b, T));
    max_trans = std::max(max_trans, (r.T_a_b.t - T.t).norm());

    const std::vector<Eigen::Vector3d> b3(b.begin(), b.begin() + 3), a3(a.begin(), a.begin() + 3);
    const RigidRegistrationResult ls3 = RegisterPointsLeastSquares(b3, a3);
    const RigidRegistrationResult cf3 = RegisterThreePoints(b3.data(), a3.data());
    ASSERT_TRUE(ls3.ok && cf3.ok);
    EXPECT_LE(ls3.rms_error_m, cf3.rms_error_m + 1e-15);
  }
  EXPECT_LT(max_rot, 0.03);
  EXPECT_LT(max_trans, 0.006);
}

TEST(RigidRegistration, DegenerateInputsAreReported) {
  std::vector<Eigen::Vector3d> line = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0),
                                       Eigen::Vector3d(0.2, 0, 0)};
  EXPECT_FALSE(RegisterPointsLeastSquares(line, line).ok);
  EXPECT_FALSE(RegisterThreePoints(line.data(), line.data()).ok);
  std::vector<Eigen::Vector3d> two(line.begin(), line.begin() + 2);
  EXPECT_FALSE(RegisterPointsLeastSquares(two, two).ok);
  std::vector<Eigen::Vector3d> bad = Feet();
  bad[1].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(RegisterPointsLeastSquares(bad, Feet()).ok);
  EXPECT_THROW(RegisterPointsLeastSquares(Feet(), line), std::invalid_argument);
}

}  // namespace
}  // namespace freedog
