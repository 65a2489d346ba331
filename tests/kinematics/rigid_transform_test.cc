#include "kinematics/rigid_transform.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace freedog {
namespace {

Rigid3d RandomPose(std::mt19937& rng, double angle_scale = 1.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Rigid3d(QuaternionExp<double>(Eigen::Vector3d(u(rng), u(rng), u(rng)) * angle_scale),
                 Eigen::Vector3d(u(rng), u(rng), u(rng)));
}

TEST(RigidTransformTest, ComposeInverseAndApply) {
  std::mt19937 rng(5);
  for (int i = 0; i < 100; ++i) {
    const Rigid3d T_a_b = RandomPose(rng);
    const Rigid3d T_b_c = RandomPose(rng);
    const Eigen::Vector3d p_c(0.3, -0.2, 0.9);
    // Composition agrees with the 4x4 product and with applying one after the other;
    // round-off on numbers of order 1: 1e-14.
    EXPECT_LT(((T_a_b * T_b_c).Matrix() - T_a_b.Matrix() * T_b_c.Matrix()).norm(), 1e-14);
    EXPECT_LT(((T_a_b * T_b_c) * p_c - T_a_b * (T_b_c * p_c)).norm(), 1e-14);
    EXPECT_LT(((T_a_b * T_a_b.Inverse()).Matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-14);
    EXPECT_LT((Rigid3d::FromIsometry(T_a_b.ToIsometry()).Matrix() - T_a_b.Matrix()).norm(), 1e-14);
    EXPECT_LT((Rigid3d::FromMatrix(T_a_b.Matrix()).Matrix() - T_a_b.Matrix()).norm(), 1e-14);
  }
  const Rigid3<float> f = Rigid3d::Identity().cast<float>();
  EXPECT_EQ(f.t, Eigen::Vector3f::Zero());
}

TEST(RigidTransformTest, ExpLogRoundTrip) {
  std::mt19937 rng(9);
  double worst = 0.0;
  for (double scale : {1e-9, 0.01, 1.0, 1.7}) {
    for (int i = 0; i < 50; ++i) {
      const Rigid3d T = RandomPose(rng, scale);
      const Rigid3d back = ExpSE3<double>(LogSE3<double>(T));
      worst = std::max(worst, (back.Matrix() - T.Matrix()).cwiseAbs().maxCoeff());
    }
  }
  // Round-off only (angles below pi, so no branch ambiguity).
  EXPECT_LT(worst, 1e-13);
  // Translation first: a pure translation has xi = [t; 0].
  Vector6<double> xi;
  xi << 1, 2, 3, 0, 0, 0;
  EXPECT_LT((ExpSE3<double>(xi).t - Eigen::Vector3d(1, 2, 3)).norm(), 1e-15);
}

TEST(RigidTransformTest, InterpolateAndAverage) {
  std::mt19937 rng(13);
  const Rigid3d a = RandomPose(rng), b = RandomPose(rng);
  EXPECT_LT((Interpolate(a, b, 0.0).Matrix() - a.Matrix()).norm(), 1e-14);
  EXPECT_LT((Interpolate(a, b, 1.0).Matrix() - b.Matrix()).norm(), 1e-12);
  EXPECT_LT((Interpolate(a, b, 0.5).t - 0.5 * (a.t + b.t)).norm(), 1e-15);
  EXPECT_LT((InterpolateScrew(a, b, 1.0).Matrix() - b.Matrix()).norm(), 1e-12);

  // Symmetric perturbations about a known pose average back to it (round-off: 1e-12).
  const Rigid3d centre = RandomPose(rng);
  std::vector<Rigid3d> poses;
  for (int i = 0; i < 6; ++i) {
    for (double s : {1.0, -1.0}) {
      Vector6<double> xi = Vector6<double>::Zero();
      xi(i) = 0.2 * s;
      poses.push_back(centre * ExpSE3<double>(xi));
    }
  }
  RotationAverageOptions options;
  options.karcher_iterations = 5;
  const Rigid3d mean = AverageRigid(poses, {}, options);
  EXPECT_LT((mean.q.toRotationMatrix() - centre.q.toRotationMatrix()).norm(), 1e-12);
  // Translations: the mean of centre * Exp(+-xi) is not exactly the centre's translation for
  // rotation perturbations (R(+a) t' + R(-a) t' averages to cos-shortened t'), so compare
  // against the explicit mean of the translations.
  Eigen::Vector3d t_mean = Eigen::Vector3d::Zero();
  for (const Rigid3d& p : poses) t_mean += p.t / poses.size();
  EXPECT_LT((mean.t - t_mean).norm(), 1e-15);
}

}  // namespace
}  // namespace freedog
