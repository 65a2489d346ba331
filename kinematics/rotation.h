// SO(3) helpers: hat/vee, exponential and logarithm maps, their Jacobians, slerp and
// rotation averaging.
//
// Every function that a residual may call is templated on the scalar so that ceres::Jet
// flows through it (the Sophus/manif habit): branches compare only the scalar part, and the
// small-angle branches use Taylor series instead of dividing by a vanishing angle, so that
// derivatives stay finite at the identity.
//
// Conventions: a rotation vector w = theta * axis; ExpSO3(w) = I + sin(t)/t W + (1-cos t)/t^2 W^2
// (Rodrigues); the right Jacobian Jr(w) satisfies Exp(w + d) ~= Exp(w) Exp(Jr(w) d) and the
// left Jacobian Exp(w + d) ~= Exp(Jl(w) d) Exp(w) (Barfoot, "State Estimation for Robotics",
// §7.1.3; Jl(w) = Jr(-w) = Jr(w)^T).
#ifndef FREEDOG_KINEMATICS_ROTATION_H_
#define FREEDOG_KINEMATICS_ROTATION_H_

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace freedog {

template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;

namespace rotation_internal {

// Below this squared angle the Taylor branches are used. With terms up to theta^4 the
// truncation error is O(theta^6) ~ 1e-24, far below double precision, and the closed
// forms would lose digits to cancellation in (1 - cos t) / t^2 long before.
constexpr double kSmallAngleSquared = 1e-8;

// Near pi the axis is read from the symmetric part of R instead of its skew part, because
// sin(theta) -> 0 makes vee(R - R^T) useless there. cos(theta) < this selects that branch.
constexpr double kNearPiCosine = -0.99;

}  // namespace rotation_internal

// Skew-symmetric matrix W such that W v = w x v.
template <typename T>
Matrix3<T> Hat(const Vector3<T>& w) {
  Matrix3<T> W;
  W << T(0), -w(2), w(1), w(2), T(0), -w(0), -w(1), w(0), T(0);
  return W;
}

// Inverse of Hat; reads the skew part (averaging the two copies of each entry so that a
// slightly non-skew input gives the nearest skew vector).
template <typename T>
Vector3<T> Vee(const Matrix3<T>& W) {
  return Vector3<T>(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1)) * T(0.5);
}

// Rodrigues' formula. Exact to double precision for all angles.
template <typename T>
Matrix3<T> ExpSO3(const Vector3<T>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = w.squaredNorm();
  const Matrix3<T> W = Hat(w);
  T a, b;  // sin(t)/t, (1 - cos t)/t^2
  if (theta2 < T(rotation_internal::kSmallAngleSquared)) {
    a = T(1) - theta2 / T(6) + theta2 * theta2 / T(120);
    b = T(0.5) - theta2 / T(24) + theta2 * theta2 / T(720);
  } else {
    const T theta = sqrt(theta2);
    a = sin(theta) / theta;
    b = (T(1) - cos(theta)) / theta2;
  }
  return Matrix3<T>::Identity() + a * W + b * (W * W);
}

// Rotation by `angle` about the unit vector `axis` (the axis is normalised here).
template <typename T>
Matrix3<T> RotationAboutAxis(const Vector3<T>& axis, const T& angle) {
  return ExpSO3<T>(Vector3<T>(axis.normalized() * angle));
}

// Logarithm map: the rotation vector of R with angle in [0, pi]. Robust at the identity
// (Taylor branch) and near pi (axis from the symmetric part, sign from the skew part).
template <typename T>
Vector3<T> LogSO3(const Matrix3<T>& R) {
  using std::atan2;
  using std::sqrt;
  const Vector3<T> v = Vee(R);  // = sin(theta) * axis
  T c = (R.trace() - T(1)) * T(0.5);
  if (c > T(1)) c = T(1);
  if (c < T(-1)) c = T(-1);
  const T s2 = v.squaredNorm();
  if (c > T(rotation_internal::kNearPiCosine)) {
    if (s2 < T(rotation_internal::kSmallAngleSquared)) {
      // theta / sin(theta) = 1 + s^2/6 + 3 s^4/40 + O(s^6), in terms of s = sin(theta).
      return v * (T(1) + s2 / T(6) + T(3) * s2 * s2 / T(40));
    }
    const T s = sqrt(s2);
    const T theta = atan2(s, c);
    return v * (theta / s);
  }
  // Near pi: (R + R^T)/2 = c I + (1 - c) a a^T. Take the column with the largest diagonal
  // entry of a a^T for the best-conditioned estimate of the axis.
  const Matrix3<T> S = (R + R.transpose()) * T(0.5);
  const T one_minus_c = T(1) - c;
  int k = 0;
  if (S(1, 1) > S(k, k)) k = 1;
  if (S(2, 2) > S(k, k)) k = 2;
  Vector3<T> axis = (S.col(k) - c * Vector3<T>::Unit(k)) / one_minus_c;  // = a_k * a
  axis /= sqrt(axis.squaredNorm());
  // sin(theta) >= 0 on [0, pi], so the axis points along the skew part.
  if (axis.dot(v) < T(0)) axis = -axis;
  const T s = axis.dot(v);  // sin(theta), >= 0
  const T theta = atan2(s, c);
  return axis * theta;
}

