// Rigid transforms in 3-D (SE(3)) as a unit quaternion and a translation, templated so that
// ceres::Jet flows through composition, inversion, Exp and Log.
//
// Naming: a transform T_a_b maps coordinates in frame b to frame a, p_a = T_a_b * p_b, so
// T_a_c = T_a_b * T_b_c (docs/architecture.md, "Conventions").
//
// Tangent vectors are ordered xi = [rho; phi], translation part first (Barfoot's ordering,
// also Sophus'): ExpSE3(xi) = (ExpSO3(phi), Jl(phi) rho).
#ifndef FREEDOG_KINEMATICS_RIGID_TRANSFORM_H_
#define FREEDOG_KINEMATICS_RIGID_TRANSFORM_H_

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kinematics/rotation.h"

namespace freedog {

template <typename T>
using Vector6 = Eigen::Matrix<T, 6, 1>;

template <typename T>
struct Rigid3 {
  Eigen::Quaternion<T> q = Eigen::Quaternion<T>::Identity();  // rotation R_a_b
  Eigen::Matrix<T, 3, 1> t = Eigen::Matrix<T, 3, 1>::Zero();  // position of b's origin in a

  Rigid3() = default;
  Rigid3(const Eigen::Quaternion<T>& rotation, const Eigen::Matrix<T, 3, 1>& translation)
      : q(rotation), t(translation) {}
  Rigid3(const Matrix3<T>& rotation, const Eigen::Matrix<T, 3, 1>& translation)
      : q(rotation), t(translation) {}

  static Rigid3 Identity() { return Rigid3(); }
  static Rigid3 FromTranslation(const Eigen::Matrix<T, 3, 1>& translation) {
    return Rigid3(Eigen::Quaternion<T>::Identity(), translation);
  }
  static Rigid3 FromIsometry(const Eigen::Transform<T, 3, Eigen::Isometry>& iso) {
    return Rigid3(Eigen::Quaternion<T>(iso.rotation()), iso.translation());
  }
  // From a 4x4 homogeneous matrix; the rotation block is taken as given (not projected).
  static Rigid3 FromMatrix(const Eigen::Matrix<T, 4, 4>& m) {
    return Rigid3(Matrix3<T>(m.template topLeftCorner<3, 3>()),
                  Eigen::Matrix<T, 3, 1>(m.template topRightCorner<3, 1>()));
  }

  Matrix3<T> Rotation() const { return q.toRotationMatrix(); }

  Eigen::Matrix<T, 4, 4> Matrix() const {
    Eigen::Matrix<T, 4, 4> m = Eigen::Matrix<T, 4, 4>::Identity();
    m.template topLeftCorner<3, 3>() = Rotation();
    m.template topRightCorner<3, 1>() = t;
    return m;
  }

  Eigen::Transform<T, 3, Eigen::Isometry> ToIsometry() const {
    Eigen::Transform<T, 3, Eigen::Isometry> iso = Eigen::Transform<T, 3, Eigen::Isometry>::Identity();
    iso.linear() = Rotation();
    iso.translation() = t;
    return iso;
  }

  Rigid3 Inverse() const {
    const Eigen::Quaternion<T> qi = q.conjugate();
    return Rigid3(qi, -(qi * t));
  }

  // T_a_c = T_a_b * T_b_c.
  Rigid3 operator*(const Rigid3& other) const { return Rigid3(q * other.q, q * other.t + t); }

  // p_a = T_a_b * p_b.
  Eigen::Matrix<T, 3, 1> operator*(const Eigen::Matrix<T, 3, 1>& p) const { return q * p + t; }

  template <typename U>
  Rigid3<U> cast() const {
    return Rigid3<U>(q.template cast<U>(), t.template cast<U>());
  }

  // Re-normalise the quaternion (after many compositions, or after reading from a file).
  void Normalize() { q.normalize(); }
};

using Rigid3d = Rigid3<double>;

// Exponential map of SE(3); xi = [rho; phi] (translation first).
template <typename T>
Rigid3<T> ExpSE3(const Vector6<T>& xi) {
  const Vector3<T> rho = xi.template head<3>();
  const Vector3<T> phi = xi.template tail<3>();
  return Rigid3<T>(QuaternionExp<T>(phi), Vector3<T>(LeftJacobianSO3<T>(phi) * rho));
}

// Logarithm map of SE(3), inverse of ExpSE3 for rotation angles below pi.
template <typename T>
Vector6<T> LogSE3(const Rigid3<T>& pose) {
  const Vector3<T> phi = QuaternionLog<T>(pose.q);
  Vector6<T> xi;
  xi.template head<3>() = LeftJacobianInverseSO3<T>(phi) * pose.t;
  xi.template tail<3>() = phi;
  return xi;
}

// Interpolation between two poses with rotation and translation decoupled: the rotation by
// slerp, the translation linearly (s = 0 gives a, s = 1 gives b). This is what a state-history
// lookup needs for latency compensation (§5.2.3): the body position between two samples
// moves along the chord, independently of how the body turns.
template <typename T>
Rigid3<T> Interpolate(const Rigid3<T>& a, const Rigid3<T>& b, const T& s) {
  return Rigid3<T>(QuaternionSlerp<T>(a.q, b.q, s), Vector3<T>(a.t + (b.t - a.t) * s));
}

// Interpolation along the SE(3) geodesic (constant-twist screw motion): a * Exp(s Log(a^-1 b)).
template <typename T>
Rigid3<T> InterpolateScrew(const Rigid3<T>& a, const Rigid3<T>& b, const T& s) {
  const Vector6<T> xi = LogSE3<T>(a.Inverse() * b);
  return a * ExpSE3<T>(Vector6<T>(xi * s));
}

// Weighted mean pose: translations averaged, rotations by AverageRotations (the thesis'
// extrinsic calibration averages translations and combines rotations by Slerp, §5.2.2).
// Empty weights mean equal weights; throws std::invalid_argument like AverageRotations.
inline Rigid3d AverageRigid(const std::vector<Rigid3d>& poses, const std::vector<double>& weights = {},
                            const RotationAverageOptions& options = {}) {
  if (poses.empty()) throw std::invalid_argument("AverageRigid: no poses");
  if (!weights.empty() && weights.size() != poses.size()) {
    throw std::invalid_argument("AverageRigid: " + std::to_string(weights.size()) + " weights for " +
                                std::to_string(poses.size()) + " poses");
  }
  std::vector<Eigen::Quaterniond> rotations;
  rotations.reserve(poses.size());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double total = 0.0;
  for (size_t i = 0; i < poses.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    rotations.push_back(poses[i].q);
    sum += w * poses[i].t;
    total += w;
  }
  const Eigen::Quaterniond q = AverageRotations(rotations, weights, options);
  return Rigid3d(q, Eigen::Vector3d(sum / total));
}

}  // namespace freedog

#endif  // FREEDOG_KINEMATICS_RIGID_TRANSFORM_H_
