#include "estimation/target_point_factor.h"

#include <stdexcept>

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Geometry>

#include "estimation/state_blocks.h"
#include "kinematics/rigid_transform.h"
#include "vision/camera_model.h"

namespace freedog {
namespace {

template <typename T>
Rigid3<T> PoseOf(const T* block) {
  return Rigid3<T>(Eigen::Map<const Eigen::Quaternion<T>>(block + 3),
                   Eigen::Map<const Eigen::Matrix<T, 3, 1>>(block));
}

// The residuals of m's points seen from T_w_c = T_w_b(s) C(s) T_b_c, for the target frame
// T_w_t, through `camera`; false for a point at or behind the camera.
template <typename T>
bool Residuals(const TargetPointsMeasurement& m, bool corrected, const T* pose_a, const T* pose_b,
               const Rigid3<T>& T_b_c, const T* td, const Rigid3<T>& T_w_t, const PinholeRadtan<T>& camera,
               T* residual) {
  const T s = (T(m.t_stamp_minus_t_a_s) + td[0]) / T(m.t_b_minus_t_a_s);
  Rigid3<T> T_w_b = Interpolate<T>(PoseOf(pose_a), PoseOf(pose_b), s);
  if (corrected) {
    const T ds = s - T(m.correction_s0);
    const Eigen::Matrix<T, 3, 1> w = m.correction_w_rate.cast<T>() * ds;
    const Rigid3<T> C(m.correction_q0.cast<T>() * Eigen::Quaternion<T>(ExpSO3<T>(w)),
                      m.correction_p0.cast<T>() + m.correction_p_rate.cast<T>() * ds);
    T_w_b = T_w_b * C;
  }
  // The point frame in the camera, composed once for all points.
  const Rigid3<T> T_c_t = (T_w_b * T_b_c).Inverse() * T_w_t;
  const T inv_sigma = T(1.0 / m.sigma_px);
  for (size_t k = 0; k < m.p_t.size(); ++k) {
    const Eigen::Matrix<T, 3, 1> p_c = T_c_t * m.p_t[k].cast<T>();
    if (!(p_c.z() > T(kMinProjectionDepth))) return false;
    const Eigen::Matrix<T, 2, 1> pixel = Project<T>(camera, p_c);
    residual[2 * k] = (pixel.x() - T(m.pixels[k].x())) * inv_sigma;
    residual[2 * k + 1] = (pixel.y() - T(m.pixels[k].y())) * inv_sigma;
  }
  return true;
}

struct TargetPointsResidual {
  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, const T* T_b_c_block, const T* td, const T* T_w_r_block,
                  const T* T_r_t_block, const T* intrinsics, T* residual) const {
    return Residuals<T>(m, corrected, pose_a, pose_b, PoseOf(T_b_c_block), td,
                        PoseOf(T_w_r_block) * PoseOf(T_r_t_block), PinholeRadtan<T>::FromArray(intrinsics),
                        residual);
  }
  TargetPointsMeasurement m;
  bool corrected = false;
};

// The online variants: intrinsics and rig offset fixed, the rig a block or fixed too.
struct MarkerResidual {
  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, const T* T_b_c_block, const T* td, const T* T_w_m_block,
                  T* residual) const {
    return Residuals<T>(m, corrected, pose_a, pose_b, PoseOf(T_b_c_block), td, PoseOf(T_w_m_block),
                        camera.cast<T>(), residual);
  }
  TargetPointsMeasurement m;
  bool corrected = false;
  PinholeRadtand camera;
};

struct FixedMarkerResidual {
  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, const T* T_b_c_block, const T* td, T* residual) const {
    const Rigid3<T> T_w_m(T_w_m_fixed.q.cast<T>(), T_w_m_fixed.t.cast<T>());
    return Residuals<T>(m, corrected, pose_a, pose_b, PoseOf(T_b_c_block), td, T_w_m, camera.cast<T>(),
                        residual);
  }
  TargetPointsMeasurement m;
  bool corrected = false;
  PinholeRadtand camera;
  Rigid3d T_w_m_fixed;
};

bool HasCorrection(const TargetPointsMeasurement& m) {
  return !m.correction_q0.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs(), 0.0) ||
         !m.correction_p0.isZero(0.0) || !m.correction_w_rate.isZero(0.0) || !m.correction_p_rate.isZero(0.0);
}

}  // namespace

void CheckMeasurement(const TargetPointsMeasurement& measurement) {
  if (measurement.p_t.empty() || measurement.p_t.size() != measurement.pixels.size())
    throw std::invalid_argument("MakeTargetPointsFactor: need one pixel per point, at least one point");
  if (!(measurement.t_b_minus_t_a_s > 0.0) || !(measurement.sigma_px > 0.0))
    throw std::invalid_argument("MakeTargetPointsFactor: t_b - t_a and sigma_px must be > 0");
}

ceres::CostFunction* MakeMarkerPointsFactor(const TargetPointsMeasurement& measurement,
                                            const PinholeRadtand& camera,
                                            const std::optional<Rigid3d>& T_w_m) {
  CheckMeasurement(measurement);
  const int residuals = 2 * static_cast<int>(measurement.p_t.size());
  if (T_w_m) {
    return new ceres::AutoDiffCostFunction<FixedMarkerResidual, ceres::DYNAMIC, kPoseSize, kPoseSize,
                                           kPoseSize, 1>(
        new FixedMarkerResidual{measurement, HasCorrection(measurement), camera, *T_w_m}, residuals);
  }
  return new ceres::AutoDiffCostFunction<MarkerResidual, ceres::DYNAMIC, kPoseSize, kPoseSize, kPoseSize, 1,
                                         kPoseSize>(
      new MarkerResidual{measurement, HasCorrection(measurement), camera}, residuals);
}

ceres::CostFunction* MakeTargetPointsFactor(const TargetPointsMeasurement& measurement) {
  CheckMeasurement(measurement);
  return new ceres::AutoDiffCostFunction<TargetPointsResidual, ceres::DYNAMIC, kPoseSize, kPoseSize,
                                         kPoseSize, 1, kPoseSize, kPoseSize, kTargetPointIntrinsicsSize>(
      new TargetPointsResidual{measurement, HasCorrection(measurement)},
      2 * static_cast<int>(measurement.p_t.size()));
}

}  // namespace freedog
