#include "datasets/sim/heading_controller.h"

#include <algorithm>
#include <cmath>

namespace freedog {

bool HeadingControllerOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "HeadingControllerOptions: " + what;
    return false;
  };
  if (!std::isfinite(lookahead_m) || lookahead_m <= 0.0) return fail("lookahead_m must be > 0");
  if (!std::isfinite(yaw_gain) || yaw_gain < 0.0) return fail("yaw_gain must be >= 0");
  if (!std::isfinite(integral_gain) || integral_gain < 0.0) return fail("integral_gain must be >= 0");
  if (!std::isfinite(max_turn_rate_rad_s) || max_turn_rate_rad_s < 0.0)
    return fail("max_turn_rate_rad_s must be >= 0");
  if (!std::isfinite(latency_s) || latency_s < 0.0 || latency_s > 1.0)
    return fail("latency_s must be in [0, 1]");
  return true;
}

HeadingController::HeadingController(const HeadingControllerOptions& options) : options_(options) {}

void HeadingController::AddMocap(const MocapSample& sample) {
  if (sample.object == kMocapBodyObject) pending_.push_back(sample);
}

double HeadingController::TurnRate(int64_t t_ns) {
  const int64_t latency_ns = std::llround(options_.latency_s * 1e9);
  while (!pending_.empty() && pending_.front().t_ns + latency_ns <= t_ns) {
    p_w_b_ = pending_.front().p;
    q_w_b_ = pending_.front().q;
    has_pose_ = true;
    pending_.pop_front();
  }
  const double dt = last_t_ns_ >= 0 ? (t_ns - last_t_ns_) * 1e-9 : 0.0;
  last_t_ns_ = t_ns;
  if (!has_pose_) return 0.0;
  const Eigen::Vector3d x_w = q_w_b_ * Eigen::Vector3d::UnitX();
  const double yaw = std::atan2(x_w.y(), x_w.x());
  const double yaw_ref = -std::atan(p_w_b_.y() / options_.lookahead_m);
  const double error = std::remainder(yaw_ref - yaw, 2.0 * M_PI);
  const double limit = options_.max_turn_rate_rad_s;
  const double unclamped = options_.yaw_gain * error + options_.integral_gain * (integral_ + error * dt);
  // Anti-windup: integrate only while the output is inside its limits.
  if (std::abs(unclamped) < limit) integral_ += error * dt;
  return std::clamp(options_.yaw_gain * error + options_.integral_gain * integral_, -limit, limit);
}

}  // namespace freedog
