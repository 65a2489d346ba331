// Parameter blocks of the factor graph and the manifold of the pose block.
//
// Every node of the sliding window (and of the batch problem) owns two blocks:
//   pose        [7]: T_w_b as p_w_b (x, y, z) then q_w_b in Eigen's memory order (x, y, z, w)
//   speed_bias  [9]: v_w_b (W, m/s), gyro bias b_g (B, rad/s), accelerometer bias b_a (B, m/s^2)
// and each stance phase of a foot owns a foothold block p_w_f [3] (W, m): the foot-sphere
// centre, alive from touchdown to liftoff.
//
// The pose tangent is [dp (W); dphi (B)]: translation perturbed in the world, rotation on
// the right, q' = q * Exp(dphi) (Forster et al. 2017 use the same right perturbation, so
// the IMU factor's rotation Jacobians and the reported covariance share one convention).
// Covariances of a pose in this file are therefore ordered [position; rotation].
#ifndef FREEDOG_ESTIMATION_STATE_BLOCKS_H_
#define FREEDOG_ESTIMATION_STATE_BLOCKS_H_

#include <ceres/manifold.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kinematics/rigid_transform.h"

namespace freedog {

inline constexpr int kPoseSize = 7;
inline constexpr int kPoseTangentSize = 6;
inline constexpr int kSpeedBiasSize = 9;
inline constexpr int kFootholdSize = 3;

// SO(3) x R^3 with the perturbation above. Minus is the exact inverse of Plus.
class PoseManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseSize; }
  int TangentSize() const override { return kPoseTangentSize; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// Views of a pose block.
inline Eigen::Map<const Eigen::Vector3d> PosePosition(const double* pose) {
  return Eigen::Map<const Eigen::Vector3d>(pose);
}
inline Eigen::Map<const Eigen::Quaterniond> PoseRotation(const double* pose) {
  return Eigen::Map<const Eigen::Quaterniond>(pose + 3);
}
// Writes T (rotation normalised) into a pose block.
void SetPoseBlock(const Rigid3d& T, double* pose);
Rigid3d PoseFromBlock(const double* pose);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_STATE_BLOCKS_H_
