#include "estimation/leg_velocity_factor.h"

#include <cmath>

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "estimation/state_blocks.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

struct LegVelocityResidual {
  explicit LegVelocityResidual(const LegVelocityMeasurement& m) : m(m) {}

  template <typename T>
  bool operator()(const T* pose, const T* speed_bias, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_w_b(pose + 3);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> v_w_b(speed_bias);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> b_g(speed_bias + 3);
    const Eigen::Matrix<T, 3, 1> w_b = m.gyro.cast<T>() - b_g;
    const Eigen::Matrix<T, 3, 1> foot_velocity_b =
        q_w_b.conjugate() * v_w_b + w_b.cross(m.p_b_f.cast<T>()) + m.v_f_b.cast<T>();
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = m.sqrt_information.cast<T>() * foot_velocity_b;
    return true;
  }

  LegVelocityMeasurement m;
};

}  // namespace

bool LegVelocityNoiseOptions::IsValid(std::string* error) const {
  if (!(foot_speed_sigma_mps > 0.0) || !(gyro_noise_density >= 0.0) || !(gyro_rate_hz > 0.0) ||
      !(encoder_resolution_rad >= 0.0) ||
      !std::isfinite(foot_speed_sigma_mps + gyro_noise_density + gyro_rate_hz + encoder_resolution_rad)) {
    if (error) *error = "foot_speed_sigma_mps and gyro_rate_hz must be > 0, the densities >= 0, all finite";
    return false;
  }
  return true;
}

LegVelocityMeasurement MakeLegVelocityMeasurement(const LegModel& leg, const Eigen::Vector3d& q_leg,
                                                  const Eigen::Vector3d& dq_leg, double dt_s,
                                                  const Eigen::Vector3d& gyro,
                                                  const LegVelocityNoiseOptions& noise) {
  LegVelocityMeasurement m;
  m.p_b_f = FootPosition<double>(leg, q_leg);
  const Eigen::Matrix3d J = FootJacobian<double>(leg, q_leg);
  m.v_f_b = J * dq_leg;
  m.gyro = gyro;
  // A difference of two readings quantised to s: variance 2 s^2 / 12, over dt^2.
  const double s = noise.encoder_resolution_rad;
  const double rate_variance = dt_s > 0.0 ? 2.0 * s * s / 12.0 / (dt_s * dt_s) : 0.0;
  const double gyro_variance = noise.gyro_noise_density * noise.gyro_noise_density * noise.gyro_rate_hz;
  const Eigen::Matrix3d P = Hat<double>(m.p_b_f);
  m.covariance = rate_variance * J * J.transpose() + gyro_variance * P * P.transpose() +
                 noise.foot_speed_sigma_mps * noise.foot_speed_sigma_mps * Eigen::Matrix3d::Identity();
  m.sqrt_information = Eigen::LLT<Eigen::Matrix3d>(m.covariance.inverse()).matrixU();
  return m;
}

ceres::CostFunction* MakeLegVelocityFactor(const LegVelocityMeasurement& measurement) {
  return new ceres::AutoDiffCostFunction<LegVelocityResidual, 3, kPoseSize, kSpeedBiasSize>(
      new LegVelocityResidual(measurement));
}

}  // namespace freedog
