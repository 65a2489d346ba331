// Leg-velocity residual: a stance foot at rest in W ties the body's velocity to the leg's
// joint rates and the gyro (the derivative of leg_kinematics_factor.h's constraint,
// the "kinematic velocity" measurement of legged VIO, e.g. Bloesch et al. 2012; Hartley et
// al. 2020). With the foot centre p_b_f = FK(q) in B, the foot's velocity in W is
//
//   R_w_b ( (w_b x p_b_f) + J(q) dq ) + v_w_b = 0,   w_b = w_meas - b_g,
//
// so the residual over [pose (7), speed_bias (9)] is
//
//   r = L^T ( R_w_b^T v_w_b + (w_meas - b_g) x p_b_f + J(q) dq ),
//
// with L L^T = Sigma^-1 and
//
//   Sigma = J Sigma_dq J^T + [p_b_f]x Sigma_w [p_b_f]x^T + sigma_v^2 I,
//
// Sigma_dq the joint-rate noise of an encoder difference over dt (2 s^2 / 12 / dt^2 for a
// quantisation step s), Sigma_w the gyro's white noise at its sample rate, and sigma_v the
// foot-centre speed the rigid model ignores (rolling and creep of the sphere, §4.2).
// Where the position factor pins the body to the foothold, this one measures the velocity
// at each node directly: it keeps the velocity observed through an IMU gap and speeds the
// bias estimate's convergence.
#ifndef FREEDOG_ESTIMATION_LEG_VELOCITY_FACTOR_H_
#define FREEDOG_ESTIMATION_LEG_VELOCITY_FACTOR_H_

#include <string>

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "kinematics/robot_model.h"

namespace freedog {

struct LegVelocityNoiseOptions {
  // Foot-centre speed in stance the rigid model does not explain [m/s], per axis: the sphere
  // rolling and creeping. In the simulator a stance foot centre moves at 4 mm/s median,
  // 13 mm/s p90 and 34 mm/s p99 on the crawl (12 / 33 / 121 mm/s on the trot); with 1 and
  // 2 cm/s the fused trot degraded to 5.1 and 4.3 cm, with 4 cm/s to 3.0 cm.
  double foot_speed_sigma_mps = 0.04;
  // Gyro white-noise density [rad/s/sqrt(Hz)] and the sample rate it is seen at [Hz]
  // (calibration.yaml gyro_noise_density; the rate of the IMU stream).
  double gyro_noise_density = 1.7e-3;
  double gyro_rate_hz = 100.0;
  // Encoder quantisation step [rad] (calibration.yaml encoder_resolution).
  double encoder_resolution_rad = 1e-4;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("foot_speed_sigma_mps", foot_speed_sigma_mps,
            "speed of a stance foot the model does not explain [m/s]");
    v.Field("gyro_noise_density", gyro_noise_density, "[rad/s/sqrt(Hz)] (calibration.yaml wins)");
    v.Field("gyro_rate_hz", gyro_rate_hz, "IMU rate [Hz]");
    v.Field("encoder_resolution_rad", encoder_resolution_rad, "[rad] (calibration.yaml wins)");
  }

  bool IsValid(std::string* error) const;
};

struct LegVelocityMeasurement {
  Eigen::Vector3d p_b_f = Eigen::Vector3d::Zero();  // FK(q), foot centre in B
  Eigen::Vector3d v_f_b = Eigen::Vector3d::Zero();  // J(q) dq, foot velocity in B from the joints
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // measured rate in B (bias not removed)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d sqrt_information = Eigen::Matrix3d::Identity();  // L^T
};

// The measurement of leg `leg` at joint angles q_leg moving at dq_leg [rad/s] (a difference
// over dt_s seconds), with the gyro reading `gyro` (B).
LegVelocityMeasurement MakeLegVelocityMeasurement(const LegModel& leg, const Eigen::Vector3d& q_leg,
                                                  const Eigen::Vector3d& dq_leg, double dt_s,
                                                  const Eigen::Vector3d& gyro,
                                                  const LegVelocityNoiseOptions& noise);

// A new cost function over [pose (7), speed_bias (9)] with 3 residuals (state_blocks.h).
ceres::CostFunction* MakeLegVelocityFactor(const LegVelocityMeasurement& measurement);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_LEG_VELOCITY_FACTOR_H_
