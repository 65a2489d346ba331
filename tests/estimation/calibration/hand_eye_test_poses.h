// Random poses for the hand-eye tests, drawn as OpenCV's hand-eye test draws them
// (modules/calib3d/test/test_calibration_hand_eye.cpp, reimplemented here): a rotation of
// angle uniform in [min, max] about an axis, each translation component uniform in
// [min, max] in magnitude with a random sign. Unlike OpenCV's, the axis is a uniformly
// distributed unit vector (OpenCV scales its angle by an unnormalised axis with components in
// [−1, 1], so its angles reach √3 times the nominal range).
#ifndef FREEDOG_TESTS_ESTIMATION_CALIBRATION_HAND_EYE_TEST_POSES_H_
#define FREEDOG_TESTS_ESTIMATION_CALIBRATION_HAND_EYE_TEST_POSES_H_

#include <random>

#include "kinematics/rigid_transform.h"
#include "kinematics/rotation.h"

namespace freedog {

inline Eigen::Vector3d RandomAxis(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d a;
  do {
    a = Eigen::Vector3d(n(rng), n(rng), n(rng));
  } while (a.norm() < 1e-6);
  return a.normalized();
}

inline Rigid3d RandomPose(std::mt19937_64& rng, double min_angle, double max_angle, double min_t,
                          double max_t) {
  std::uniform_real_distribution<double> angle(min_angle, max_angle), t(min_t, max_t), sign(-1.0, 1.0);
  const Eigen::Vector3d axis = RandomAxis(rng);
  const double theta = angle(rng);
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) p(i) = t(rng) * (sign(rng) < 0 ? -1.0 : 1.0);
  return Rigid3d(QuaternionExp<double>(Eigen::Vector3d(axis * theta)), p);
}

// T with Gaussian noise: rotation Exp(n_r) R (n_r ~ N(0, σ_r² I)), translation t + n_t.
inline Rigid3d Perturb(std::mt19937_64& rng, const Rigid3d& T, double sigma_r, double sigma_t) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d w(n(rng) * sigma_r, n(rng) * sigma_r, n(rng) * sigma_r);
  const Eigen::Vector3d d(n(rng) * sigma_t, n(rng) * sigma_t, n(rng) * sigma_t);
  return Rigid3d((QuaternionExp<double>(w) * T.q).normalized(), T.t + d);
}

// Rotation angle between two transforms [rad] and translation distance [m].
inline double RotationError(const Rigid3d& a, const Rigid3d& b) {
  return QuaternionLog<double>(a.q.conjugate() * b.q).norm();
}
inline double TranslationError(const Rigid3d& a, const Rigid3d& b) { return (a.t - b.t).norm(); }

}  // namespace freedog

#endif  // FREEDOG_TESTS_ESTIMATION_CALIBRATION_HAND_EYE_TEST_POSES_H_
