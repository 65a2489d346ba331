#ifndef FREEDOG_DATASETS_SIM_IMU_MODEL_H_
#define FREEDOG_DATASETS_SIM_IMU_MODEL_H_

#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datasets/measurements.h"
#include "datasets/random_stream.h"

namespace freedog {

// The LittleDog IMU (thesis §1.2: orientation estimate, angular rate and linear
// acceleration, "fairly accurate", drifts slowly). Gyro and accelerometer follow the usual
// continuous-time model, discretised at the output rate:
//     w_meas = w_true + b_g + n_g,   n_g ~ N(0, sigma_g^2 rate),   db_g/dt = white(sigma_bg)
//     a_meas = f_true + b_a + n_a,   (same form; f is the specific force a - g in I)
// The densities below are the ones an estimator's IMU residual expects, so the dataset's
// calibration.yaml carries them under the same names.
// The onboard orientation estimate q_w_i is the true orientation perturbed by a yaw error
// that random-walks (nothing observes yaw) and a tilt error that stays bounded (gravity
// keeps correcting it): first-order Gauss-Markov with the given stationary sigma.
struct ImuOptions {
  // Output rate [Hz]; the robot's state stream runs at 100 Hz (docs/littledog.md).
  double rate_hz = 100.0;
  // Gyro white-noise density [rad/s/sqrt(Hz)] (0.1 deg/s/sqrt(Hz), a MEMS unit of the time).
  double gyro_noise_density = 1.7e-3;
  // Gyro bias random walk [rad/s^2/sqrt(Hz)].
  double gyro_bias_random_walk = 2e-5;
  // Standard deviation of the initial gyro bias per axis [rad/s].
  double gyro_bias_sigma = 5e-3;
  // Accelerometer white-noise density [m/s^2/sqrt(Hz)].
  double accel_noise_density = 2e-3;
  // Accelerometer bias random walk [m/s^3/sqrt(Hz)].
  double accel_bias_random_walk = 1e-4;
  // Standard deviation of the initial accelerometer bias per axis [m/s^2].
  double accel_bias_sigma = 0.05;
  // Write the onboard orientation estimate (imu.csv qw qx qy qz columns).
  bool orientation = true;
  // Yaw drift of the onboard estimate, random walk density [rad/sqrt(s)]: 1e-3 gives
  // about 0.4 degree after the 55 s walk_straight trial.
  double orientation_yaw_random_walk = 1e-3;
  // Stationary standard deviation of the roll/pitch error of the onboard estimate [rad].
  double orientation_tilt_sigma = 3e-3;
  // Correlation time of the roll/pitch error [s].
  double orientation_tilt_time_constant_s = 5.0;

  bool IsValid(std::string* error) const;
};

class ImuModel {
 public:
  ImuModel(const ImuOptions& options, uint64_t seed);

  // One sample at t_ns from the true angular rate w_i [rad/s] and specific force f_i
  // [m/s^2], both in I, and the true orientation q_w_i. Advances the biases and the
  // orientation error by one output period (1 / rate_hz).
  ImuSample Measure(int64_t t_ns, const Eigen::Vector3d& w_i, const Eigen::Vector3d& f_i,
                    const Eigen::Quaterniond& q_w_i);

  // The biases that were added to the sample last returned (truth/).
  const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }
  const Eigen::Vector3d& accel_bias() const { return accel_bias_; }
  // Current orientation error (roll, pitch, yaw) [rad]: the estimate is
  // q_est = Rz(yaw) * q_true * Exp((roll, pitch, 0)), yaw about the world vertical.
  Eigen::Vector3d orientation_error() const;

 private:
  ImuOptions options_;
  RandomStream rng_;
  Eigen::Vector3d gyro_bias_;
  Eigen::Vector3d accel_bias_;
  double yaw_error_ = 0.0;
  Eigen::Vector2d tilt_error_ = Eigen::Vector2d::Zero();
  bool first_ = true;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_IMU_MODEL_H_