namespace rotation_internal {

// Coefficients shared by the SO(3) Jacobians: b = (1 - cos t)/t^2, d = (t - sin t)/t^3 and
// e = 1/t^2 - (1 + cos t)/(2 t sin t) (the last one for the inverses).
template <typename T>
void JacobianCoefficients(const T& theta2, T* b, T* d, T* e) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  if (theta2 < T(kSmallAngleSquared)) {
    *b = T(0.5) - theta2 / T(24) + theta2 * theta2 / T(720);
    *d = T(1) / T(6) - theta2 / T(120) + theta2 * theta2 / T(5040);
    *e = T(1) / T(12) + theta2 / T(720) + theta2 * theta2 / T(30240);
    return;
  }
  const T theta = sqrt(theta2);
  const T s = sin(theta);
  const T c = cos(theta);
  *b = (T(1) - c) / theta2;
  *d = (theta - s) / (theta2 * theta);
  *e = T(1) / theta2 - (T(1) + c) / (T(2) * theta * s);
}

}  // namespace rotation_internal

// Jr(w) = I - b W + d W^2: Exp(w + dw) ~= Exp(w) Exp(Jr(w) dw).
template <typename T>
Matrix3<T> RightJacobianSO3(const Vector3<T>& w) {
  T b, d, e;
  rotation_internal::JacobianCoefficients(w.squaredNorm(), &b, &d, &e);
  const Matrix3<T> W = Hat(w);
  return Matrix3<T>::Identity() - b * W + d * (W * W);
}

// Jl(w) = I + b W + d W^2: Exp(w + dw) ~= Exp(Jl(w) dw) Exp(w). Also the V matrix of
// ExpSE3 (t = Jl(phi) rho).
template <typename T>
Matrix3<T> LeftJacobianSO3(const Vector3<T>& w) {
  T b, d, e;
  rotation_internal::JacobianCoefficients(w.squaredNorm(), &b, &d, &e);
  const Matrix3<T> W = Hat(w);
  return Matrix3<T>::Identity() + b * W + d * (W * W);
}

// Jr^-1(w) = I + W/2 + e W^2. Singular at |w| = 2 pi (never reached by LogSO3 output).
template <typename T>
Matrix3<T> RightJacobianInverseSO3(const Vector3<T>& w) {
  T b, d, e;
  rotation_internal::JacobianCoefficients(w.squaredNorm(), &b, &d, &e);
  const Matrix3<T> W = Hat(w);
  return Matrix3<T>::Identity() + T(0.5) * W + e * (W * W);
}

// Jl^-1(w) = I - W/2 + e W^2.
template <typename T>
Matrix3<T> LeftJacobianInverseSO3(const Vector3<T>& w) {
  T b, d, e;
  rotation_internal::JacobianCoefficients(w.squaredNorm(), &b, &d, &e);
  const Matrix3<T> W = Hat(w);
  return Matrix3<T>::Identity() - T(0.5) * W + e * (W * W);
}

// Unit quaternion of the rotation vector w, without going through a matrix (so that the
// half-angle form keeps full precision and Jets stay smooth at the identity).
template <typename T>
Eigen::Quaternion<T> QuaternionExp(const Vector3<T>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = w.squaredNorm();
  T real, k;  // cos(t/2), sin(t/2)/t
  if (theta2 < T(rotation_internal::kSmallAngleSquared)) {
    real = T(1) - theta2 / T(8) + theta2 * theta2 / T(384);
    k = T(0.5) - theta2 / T(48) + theta2 * theta2 / T(3840);
  } else {
    const T theta = sqrt(theta2);
    real = cos(theta * T(0.5));
    k = sin(theta * T(0.5)) / theta;
  }
  return Eigen::Quaternion<T>(real, k * w(0), k * w(1), k * w(2));
}

