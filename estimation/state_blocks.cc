#include "estimation/state_blocks.h"

#include "kinematics/rotation.h"

namespace freedog {
namespace {

// Left and right multiplication matrices of a quaternion in (x, y, z, w) order:
// a * b = QuatLeft(a) b = QuatRight(b) a, all as 4-vectors (x, y, z, w).
Eigen::Matrix4d QuatLeft(const Eigen::Quaterniond& a) {
  const double x = a.x(), y = a.y(), z = a.z(), w = a.w();
  Eigen::Matrix4d L;
  L << w, -z, y, x, z, w, -x, y, -y, x, w, z, -x, -y, -z, w;
  return L;
}

}  // namespace

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  Eigen::Map<Eigen::Vector3d> p_out(x_plus_delta);
  Eigen::Map<Eigen::Quaterniond> q_out(x_plus_delta + 3);
  p_out = PosePosition(x) + Eigen::Map<const Eigen::Vector3d>(delta);
  q_out =
      (PoseRotation(x) * QuaternionExp<double>(Eigen::Vector3d(delta[3], delta[4], delta[5]))).normalized();
  return true;
}

bool PoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  // d(q * Exp(dphi))/d dphi at 0 = QuatLeft(q) * d Exp/d dphi = QuatLeft(q) [I/2; 0].
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topLeftCorner<3, 3>().setIdentity();
  J.bottomRightCorner<4, 3>() = 0.5 * QuatLeft(Eigen::Quaterniond(PoseRotation(x))).leftCols<3>();
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Map<Eigen::Matrix<double, 6, 1>> d(y_minus_x);
  d.head<3>() = PosePosition(y) - PosePosition(x);
  d.tail<3>() = QuaternionLog<double>(PoseRotation(x).conjugate() * PoseRotation(y));
  return true;
}

bool PoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  // d Log(x^-1 y)/dy at y = x = 2 [I 0] QuatLeft(x^-1): the left inverse of PlusJacobian.
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topLeftCorner<3, 3>().setIdentity();
  J.bottomRightCorner<3, 4>() = 2.0 * QuatLeft(Eigen::Quaterniond(PoseRotation(x)).conjugate()).topRows<3>();
  return true;
}

void SetPoseBlock(const Rigid3d& T, double* pose) {
  Eigen::Map<Eigen::Vector3d> p(pose);
  Eigen::Map<Eigen::Quaterniond> q(pose + 3);
  p = T.t;
  q = T.q.normalized();
}

Rigid3d PoseFromBlock(const double* pose) {
  return Rigid3d(Eigen::Quaterniond(PoseRotation(pose)).normalized(), Eigen::Vector3d(PosePosition(pose)));
}

}  // namespace freedog
