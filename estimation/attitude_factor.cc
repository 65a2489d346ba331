#include "estimation/attitude_factor.h"

#include <algorithm>
#include <cmath>

#include <ceres/autodiff_cost_function.h>

#include "estimation/state_blocks.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

struct RelativeAttitudeResidual {
  template <typename T>
  bool operator()(const T* pose_i, const T* pose_j, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_i(pose_i + 3);
    const Eigen::Map<const Eigen::Quaternion<T>> q_j(pose_j + 3);
    const Eigen::Quaternion<T> e = q_ij.cast<T>().conjugate() * (q_i.conjugate() * q_j);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = L.cast<T>() * QuaternionLog<T>(e);
    return true;
  }
  Eigen::Quaterniond q_ij;
  Eigen::Matrix3d L;
};

}  // namespace

bool AttitudeNoiseOptions::IsValid(std::string* error) const {
  if (!(yaw_random_walk >= 0.0) || !(tilt_sigma >= 0.0) || !(tilt_time_constant_s > 0.0) ||
      !(min_sigma > 0.0) || !std::isfinite(yaw_random_walk + tilt_sigma + tilt_time_constant_s + min_sigma)) {
    if (error) *error = "attitude noise: random walk and tilt sigma >= 0, time constant and min_sigma > 0";
    return false;
  }
  return true;
}

AttitudeNoiseOptions AttitudeNoiseOptions::FromCalibration(const Calibration& calibration,
                                                           const AttitudeNoiseOptions& defaults) {
  AttitudeNoiseOptions o = defaults;
  ReadNoise(calibration, "imu_orientation_yaw_random_walk", &o.yaw_random_walk);
  ReadNoise(calibration, "imu_orientation_tilt_sigma", &o.tilt_sigma);
  return o;
}

Eigen::Matrix3d AttitudeNoiseOptions::RelativeSqrtInformation(double dt, const Eigen::Vector3d& z_b) const {
  const double s_yaw = std::max(min_sigma, yaw_random_walk * std::sqrt(std::max(dt, 0.0)));
  const double s_tilt = std::max(
      min_sigma, tilt_sigma * std::sqrt(2.0 * (1.0 - std::exp(-std::max(dt, 0.0) / tilt_time_constant_s))));
  const Eigen::Vector3d z = z_b.normalized();
  const Eigen::Matrix3d P = z * z.transpose();
  // Sigma^-1 = P / s_yaw^2 + (I - P) / s_tilt^2 and its square root share the eigenvectors.
  return P / s_yaw + (Eigen::Matrix3d::Identity() - P) / s_tilt;
}

ceres::CostFunction* MakeRelativeAttitudeFactor(const Eigen::Quaterniond& q_ij,
                                                const Eigen::Matrix3d& sqrt_information) {
  auto* r = new RelativeAttitudeResidual{q_ij.normalized(), sqrt_information};
  return new ceres::AutoDiffCostFunction<RelativeAttitudeResidual, 3, kPoseSize, kPoseSize>(r);
}

}  // namespace freedog
