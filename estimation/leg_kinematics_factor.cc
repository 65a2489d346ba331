#include "estimation/leg_kinematics_factor.h"

#include <cmath>

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "estimation/odometry/backlash_compensation.h"
#include "estimation/state_blocks.h"
#include "kinematics/leg_kinematics.h"

namespace freedog {
namespace {

struct LegKinematicsResidual {
  LegKinematicsResidual(const LegKinematicsMeasurement& m, const Eigen::Vector3d& d_roll_w)
      : p_b_f(m.p_b_f), sqrt_information(m.sqrt_information), d_roll(d_roll_w) {}

  template <typename T>
  bool operator()(const T* pose, const T* foothold, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p_w_b(pose);
    const Eigen::Map<const Eigen::Quaternion<T>> q_w_b(pose + 3);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p_w_f(foothold);
    const Eigen::Matrix<T, 3, 1> centre_w = p_w_f + d_roll.cast<T>();
    const Eigen::Matrix<T, 3, 1> predicted_b = q_w_b.conjugate() * (centre_w - p_w_b);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = sqrt_information.cast<T>() * (predicted_b - p_b_f.cast<T>());
    return true;
  }

  Eigen::Vector3d p_b_f;
  Eigen::Matrix3d sqrt_information;
  Eigen::Vector3d d_roll;
};

}  // namespace

bool LegNoiseOptions::IsValid(std::string* error) const {
  if (!(encoder_resolution_rad >= 0.0) || !(backlash_rad >= 0.0) || !(foot_sigma_m > 0.0) ||
      !(backlash_torque_nm >= 0.0) || !(measured_torque_nm >= 0.0) ||
      !(backlash_spread >= 0.0 && backlash_spread <= 1.0) ||
      !std::isfinite(encoder_resolution_rad + backlash_rad + foot_sigma_m + backlash_torque_nm)) {
    if (error)
      *error =
          "encoder_resolution_rad, backlash_rad, backlash_torque_nm must be >= 0, foot_sigma_m > 0, "
          "backlash_spread in [0, 1], all finite";
    return false;
  }
  return true;
}

BacklashModel LegNoiseOptions::Gears() const {
  BacklashModel model;
  model.backlash_rad = backlash_rad;
  model.spread = backlash_spread;
  model.resolution_rad = encoder_resolution_rad;
  model.torque_sigma_nm = torque_sigma_nm;
  return model;
}

LegNoiseOptions LegNoiseOptions::FromCalibration(const Calibration& calibration,
                                                 const LegNoiseOptions& defaults) {
  LegNoiseOptions options = defaults;
  ReadNoise(calibration, "encoder_resolution", &options.encoder_resolution_rad);
  ReadNoise(calibration, "encoder_backlash", &options.backlash_rad);
  return options;
}

LegKinematicsMeasurement MakeLegKinematicsMeasurement(const LegModel& leg, const Eigen::Vector3d& q_leg,
                                                      const LegNoiseOptions& noise,
                                                      const Eigen::Vector3d* ground_force_b,
                                                      const Eigen::Vector3d* tau_leg) {
  BacklashModel model = noise.Gears();
  if (!(tau_leg != nullptr && tau_leg->allFinite())) model.torque_sigma_nm = 0.0;
  Eigen::Vector3d q = q_leg;
  Eigen::Vector3d joint_variance = UncompensatedVariance(3, model);
  const bool measured = tau_leg != nullptr && tau_leg->allFinite();
  if (noise.backlash_compensation && (measured || ground_force_b)) {
    const Eigen::Vector3d tau =
        measured ? *tau_leg
                 : Eigen::Vector3d(-FootJacobian<double>(leg, q_leg).transpose() * *ground_force_b);
    const CompensatedJoints c =
        CompensateBacklash(q_leg, tau, model, measured ? noise.measured_torque_nm : noise.backlash_torque_nm);
    q = c.q;
    joint_variance = c.variance;
  }
  return MakeLegKinematicsMeasurementFromLink(leg, q, joint_variance, noise.foot_sigma_m);
}

LegKinematicsMeasurement MakeLegKinematicsMeasurementFromLink(const LegModel& leg,
                                                              const Eigen::Vector3d& q_link,
                                                              const Eigen::Vector3d& joint_variance,
                                                              double foot_sigma_m) {
  LegKinematicsMeasurement m;
  m.q_link = q_link;
  m.p_b_f = FootPosition<double>(leg, q_link);
  const Eigen::Matrix3d J = FootJacobian<double>(leg, q_link);
  m.covariance = J * joint_variance.asDiagonal() * J.transpose() +
                 foot_sigma_m * foot_sigma_m * Eigen::Matrix3d::Identity();
  // Sigma^-1 = U^T U with U = L^T from the Cholesky factor of Sigma^-1; r = U e then has
  // unit covariance.
  const Eigen::Matrix3d information = m.covariance.inverse();
  m.sqrt_information = Eigen::LLT<Eigen::Matrix3d>(information).matrixU();
  return m;
}

ceres::CostFunction* MakeLegKinematicsFactor(const LegKinematicsMeasurement& measurement,
                                             const Eigen::Vector3d& d_roll_w) {
  return new ceres::AutoDiffCostFunction<LegKinematicsResidual, 3, kPoseSize, kFootholdSize>(
      new LegKinematicsResidual(measurement, d_roll_w));
}

}  // namespace freedog
