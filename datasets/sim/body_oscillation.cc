#include "datasets/sim/body_oscillation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace freedog {

bool BodyOscillationOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "BodyOscillationOptions: " + what;
    return false;
  };
  if (!std::isfinite(duration_s) || duration_s < 0.0) return fail("duration_s must be >= 0");
  if (!std::isfinite(settle_s) || settle_s < 0.0) return fail("settle_s must be >= 0");
  if (!std::isfinite(ramp_s) || ramp_s < 0.0 || 2.0 * ramp_s > duration_s + 1e-12)
    return fail("ramp_s must be in [0, duration_s / 2]");
  // The legs reach a few centimetres around the nominal stance; beyond these the IK fails.
  if (!amplitude_m.allFinite() || (amplitude_m.array().abs() > 0.04).any())
    return fail("translation amplitudes must be within 0.04 m");
  if (!amplitude_rad.allFinite() || (amplitude_rad.array().abs() > 0.3).any())
    return fail("rotation amplitudes must be within 0.3 rad");
  if (!period_s.allFinite() || (period_s.array() < 0.2).any() || !angular_period_s.allFinite() ||
      (angular_period_s.array() < 0.2).any())
    return fail("periods must be >= 0.2 s (the servos cannot follow faster motion)");
  if (!std::isfinite(foot_depth_m) || foot_depth_m < 0.08 || foot_depth_m > 0.17)
    return fail("foot_depth_m must be in [0.08, 0.17]");
  if (!rest_offset_m.allFinite() || rest_offset_m.norm() > 0.03)
    return fail("rest_offset_m must be within 0.03 m");
  return true;
}

BodyOscillation::BodyOscillation(const RobotModel& robot, const BodyOscillationOptions& options)
    : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  body_height_ = options_.foot_depth_m + robot.leg(0).foot_radius;
  for (const Eigen::Vector3d& p : robot.NominalStanceFeet(options_.foot_depth_m)) {
    feet_w_.emplace_back(p.x(), p.y(), p.z() + body_height_);
  }
}

double BodyOscillation::duration_s() const { return 2.0 * options_.settle_s + options_.duration_s; }

Eigen::Vector3d BodyOscillation::initial_body_position() const {
  return Eigen::Vector3d(options_.rest_offset_m.x(), options_.rest_offset_m.y(), body_height_);
}

MotionPlan BodyOscillation::PlanAt(double t_s) const {
  MotionPlan plan;
  plan.p_w_f = feet_w_;
  plan.p_w_b = initial_body_position();
  const double t = std::clamp(t_s - options_.settle_s, 0.0, options_.duration_s);
  // Smooth envelope: 0 -> 1 over the first ramp, 1 -> 0 over the last.
  double envelope = 1.0;
  if (options_.ramp_s > 0.0) {
    const double rise = std::min(1.0, t / options_.ramp_s);
    const double fall = std::min(1.0, (options_.duration_s - t) / options_.ramp_s);
    const double r = std::min(rise, fall);
    envelope = r * r * (3.0 - 2.0 * r);
  }
  Eigen::Vector3d offset, angles;
  for (int k = 0; k < 3; ++k) {
    offset[k] = envelope * options_.amplitude_m[k] * std::sin(2.0 * M_PI * t / options_.period_s[k]);
    angles[k] =
        envelope * options_.amplitude_rad[k] * std::sin(2.0 * M_PI * t / options_.angular_period_s[k]);
  }
  plan.p_w_b += offset;
  plan.q_w_b = Eigen::AngleAxisd(angles[2], Eigen::Vector3d::UnitZ()) *
               Eigen::AngleAxisd(angles[1], Eigen::Vector3d::UnitY()) *
               Eigen::AngleAxisd(angles[0], Eigen::Vector3d::UnitX());
  return plan;
}

}  // namespace freedog
