#include "estimation/odometry/slip_detection.h"

#include <cmath>
#include <stdexcept>

#include "kinematics/foot_contact.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/rotation.h"

namespace freedog {

bool SlipDetectorOptions::IsValid(std::string* error) const {
  if (!(max_contact_speed_mps > 0.0) || !std::isfinite(max_contact_speed_mps)) {
    if (error) *error = "max_contact_speed_mps must be finite and > 0";
    return false;
  }
  if (!(max_tilt_rate_radps > 0.0) || !std::isfinite(max_tilt_rate_radps)) {
    if (error) *error = "max_tilt_rate_radps must be finite and > 0";
    return false;
  }
  if (min_consecutive_ticks < 1) {
    if (error) *error = "min_consecutive_ticks must be >= 1";
    return false;
  }
  if (!(ground_normal_w.allFinite() && ground_normal_w.norm() > 1e-9)) {
    if (error) *error = "ground_normal_w must be a finite non-zero vector";
    return false;
  }
  return true;
}

SlipDetector::SlipDetector(const RobotModel& robot, const SlipDetectorOptions& options)
    : robot_(robot), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("SlipDetector: " + error);
  if (robot_.num_legs() != kOdometryLegs)
    throw std::invalid_argument("SlipDetector: the robot must have 4 legs");
  n_w_ = options_.ground_normal_w.normalized();
}

void SlipDetector::Reset() {
  has_previous_ = false;
  slip_count_.fill(0);
  tilt_count_ = 0;
  flags_ = SlipFlags();
}

const SlipFlags& SlipDetector::Update(int64_t t_ns, const Rigid3d& T_w_b_in, const Eigen::VectorXd& q,
                                      const FootFlags& stance) {
  const bool good = q.size() == robot_.num_joints() && q.allFinite() && T_w_b_in.t.allFinite() &&
                    T_w_b_in.q.coeffs().allFinite() && T_w_b_in.q.norm() > 0.5 &&
                    (!has_previous_ || t_ns > t_prev_ns_);
  if (!good) {
    flags_.valid = false;
    return flags_;
  }
  Rigid3d T_w_b = T_w_b_in;
  T_w_b.Normalize();
  std::array<Rigid3d, kOdometryLegs> T_w_f;
  for (int i = 0; i < kOdometryLegs; ++i) {
    T_w_f[i] = T_w_b * FootPose<double>(robot_.leg(i), LegJoints<double>(robot_, i, q));
  }
  if (has_previous_) {
    const double dt = 1e-9 * static_cast<double>(t_ns - t_prev_ns_);
    for (int i = 0; i < kOdometryLegs; ++i) {
      double speed = 0.0;
      if (stance[i] && stance_prev_[i]) {
        const Eigen::Vector3d dphi =
            LogSO3<double>(Eigen::Matrix3d(T_w_f[i].Rotation() * T_w_f_prev_[i].Rotation().transpose()));
        const Eigen::Vector3d rolled =
            RollingCentreDisplacement<double>(dphi, n_w_, robot_.leg(i).foot_radius);
        speed = (T_w_f[i].t - T_w_f_prev_[i].t - rolled).norm() / dt;
      }
      flags_.contact_speed_mps[i] = speed;
      slip_count_[i] = speed > options_.max_contact_speed_mps ? slip_count_[i] + 1 : 0;
      flags_.slip[i] = slip_count_[i] >= options_.min_consecutive_ticks;
    }
    // Body rotation over the interval in W; its part perpendicular to n is roll/pitch.
    const Eigen::Vector3d dphi_w =
        T_w_b_prev_.q *
        LogSO3<double>(Eigen::Matrix3d((T_w_b_prev_.q.conjugate() * T_w_b.q).toRotationMatrix()));
    const Eigen::Vector3d tilt = dphi_w - n_w_ * n_w_.dot(dphi_w);
    flags_.tilt_rate_radps = tilt.norm() / dt;
    tilt_count_ = flags_.tilt_rate_radps > options_.max_tilt_rate_radps ? tilt_count_ + 1 : 0;
    flags_.tilt = tilt_count_ >= options_.min_consecutive_ticks;
    flags_.valid = true;
  }
  has_previous_ = true;
  t_prev_ns_ = t_ns;
  T_w_b_prev_ = T_w_b;
  T_w_f_prev_ = T_w_f;
  stance_prev_ = stance;
  return flags_;
}

}  // namespace freedog