// Rotation vector of a unit quaternion, angle in [0, pi] (q and -q give the same answer).
template <typename T>
Vector3<T> QuaternionLog(const Eigen::Quaternion<T>& q_in) {
  using std::atan2;
  using std::sqrt;
  Eigen::Quaternion<T> q = q_in;
  if (q.w() < T(0)) q.coeffs() = -q.coeffs();
  const Vector3<T> v = q.vec();
  const T n2 = v.squaredNorm();
  if (n2 < T(rotation_internal::kSmallAngleSquared)) {
    // 2 atan(n / w) / n = (2 / w) (1 - n^2 / (3 w^2) + n^4 / (5 w^4)).
    const T r2 = n2 / (q.w() * q.w());
    return v * (T(2) / q.w() * (T(1) - r2 / T(3) + r2 * r2 / T(5)));
  }
  const T n = sqrt(n2);
  return v * (T(2) * atan2(n, q.w()) / n);
}

// Spherical linear interpolation along the shortest arc: s = 0 gives a, s = 1 gives b.
// Written with QuaternionExp/Log so that it is smooth in s and in Jets.
template <typename T>
Eigen::Quaternion<T> QuaternionSlerp(const Eigen::Quaternion<T>& a, const Eigen::Quaternion<T>& b,
                                     const T& s) {
  const Vector3<T> w = QuaternionLog<T>(a.conjugate() * b);  // shortest arc: angle <= pi
  return a * QuaternionExp<T>(Vector3<T>(w * s));
}

// Options for AverageRotations.
struct RotationAverageOptions {
  // Gauss-Newton iterations of the Karcher (geodesic L2) mean started from the chordal mean.
  // 0 returns the chordal mean, which is the maximum-likelihood answer for isotropic
  // von Mises-Fisher noise and differs from the geodesic mean only at third order in the
  // spread; a few iterations are enough when the spread is large.
  int karcher_iterations = 0;
  // Stop the Karcher iterations once the update angle falls below this (rad).
  double karcher_tolerance = 1e-14;

  bool IsValid(std::string* error) const {
    if (karcher_iterations < 0) {
      if (error) *error = "karcher_iterations must be >= 0";
      return false;
    }
    if (!(karcher_tolerance > 0.0)) {
      if (error) *error = "karcher_tolerance must be > 0";
      return false;
    }
    return true;
  }
};

// Weighted mean rotation. The chordal mean is the eigenvector of M = sum w_i q_i q_i^T with
// the largest eigenvalue (Markley et al., "Averaging Quaternions", JGCD 2007): insensitive to
// the sign of each q_i. The thesis averages calibration rotations by Slerp (§5.2.2); this is
// the order-independent generalisation. Empty weights mean equal weights. Throws
// std::invalid_argument for an empty input, mismatched sizes or negative/zero total weight.
inline Eigen::Quaterniond AverageRotations(const std::vector<Eigen::Quaterniond>& rotations,
                                           const std::vector<double>& weights = {},
                                           const RotationAverageOptions& options = {}) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("AverageRotations: " + error);
  if (rotations.empty()) throw std::invalid_argument("AverageRotations: no rotations");
  if (!weights.empty() && weights.size() != rotations.size()) {
    throw std::invalid_argument("AverageRotations: " + std::to_string(weights.size()) + " weights for " +
                                std::to_string(rotations.size()) + " rotations");
  }
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  double total = 0.0;
  for (size_t i = 0; i < rotations.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (w < 0.0) throw std::invalid_argument("AverageRotations: negative weight");
    const Eigen::Vector4d q = rotations[i].normalized().coeffs();
    M += w * q * q.transpose();
    total += w;
  }
  if (!(total > 0.0)) throw std::invalid_argument("AverageRotations: total weight is zero");
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(M);
  Eigen::Vector4d best = solver.eigenvectors().col(3);          // eigenvalues ascend
  Eigen::Quaterniond mean(best(3), best(0), best(1), best(2));  // coeffs() order is x y z w
  mean.normalize();

  for (int it = 0; it < options.karcher_iterations; ++it) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < rotations.size(); ++i) {
      const double w = weights.empty() ? 1.0 : weights[i];
      step += w * QuaternionLog<double>(mean.conjugate() * rotations[i].normalized());
    }
    step /= total;
    mean = (mean * QuaternionExp<double>(step)).normalized();
    if (step.norm() < options.karcher_tolerance) break;
  }
  if (mean.w() < 0.0) mean.coeffs() = -mean.coeffs();
  return mean;
}

}  // namespace freedog

#endif  // FREEDOG_KINEMATICS_ROTATION_H_
