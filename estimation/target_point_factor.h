// Reprojection residuals of known 3-D points on a rigid target seen in one image: a
// chessboard's inner corners, a coloured-band marker's or an AprilTag's four corners (§5.2.2,
// §5.4), with the camera's extrinsic T_b_c and latency td as unknowns. For each point p_t:
//
//   t      = t_stamp + td                        (the true image time, docs/architecture.md)
//   s      = (t - t_a) / (t_b - t_a)
//   T_w_b  = Interpolate(T_w_b(a), T_w_b(b), s)  (position linearly, rotation by slerp)
//   p_c    = T_b_c⁻¹ · T_w_b⁻¹ · T_w_r · T_r_t · p_t
//   r      = W (π(K, p_c) − z)                   (2 residuals per point, W = I/σ or Σ^-1/2)
//
// with a and b the two trajectory states bracketing t (any s is evaluated, so the bracket,
// chosen from the initial td, stays differentiable when td moves; a caller re-brackets when
// s leaves [0, 1] by much), T_w_r the target's rig in the world (a mocap object, or the
// target itself), T_r_t the point frame in the rig (the rig offset; the identity when the rig
// is the target), p_t the point in the point frame, K the intrinsics fx fy cx cy k1 k2 p1 p2
// k3 (vision/camera_model.h) and z the observed pixel. Interpolating the states inside the
// problem makes td continuous: its Jacobian is the trajectory's velocity seen through the
// camera, so td is resolved far below a frame period (§5.2.3 calibrated it to one frame).
//
// Any block may be held constant: the mocap-tracked rig (T_w_r), a known rig offset, the
// intrinsics outside a batch calibration, the states in a calibration that trusts mocap.
// One residual block per image (not per point) evaluates the interpolation and the pose
// chain once for all its points, a 50-fold saving on a chessboard; a robust loss on it then
// acts per image, which is where a detector's errors come (a board with its corners in the
// wrong order, a marker mistaken for another), rather than per point.
#ifndef FREEDOG_ESTIMATION_TARGET_POINT_FACTOR_H_
#define FREEDOG_ESTIMATION_TARGET_POINT_FACTOR_H_

#include <optional>
#include <vector>

#include <ceres/cost_function.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kinematics/rigid_transform.h"
#include "vision/camera_model.h"

namespace freedog {

// Parameter blocks, in this order.
enum TargetPointBlock {
  kTargetPointPoseA = 0,      // T_w_b at t_a [7] (state_blocks.h pose layout, PoseManifold)
  kTargetPointPoseB = 1,      // T_w_b at t_b [7]
  kTargetPointT_b_c = 2,      // the camera in the body [7] (same layout and manifold)
  kTargetPointTd = 3,         // td [1, s]
  kTargetPointT_w_r = 4,      // the rig in the world [7]
  kTargetPointT_r_t = 5,      // the point frame in the rig [7]
  kTargetPointIntrinsics = 6  // fx fy cx cy k1 k2 p1 p2 k3 [9]
};
inline constexpr int kTargetPointIntrinsicsSize = 9;

struct TargetPointsMeasurement {
  // W for a pixel's covariance Σ [px²] (symmetric positive definite): the transposed
  // Cholesky factor of Σ⁻¹.
  static Eigen::Matrix2d SqrtInformation(const Eigen::Matrix2d& covariance);

  double t_stamp_minus_t_a_s = 0.0;     // image stamp minus state a's time [s]
  double t_b_minus_t_a_s = 0.0;         // state b's time minus a's [s], > 0
  std::vector<Eigen::Vector3d> p_t;     // the points in the point frame [m]
  std::vector<Eigen::Vector2d> pixels;  // observed [px], one per point
  double sigma_px = 1.0;                // 1σ per image axis [px], > 0
  // Per point, a square root W of the pixel's information (WᵀW = Σ⁻¹ [1/px²]), the residual
  // then W (π − z): a corner covariance from the detector. Empty: I / sigma_px for all.
  std::vector<Eigen::Matrix2d> sqrt_information;
  // The body's motion inside the bracket beyond the interpolation between the two states, as
  // the IMU saw it (a trot sways the body at 2 Hz, which a chord between states 0.1 s apart
  // misses by millimetres and milliradians, and a td fitted through the chord is biased):
  //   T_w_b(s) = Interpolate(T_w_b(a), T_w_b(b), s) * C(s),
  //   C(s) = (q0 * Exp(w_rate (s - s0)), p0 + p_rate (s - s0)),
  // linearised about s0, the fraction the caller evaluated it at. Identity by default.
  double correction_s0 = 0.0;
  Eigen::Quaterniond correction_q0 = Eigen::Quaterniond::Identity();
  Eigen::Vector3d correction_p0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d correction_w_rate = Eigen::Vector3d::Zero();  // [rad per unit s]
  Eigen::Vector3d correction_p_rate = Eigen::Vector3d::Zero();  // [m per unit s]
};

// 2 N residuals (point k: rows 2k, 2k+1) over the seven blocks above (autodiff). Evaluation
// fails (returns false) when a point is at or behind the camera, so that Ceres rejects such a
// step. Throws std::invalid_argument for no points, mismatched sizes, a non-positive interval
// or σ, or a sqrt_information of the wrong length or with a non-finite entry.
ceres::CostFunction* MakeTargetPointsFactor(const TargetPointsMeasurement& measurement);

// The same residuals for the online estimator, where the intrinsics and the rig offset are
// held (calibrated beforehand) and need no derivatives: over [pose_a, pose_b, T_b_c, td,
// T_w_m], or, for a marker whose pose T_w_m is known exactly, over [pose_a, pose_b, T_b_c,
// td] with T_w_m fixed. The Jacobians are analytic (the camera's share of the window's
// Jacobian time is a third of what Jets over the blocks cost, bench_estimator) and returned
// in the ambient form that PoseManifold's PlusJacobian maps to the right tangents: the pose
// blocks must carry PoseManifold (the window's do), since the Jacobian along a quaternion's
// norm is not the true one.
ceres::CostFunction* MakeMarkerPointsFactor(const TargetPointsMeasurement& measurement,
                                            const PinholeRadtand& camera,
                                            const std::optional<Rigid3d>& T_w_m = std::nullopt);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_TARGET_POINT_FACTOR_H_
