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

struct TargetPointsResidual {
  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, const T* T_b_c_block, const T* td, const T* T_w_r_block,
                  const T* T_r_t_block, const T* intrinsics, T* residual) const {
    const T s = (T(m.t_stamp_minus_t_a_s) + td[0]) / T(m.t_b_minus_t_a_s);
    const Rigid3<T> T_w_b = Interpolate<T>(PoseOf(pose_a), PoseOf(pose_b), s);
    // The point frame in the camera, composed once for all points.
    const Rigid3<T> T_c_t =
        (T_w_b * PoseOf(T_b_c_block)).Inverse() * (PoseOf(T_w_r_block) * PoseOf(T_r_t_block));
    const PinholeRadtan<T> camera = PinholeRadtan<T>::FromArray(intrinsics);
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
  TargetPointsMeasurement m;
};

}  // namespace

ceres::CostFunction* MakeTargetPointsFactor(const TargetPointsMeasurement& measurement) {
  if (measurement.p_t.empty() || measurement.p_t.size() != measurement.pixels.size())
    throw std::invalid_argument("MakeTargetPointsFactor: need one pixel per point, at least one point");
  if (!(measurement.t_b_minus_t_a_s > 0.0) || !(measurement.sigma_px > 0.0))
    throw std::invalid_argument("MakeTargetPointsFactor: t_b - t_a and sigma_px must be > 0");
  return new ceres::AutoDiffCostFunction<TargetPointsResidual, ceres::DYNAMIC, kPoseSize, kPoseSize,
                                         kPoseSize, 1, kPoseSize, kPoseSize, kTargetPointIntrinsicsSize>(
      new TargetPointsResidual{measurement}, 2 * static_cast<int>(measurement.p_t.size()));
}

}  // namespace freedog
