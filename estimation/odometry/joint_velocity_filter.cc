#include "estimation/odometry/joint_velocity_filter.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace freedog {

bool JointVelocityFilterOptions::IsValid(std::string* error) const {
  if (method == Method::kLowPass && !(cutoff_hz > 0.0 && std::isfinite(cutoff_hz))) {
    if (error) *error = "cutoff_hz must be finite and > 0";
    return false;
  }
  if (method == Method::kSavitzkyGolay && window < 3) {
    if (error) *error = "window must be >= 3 samples";
    return false;
  }
  return true;
}

JointVelocityFilter::JointVelocityFilter(int num_joints, const JointVelocityFilterOptions& options)
    : num_joints_(num_joints), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("JointVelocityFilter: " + error);
  if (num_joints < 1) throw std::invalid_argument("JointVelocityFilter: num_joints must be >= 1");
  Reset();
}

void JointVelocityFilter::Reset() {
  samples_.clear();
  velocity_ = Eigen::VectorXd::Zero(num_joints_);
  low_pass_started_ = false;
}

bool JointVelocityFilter::Add(int64_t t_ns, const Eigen::VectorXd& q) {
  if (q.size() != num_joints_ || !q.allFinite()) return false;
  if (!samples_.empty() && t_ns <= samples_.back().t_ns) return false;
  samples_.push_back({t_ns, q});
  const size_t keep = options_.method == JointVelocityFilterOptions::Method::kSavitzkyGolay
                          ? static_cast<size_t>(options_.window)
                          : 2;
  while (samples_.size() > keep) samples_.pop_front();
  if (samples_.size() < 2) return true;

  const Sample& a = samples_[samples_.size() - 2];
  const Sample& b = samples_.back();
  const double dt = 1e-9 * static_cast<double>(b.t_ns - a.t_ns);
  const Eigen::VectorXd raw = (b.q - a.q) / dt;
  switch (options_.method) {
    case JointVelocityFilterOptions::Method::kRawDifference:
      velocity_ = raw;
      break;
    case JointVelocityFilterOptions::Method::kLowPass: {
      if (!low_pass_started_) {
        velocity_ = raw;
        low_pass_started_ = true;
      } else {
        const double tau = 1.0 / (2.0 * M_PI * options_.cutoff_hz);
        const double alpha = dt / (tau + dt);  // backward-Euler discretisation of the filter
        velocity_ += alpha * (raw - velocity_);
      }
      break;
    }
    case JointVelocityFilterOptions::Method::kSavitzkyGolay: {
      if (samples_.size() < 3) {
        velocity_ = raw;
        break;
      }
      // q(t) = c0 + c1 s + c2 s^2 with s = t - t_mid (s), t_mid the latest interval's midpoint;
      // the velocity there is c1. The 3x3 normal matrix is shared by all joints.
      Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
      Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(3, num_joints_);
      for (const Sample& s : samples_) {
        const double x = 1e-9 * static_cast<double>(s.t_ns - a.t_ns) - 0.5 * dt;
        const Eigen::Vector3d phi(1.0, x, x * x);
        M += phi * phi.transpose();
        rhs += phi * s.q.transpose();
      }
      const Eigen::MatrixXd c = M.ldlt().solve(rhs);
      velocity_ = c.row(1).transpose();
      break;
    }
  }
  return true;
}

bool EncoderStepFilterOptions::IsValid(std::string* error) const {
  if (!(step_threshold_rad >= 0.0) || !std::isfinite(step_threshold_rad)) {
    if (error) *error = "step_threshold_rad must be finite and >= 0";
    return false;
  }
  if (!(max_offset_rad >= step_threshold_rad) || !std::isfinite(max_offset_rad)) {
    if (error) *error = "max_offset_rad must be finite and >= step_threshold_rad";
    return false;
  }
  return true;
}

EncoderStepFilter::EncoderStepFilter(int num_joints, const EncoderStepFilterOptions& options)
    : num_joints_(num_joints), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("EncoderStepFilter: " + error);
  if (num_joints < 1) throw std::invalid_argument("EncoderStepFilter: num_joints must be >= 1");
  Reset(Eigen::VectorXd::Zero(num_joints));
}

bool EncoderStepFilter::Reset(const Eigen::VectorXd& q) {
  if (q.size() != num_joints_ || !q.allFinite()) return false;
  corrected_ = q;
  offset_ = Eigen::VectorXd::Zero(num_joints_);
  increment_ = Eigen::VectorXd::Zero(num_joints_);
  pending_ = Eigen::VectorXd::Zero(num_joints_);
  tracked_prev_.assign(num_joints_, false);
  steps_removed_ = 0;
  steps_restored_ = 0;
  return true;
}

bool EncoderStepFilter::Add(const Eigen::VectorXd& q, const std::vector<bool>& tracked) {
  if (q.size() != num_joints_ || !q.allFinite() || static_cast<int>(tracked.size()) != num_joints_)
    return false;
  const bool enabled = options_.step_threshold_rad > 0.0;
  for (int j = 0; j < num_joints_; ++j) {
    if (!enabled || !tracked[j]) {
      offset_[j] = 0.0;
      pending_[j] = 0.0;
      increment_[j] = q[j] - corrected_[j];
      corrected_[j] = q[j];
      continue;
    }
    double increment = q[j] - offset_[j] - corrected_[j];
    // Expected increment: the last one while the joint was tracked; at the first stance
    // interval the last one is a swing (landing) increment, and a stance joint's is small.
    const double expected = tracked_prev_[j] ? increment_[j] : 0.0;
    const double change = increment - expected;
    if (pending_[j] != 0.0) {
      // A flank switch leaves the rate as it was; a rate that stays changed was motion.
      if (std::abs(change) > options_.step_threshold_rad) {
        offset_[j] -= pending_[j];
        ++steps_restored_;
      }
      pending_[j] = 0.0;
    } else if (std::abs(change) > options_.step_threshold_rad &&
               std::abs(change) <= options_.max_offset_rad &&
               std::abs(offset_[j] + change) <= options_.max_offset_rad) {
      offset_[j] += change;
      pending_[j] = change;
      ++steps_removed_;
      increment = expected;
    }
    // The increment of this interval alone (a restored step is last interval's motion).
    increment_[j] = increment;
    corrected_[j] = q[j] - offset_[j];
  }
  tracked_prev_ = tracked;
  return true;
}

}  // namespace freedog
