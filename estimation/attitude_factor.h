// Relative-attitude factor from the IMU's onboard orientation estimate.
//
// The LittleDog IMU reports its own orientation (thesis §1.2: "fairly accurate", drifts
// slowly); odometry II leans on it (§4.2, "IMU orient"). Its error is a slow yaw random walk
// plus a bounded tilt error, so the rotation it reports between two nodes i and j,
// dQ = Q_i^-1 Q_j, is accurate where the gyro integral is not: the gyro's turn-on bias is
// already compensated by the unit's own filter. Between consecutive nodes:
//
//   r = L Log( dQ^-1 R_i^-1 R_j ),   Sigma = s_yaw^2 z z^T + s_tilt^2 (I - z z^T),
//   s_yaw^2 = sigma_yaw_rw^2 dt,   s_tilt^2 = 2 sigma_tilt^2 (1 - exp(-dt/tau)),
//
// with z the world vertical in B_i: the yaw random walk over dt about the vertical, and the
// change over dt of a first-order Gauss-Markov tilt error (stationary sigma_tilt,
// correlation time tau) about the horizontal axes.
#ifndef FREEDOG_ESTIMATION_ATTITUDE_FACTOR_H_
#define FREEDOG_ESTIMATION_ATTITUDE_FACTOR_H_

#include <string>

#include <ceres/cost_function.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datasets/calibration.h"

namespace freedog {

struct AttitudeNoiseOptions {
  // Yaw random walk of the onboard estimate [rad/sqrt(s)] (calibration key
  // imu_orientation_yaw_random_walk).
  double yaw_random_walk = 1e-3;
  // Stationary roll/pitch error [rad] (imu_orientation_tilt_sigma) and its correlation time [s].
  double tilt_sigma = 3e-3;
  double tilt_time_constant_s = 5.0;
  // Floor on the per-factor sigma [rad] so that a tiny dt cannot make the factor rigid.
  double min_sigma = 1e-4;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("yaw_random_walk", yaw_random_walk, "onboard yaw drift [rad/sqrt(s)]");
    v.Field("tilt_sigma", tilt_sigma, "onboard roll/pitch error [rad]");
    v.Field("tilt_time_constant_s", tilt_time_constant_s, "roll/pitch error correlation time [s]");
    v.Field("min_sigma", min_sigma, "floor of the relative-attitude sigma [rad]");
  }

  bool IsValid(std::string* error) const;
  static AttitudeNoiseOptions FromCalibration(const Calibration& calibration,
                                              const AttitudeNoiseOptions& defaults);
  // L (L^T L = Sigma^-1) of the relative rotation over dt seconds, for the world vertical
  // z_b (unit, in B_i). Each sigma is floored at min_sigma.
  Eigen::Matrix3d RelativeSqrtInformation(double dt, const Eigen::Vector3d& z_b) const;
};

// Over [pose_i (7), pose_j (7)], 3 residuals. q_ij = Q_i^-1 Q_j (body frame).
ceres::CostFunction* MakeRelativeAttitudeFactor(const Eigen::Quaterniond& q_ij,
                                                const Eigen::Matrix3d& sqrt_information);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ATTITUDE_FACTOR_H_
