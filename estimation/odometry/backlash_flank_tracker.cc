#include "estimation/odometry/backlash_flank_tracker.h"

#include <algorithm>
#include <cmath>

namespace freedog {

BacklashFlankTracker::BacklashFlankTracker(int joints, const BacklashFlankTrackerOptions& options)
    : options_(options),
      flank_(Eigen::VectorXd::Zero(joints)),
      step_prev_(Eigen::VectorXd::Zero(joints)),
      candidate_(Eigen::VectorXd::Zero(joints)),
      motion_(Eigen::VectorXd::Zero(joints)),
      widths_(joints) {}

void BacklashFlankTracker::Update(const Eigen::VectorXd& q, const Eigen::VectorXd& tau,
                                  const std::vector<bool>& in_stance) {
  if (q.size() != flank_.size()) return;
  const double b = options_.gears.backlash_rad;
  const double smallest = (1.0 - options_.gears.spread) * b;  // the narrowest joint's width
  const bool torques = tau.size() == q.size();
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i])) continue;
    double step = 0.0, jerk = 0.0;
    if (q_prev_.size() == q.size() && std::isfinite(q_prev_[i])) {
      step = q[i] - q_prev_[i];
      jerk = step - step_prev_[i];
    }
    const double motion_before = step_prev_[i];
    step_prev_[i] = step;
    if (candidate_[i] != 0.0) {
      // A gear switch is a one-tick step: after it the reading moves on at the motion rate.
      if (std::abs(step - motion_[i]) < 0.25 * smallest) widths_[i].push_back(candidate_[i]);
      candidate_[i] = 0.0;
    }
    const double t = torques ? tau[i] : std::nan("");
    if (!std::isfinite(t)) continue;
    const double s = jerk > 0.0 ? 1.0 : -1.0;
    const bool switch_step = std::abs(jerk) > 0.5 * smallest && std::abs(jerk) < 2.5 * b && flank_[i] != s &&
                             s * t > -options_.confident_torque_nm;
    if (switch_step) {
      flank_[i] = s;
      step_prev_[i] = motion_before;  // the switch is not motion
      ++switches_;
      if (options_.learn_widths && static_cast<size_t>(i) < in_stance.size() && in_stance[i]) {
        candidate_[i] = std::abs(jerk);
        motion_[i] = motion_before;
      }
    } else if (std::abs(t) > options_.confident_torque_nm) {
      flank_[i] = t > 0.0 ? 1.0 : -1.0;
    }
  }
  q_prev_ = q;
}

bool BacklashFlankTracker::width_learned(int joint) const {
  return options_.learn_widths && static_cast<int>(widths_[joint].size()) >= options_.min_width_samples;
}

double BacklashFlankTracker::width(int joint) const {
  if (!width_learned(joint)) return options_.gears.backlash_rad;
  std::vector<double> v = widths_[joint];
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

void BacklashFlankTracker::Compensate(const Eigen::Vector3d& q_motor, int first, Eigen::Vector3d* q_link,
                                      Eigen::Vector3d* variance) const {
  const BacklashModel& gears = options_.gears;
  const double quantisation = gears.resolution_rad * gears.resolution_rad / 12.0;
  *q_link = q_motor;
  *variance = UncompensatedVariance(3, gears);  // uniform over the whole deadband
  for (int j = 0; j < 3; ++j) {
    const int i = first + j;
    if (i < 0 || i >= flank_.size() || flank_[i] == 0.0) continue;
    // The link sits half a width from the motor: uncertain by the learned width's sigma, or
    // by the joint-to-joint spread of the nominal one (uniform within +-spread b / 2).
    const double w = width(i);
    const double width_variance = width_learned(i) ? std::pow(options_.learned_width_sigma_rad, 2)
                                                   : std::pow(gears.spread * gears.backlash_rad, 2) / 12.0;
    (*q_link)[j] -= 0.5 * w * flank_[i];
    (*variance)[j] = quantisation + 0.25 * width_variance;
  }
}

}  // namespace freedog
