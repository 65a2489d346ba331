// ceres::Jet through the SO(3)/SE(3) helpers: derivatives must be finite and correct at the
// identity, where the closed forms divide by the angle (the Taylor branches take over).
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "kinematics/rigid_transform.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

using Jet = ceres::Jet<double, 3>;

Vector3<Jet> JetVector(const Eigen::Vector3d& v) {
  Vector3<Jet> j;
  for (int i = 0; i < 3; ++i) j(i) = Jet(v(i), i);
  return j;
}

TEST(RotationJetTest, ExpAtIdentityHasHatDerivative) {
  const Matrix3<Jet> R = ExpSO3<Jet>(JetVector(Eigen::Vector3d::Zero()));
  // d Exp(w) / d w_k at 0 = Hat(e_k): exact (Taylor coefficients are exact at 0).
  for (int k = 0; k < 3; ++k) {
    const Eigen::Matrix3d H = Hat<double>(Eigen::Vector3d::Unit(k));
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(R(r, c).v(k), H(r, c), 1e-15);
    }
  }
}

TEST(RotationJetTest, LogOfExpHasIdentityDerivative) {
  // d Log(Exp(w)) / d w = I for angles below pi, including at and near 0; round-off 1e-9
  // (the derivative of atan2 near pi - 0.5 loses a few digits).
  for (double angle : {0.0, 1e-6, 0.7, 2.6}) {
    const Eigen::Vector3d w = Eigen::Vector3d(0.3, -0.4, 0.5).normalized() * angle;
    const Vector3<Jet> w_back = LogSO3<Jet>(ExpSO3<Jet>(JetVector(w)));
    const Vector3<Jet> w_quat = QuaternionLog<Jet>(QuaternionExp<Jet>(JetVector(w)));
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(w_back(r).a, w(r), 1e-12);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(w_back(r).v(c), r == c ? 1.0 : 0.0, 1e-9) << "angle " << angle;
        EXPECT_NEAR(w_quat(r).v(c), r == c ? 1.0 : 0.0, 1e-9) << "angle " << angle;
      }
    }
  }
}

TEST(RotationJetTest, RigidTransformComposesJets) {
  const Rigid3<Jet> T(QuaternionExp<Jet>(JetVector(Eigen::Vector3d(0.1, 0.2, 0.3))), Vector3<Jet>::Zero());
  const Vector3<Jet> p = T.Inverse() * (T * Vector3<Jet>(Jet(1.0), Jet(2.0), Jet(3.0)));
  // Inverse undoes the rotation for every value of the rotation vector: zero derivative.
  for (int r = 0; r < 3; ++r) EXPECT_NEAR(p(r).v.norm(), 0.0, 1e-14);
}

}  // namespace
}  // namespace freedog
