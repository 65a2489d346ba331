#include "datasets/sim/joint_encoder_model.h"

#include <cmath>
#include <stdexcept>

namespace freedog {

bool JointEncoderOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "JointEncoderOptions: " + what;
    return false;
  };
  if (!std::isfinite(backlash_rad) || backlash_rad < 0.0) return fail("backlash_rad must be >= 0");
  if (!std::isfinite(backlash_spread) || backlash_spread < 0.0 || backlash_spread > 1.0)
    return fail("backlash_spread must be in [0, 1]");
  if (!std::isfinite(backlash_switch_torque_nm) || backlash_switch_torque_nm < 0.0)
    return fail("backlash_switch_torque_nm must be >= 0");
  if (!std::isfinite(torque_sigma_nm) || torque_sigma_nm < 0.0) return fail("torque_sigma_nm must be >= 0");
  if (!std::isfinite(resolution_rad) || resolution_rad < 0.0) return fail("resolution_rad must be >= 0");
  if (!std::isfinite(missed_count_rate_hz) || missed_count_rate_hz < 0.0)
    return fail("missed_count_rate_hz must be >= 0");
  if (missed_count_max < 1) return fail("missed_count_max must be >= 1");
  if (missed_count_rate_hz > 0.0 && resolution_rad == 0.0)
    return fail("missed counts need resolution_rad > 0 (a count has no size otherwise)");
  return true;
}

JointEncoderModel::JointEncoderModel(const JointEncoderOptions& options, int num_joints, uint64_t seed)
    : options_(options),
      rng_(seed, "joint_encoders"),
      torque_rng_(seed, "joint_torques"),
      backlash_rad_(num_joints),
      side_(Eigen::VectorXd::Zero(num_joints)),
      missed_offset_rad_(Eigen::VectorXd::Zero(num_joints)),
      zero_offset_rad_(Eigen::VectorXd::Zero(num_joints)) {
  for (int j = 0; j < num_joints; ++j) {
    const double spread = options_.backlash_spread;
    backlash_rad_[j] = options_.backlash_rad * rng_.Uniform(1.0 - spread, 1.0 + spread);
  }
}

void JointEncoderModel::SetJointErrors(const Eigen::VectorXd& backlash_rad,
                                       const Eigen::VectorXd& zero_offset_rad) {
  if (backlash_rad.size() != backlash_rad_.size() || zero_offset_rad.size() != backlash_rad_.size())
    throw std::invalid_argument("JointEncoderModel::SetJointErrors: one value per joint expected");
  if (!backlash_rad.allFinite() || (backlash_rad.array() < 0.0).any() || !zero_offset_rad.allFinite())
    throw std::invalid_argument("JointEncoderModel::SetJointErrors: widths must be finite and >= 0");
  backlash_rad_ = backlash_rad;
  zero_offset_rad_ = zero_offset_rad;
}

Eigen::VectorXd JointEncoderModel::MeasureTorque(const Eigen::VectorXd& tau) {
  Eigen::VectorXd out(tau.size());
  for (Eigen::Index j = 0; j < tau.size(); ++j)
    out[j] = tau[j] + torque_rng_.Gaussian(options_.torque_sigma_nm);
  return out;
}

Eigen::VectorXd JointEncoderModel::backlash_offset_rad() const {
  return 0.5 * side_.cwiseProduct(backlash_rad_);
}

Eigen::VectorXd JointEncoderModel::Measure(const Eigen::VectorXd& q_link, const Eigen::VectorXd& tau,
                                           double dt_s) {
  const int n = static_cast<int>(backlash_rad_.size());
  const double p_event = options_.missed_count_rate_hz * dt_s;
  Eigen::VectorXd reading(n);
  for (int j = 0; j < n; ++j) {
    // Positive torque from the motor means the motor leads the link in the + direction.
    if (tau[j] > options_.backlash_switch_torque_nm) side_[j] = 1.0;
    if (tau[j] < -options_.backlash_switch_torque_nm) side_[j] = -1.0;
    if (p_event > 0.0 && rng_.Bernoulli(p_event)) {
      const int counts =
          1 + static_cast<int>(rng_.Uniform(0.0, static_cast<double>(options_.missed_count_max)));
      const double sign = rng_.Bernoulli(0.5) ? 1.0 : -1.0;
      missed_offset_rad_[j] += sign * counts * options_.resolution_rad;
    }
    double q_motor = q_link[j] + 0.5 * side_[j] * backlash_rad_[j] + missed_offset_rad_[j];
    if (options_.resolution_rad > 0.0) {
      q_motor = std::round(q_motor / options_.resolution_rad) * options_.resolution_rad;
    }
    reading[j] = q_motor + zero_offset_rad_[j] + 0.0;  // + 0.0 turns a -0 from rounding into 0
  }
  return reading;
}

}  // namespace freedog
