#include "datasets/sim/imu_model.h"

#include <cmath>

namespace freedog {

bool ImuOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "ImuOptions: " + what;
    return false;
  };
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0 || rate_hz > 1000.0)
    return fail("rate_hz must be in (0, 1000] (the physics runs at 1 kHz)");
  if (!nonneg(gyro_noise_density)) return fail("gyro_noise_density must be >= 0");
  if (!nonneg(gyro_bias_random_walk)) return fail("gyro_bias_random_walk must be >= 0");
  if (!nonneg(gyro_bias_sigma)) return fail("gyro_bias_sigma must be >= 0");
  if (!nonneg(accel_noise_density)) return fail("accel_noise_density must be >= 0");
  if (!nonneg(accel_bias_random_walk)) return fail("accel_bias_random_walk must be >= 0");
  if (!nonneg(accel_bias_sigma)) return fail("accel_bias_sigma must be >= 0");
  if (!nonneg(orientation_yaw_random_walk)) return fail("orientation_yaw_random_walk must be >= 0");
  if (!nonneg(orientation_tilt_sigma)) return fail("orientation_tilt_sigma must be >= 0");
  if (!std::isfinite(orientation_tilt_time_constant_s) || orientation_tilt_time_constant_s <= 0.0)
    return fail("orientation_tilt_time_constant_s must be > 0");
  return true;
}

ImuModel::ImuModel(const ImuOptions& options, uint64_t seed) : options_(options), rng_(seed, "imu") {
  for (int k = 0; k < 3; ++k) gyro_bias_[k] = rng_.Gaussian(options_.gyro_bias_sigma);
  for (int k = 0; k < 3; ++k) accel_bias_[k] = rng_.Gaussian(options_.accel_bias_sigma);
  // The tilt error starts in its stationary distribution, so its statistics do not depend
  // on how long the dataset is.
  for (int k = 0; k < 2; ++k) tilt_error_[k] = rng_.Gaussian(options_.orientation_tilt_sigma);
}

Eigen::Vector3d ImuModel::orientation_error() const {
  return Eigen::Vector3d(tilt_error_[0], tilt_error_[1], yaw_error_);
}

ImuSample ImuModel::Measure(int64_t t_ns, const Eigen::Vector3d& w_i, const Eigen::Vector3d& f_i,
                            const Eigen::Quaterniond& q_w_i) {
  const double dt = 1.0 / options_.rate_hz;
  if (!first_) {
    // Biases and orientation error advance by one period before this sample.
    const double sg = options_.gyro_bias_random_walk * std::sqrt(dt);
    const double sa = options_.accel_bias_random_walk * std::sqrt(dt);
    for (int k = 0; k < 3; ++k) gyro_bias_[k] += rng_.Gaussian(sg);
    for (int k = 0; k < 3; ++k) accel_bias_[k] += rng_.Gaussian(sa);
    yaw_error_ += rng_.Gaussian(options_.orientation_yaw_random_walk * std::sqrt(dt));
    // Exact discretisation of the Gauss-Markov process.
    const double phi = std::exp(-dt / options_.orientation_tilt_time_constant_s);
    const double s = options_.orientation_tilt_sigma * std::sqrt(1.0 - phi * phi);
    for (int k = 0; k < 2; ++k) tilt_error_[k] = phi * tilt_error_[k] + rng_.Gaussian(s);
  }
  first_ = false;

  // Discrete white-noise sigma of a density sampled at rate_hz: sigma_d = density sqrt(rate).
  const double sg = options_.gyro_noise_density * std::sqrt(options_.rate_hz);
  const double sa = options_.accel_noise_density * std::sqrt(options_.rate_hz);
  ImuSample sample;
  sample.t_ns = t_ns;
  for (int k = 0; k < 3; ++k) sample.gyro[k] = w_i[k] + gyro_bias_[k] + rng_.Gaussian(sg);
  for (int k = 0; k < 3; ++k) sample.accel[k] = f_i[k] + accel_bias_[k] + rng_.Gaussian(sa);
  if (options_.orientation) {
    // Yaw drifts about the world vertical; the tilt error is a small rotation in I.
    const Eigen::Quaterniond dq_yaw(Eigen::AngleAxisd(yaw_error_, Eigen::Vector3d::UnitZ()));
    const Eigen::Vector3d tilt(tilt_error_[0], tilt_error_[1], 0.0);
    const double angle = tilt.norm();
    Eigen::Quaterniond dq_tilt = Eigen::Quaterniond::Identity();
    if (angle > 0.0) dq_tilt = Eigen::Quaterniond(Eigen::AngleAxisd(angle, tilt / angle));
    Eigen::Quaterniond q = (dq_yaw * q_w_i * dq_tilt).normalized();
    if (q.w() < 0.0) q.coeffs() *= -1.0;  // one hemisphere, so the file reads smoothly
    sample.orientation = q;
  }
  return sample;
}

}  // namespace freedog
