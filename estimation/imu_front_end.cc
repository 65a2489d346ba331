#include "estimation/imu_front_end.h"

#include "kinematics/gravity.h"
#include "kinematics/rotation.h"

#include <algorithm>
#include <string>

namespace freedog {
namespace {

bool FiniteImu(const ImuSample& s) { return s.gyro.allFinite() && s.accel.allFinite(); }

std::string Seconds(int64_t t_ns) { return EstimatorHealth::Seconds(t_ns); }

}  // namespace

void ImuFrontEnd::Reset(const Eigen::Quaterniond& q_b_i, const AttitudeNoiseOptions& attitude,
                        EstimatorHealth* health) {
  q_b_i_ = q_b_i;
  attitude_ = attitude;
  estimator_health_ = health;
  health_ = Health();
  last_imu_.reset();
  recent_.clear();
  preint_.reset();
  preint_end_ns_ = 0;
  gap_in_interval_ = false;
  imu_silent_ = false;
  latest_orientation_.reset();
  node_orientation_.reset();
}

void ImuFrontEnd::Rejected(const std::string& note) {
  ++estimator_health_->rejected;
  estimator_health_->Note(note);
}

void ImuFrontEnd::Add(const ImuSample& raw) {
  if (!options_.use_imu) return;
  if (!FiniteImu(raw)) {
    ++health_.non_finite;
    Rejected("IMU sample at " + Seconds(raw.t_ns) + " is not finite: ignored");
    return;
  }
  if (last_imu_ && raw.t_ns <= last_imu_->t_ns) {
    if (raw.t_ns == last_imu_->t_ns) {
      ++health_.duplicates;
      Rejected("IMU sample at " + Seconds(raw.t_ns) + " repeats the previous stamp: ignored");
    } else {
      ++health_.out_of_order;
      Rejected("IMU sample at " + Seconds(raw.t_ns) + " is older than the last one: ignored");
    }
    return;
  }
  if (options_.use_imu_orientation && raw.orientation && raw.orientation->coeffs().allFinite() &&
      raw.orientation->coeffs().norm() > 0.5) {
    // The unit reports R_w_i; R_w_b = R_w_i R_i_b.
    latest_orientation_ =
        TimedOrientation{raw.t_ns, (raw.orientation->normalized() * q_b_i_.conjugate()).normalized()};
  }
  ImuSample s;
  s.t_ns = raw.t_ns;
  s.gyro = q_b_i_ * raw.gyro;  // T_b_i is at the body origin on LittleDog: no lever arm
  s.accel = q_b_i_ * raw.accel;
  if (last_imu_ && preint_) {
    const double dt = 1e-9 * static_cast<double>(s.t_ns - last_imu_->t_ns);
    if (dt > options_.max_imu_gap_s) {
      if (!imu_silent_) {
        ++health_.gaps;
        estimator_health_->Note("IMU gap of " + std::to_string(dt) + " s ending at " + Seconds(s.t_ns) +
                                ": bridged by a random-walk factor");
      }
      gap_in_interval_ = true;
    } else if (!gap_in_interval_) {
      // Only the part after the node stamp: the part before was held into the last interval.
      const int64_t from = std::max(last_imu_->t_ns, preint_end_ns_);
      if (s.t_ns > from) {
        const double dt = 1e-9 * static_cast<double>(s.t_ns - from);
        if (options_.imu_interval_mean) {
          preint_->Integrate(dt, s.gyro, s.accel);
        } else {
          preint_->Integrate(dt, 0.5 * (last_imu_->gyro + s.gyro), 0.5 * (last_imu_->accel + s.accel));
        }
      }
    }
    preint_end_ns_ = std::max(preint_end_ns_, s.t_ns);
  }
  last_imu_ = s;
  imu_silent_ = false;
  recent_.push_back(s);
  while (1e-9 * static_cast<double>(s.t_ns - recent_.front().t_ns) > kMotionHistoryS) recent_.pop_front();
}

std::optional<std::vector<Rigid3d>> ImuFrontEnd::MotionSince(const NodeState& a,
                                                             const std::vector<int64_t>& times) const {
  if (times.empty() || recent_.empty() || times.front() < a.t_ns) return std::nullopt;
  // Sample k holds over (t_{k-1}, t_k] (interval means) or [t_k, t_{k+1}) (point samples, held
  // forward): find the first sample whose span reaches past a.t_ns.
  size_t k = 0;
  if (options_.imu_interval_mean) {
    while (k < recent_.size() && recent_[k].t_ns <= a.t_ns) ++k;
    if (k == 0 || k == recent_.size()) return std::nullopt;  // a.t_ns not covered
  } else {
    while (k + 1 < recent_.size() && recent_[k + 1].t_ns <= a.t_ns) ++k;
    if (recent_[k].t_ns > a.t_ns) return std::nullopt;
  }
  const Eigen::Vector3d g = GravityW<double>();
  const Eigen::Matrix3d R_a = a.T_w_b.Rotation();
  Eigen::Matrix3d R = R_a;
  Eigen::Vector3d v = a.v_w_b, p = Eigen::Vector3d::Zero();
  int64_t t = a.t_ns;
  std::vector<Rigid3d> out;
  out.reserve(times.size());
  for (const int64_t target : times) {
    while (t < target) {
      // The span of sample k: where it ends, and the value it holds.
      const ImuSample& s = recent_[k];
      const int64_t span_end =
          options_.imu_interval_mean ? s.t_ns : (k + 1 < recent_.size() ? recent_[k + 1].t_ns : s.t_ns);
      if (options_.imu_interval_mean) {
        const int64_t span_start = k > 0 ? recent_[k - 1].t_ns : s.t_ns;
        if (1e-9 * static_cast<double>(s.t_ns - span_start) > options_.max_imu_gap_s) return std::nullopt;
      } else if (1e-9 * static_cast<double>(span_end - s.t_ns) > options_.max_imu_gap_s) {
        return std::nullopt;
      }
      const int64_t step_end = std::min(target, span_end);
      if (step_end <= t) return std::nullopt;  // beyond the newest sample
      const double dt = 1e-9 * static_cast<double>(step_end - t);
      // The specific force rotated at the step's midpoint (second order in w dt).
      const Eigen::Vector3d w_dt = (s.gyro - a.gyro_bias) * dt;
      const Eigen::Vector3d acc =
          R * ExpSO3<double>(Eigen::Vector3d(0.5 * w_dt)) * (s.accel - a.accel_bias) + g;
      p += v * dt + 0.5 * acc * dt * dt;
      v += acc * dt;
      R = R * ExpSO3<double>(w_dt);
      t = step_end;
      if (t == span_end && k + 1 < recent_.size()) ++k;
    }
    out.emplace_back(Eigen::Quaterniond(R_a.transpose() * R).normalized(), R_a.transpose() * p);
  }
  return out;
}

void ImuFrontEnd::StartInterval(const NodeState& node, const ImuNoiseOptions& noise) {
  preint_ = std::make_shared<ImuPreintegration>(node.gyro_bias, node.accel_bias, noise);
  preint_end_ns_ = node.t_ns;
  gap_in_interval_ = false;
}

void ImuFrontEnd::ExtendTo(int64_t t_ns) {
  if (!options_.use_imu) gap_in_interval_ = true;
  if (!preint_ || gap_in_interval_) return;
  if (!last_imu_ || 1e-9 * static_cast<double>(t_ns - last_imu_->t_ns) > options_.max_imu_gap_s) {
    // The IMU fell silent: the dropout shows at the node, before any later sample comes.
    if (!imu_silent_) {
      ++health_.gaps;
      estimator_health_->Note("no IMU sample for over " + std::to_string(options_.max_imu_gap_s) +
                              " s before " + Seconds(t_ns) + ": bridged by a random-walk factor");
    }
    imu_silent_ = true;
    gap_in_interval_ = true;
    return;
  }
  if (preint_end_ns_ < t_ns) {
    // Zero-order hold of the last sample up to the node stamp.
    preint_->Integrate(1e-9 * static_cast<double>(t_ns - preint_end_ns_), last_imu_->gyro, last_imu_->accel);
    preint_end_ns_ = t_ns;
  }
}

NodeState ImuFrontEnd::Propagate(const NodeState& node) const {
  NodeState n = node;
  if (preint_ && !gap_in_interval_ && preint_->num_samples() > 0) {
    Rigid3d T_w_b;
    Eigen::Vector3d v_w_b;
    preint_->Predict(n.T_w_b, n.v_w_b, n.gyro_bias, n.accel_bias, &T_w_b, &v_w_b);
    n.T_w_b = T_w_b;
    n.v_w_b = v_w_b;
  }
  return n;
}

NodeState ImuFrontEnd::PropagateToNewestSample(const NodeState& node) const {
  NodeState n = Propagate(node);
  n.t_ns = preint_ && !gap_in_interval_ ? preint_end_ns_ : node.t_ns;
  return n;
}

std::optional<Eigen::Vector3d> ImuFrontEnd::RecentGyro() const {
  if (!last_imu_ || imu_silent_ || gap_in_interval_) return std::nullopt;
  return last_imu_->gyro;
}

void ImuFrontEnd::AddRelativeAttitude(int64_t t_ns, int64_t previous_t_ns, SlidingWindowSmoother* smoother) {
  const std::optional<Eigen::Quaterniond> orientation = OrientationAt(t_ns);
  if (orientation && node_orientation_) {
    const double dt = 1e-9 * static_cast<double>(t_ns - previous_t_ns);
    smoother->AddFactorBetweenNewestPoses(MakeRelativeAttitudeFactor(
        node_orientation_->conjugate() * *orientation,
        attitude_.RelativeSqrtInformation(dt, node_orientation_->conjugate() * Eigen::Vector3d::UnitZ())));
  }
  node_orientation_ = orientation;
}

std::optional<Eigen::Quaterniond> ImuFrontEnd::OrientationAt(int64_t t_ns) const {
  if (!latest_orientation_ ||
      1e-9 * static_cast<double>(t_ns - latest_orientation_->t_ns) > options_.max_imu_gap_s)
    return std::nullopt;
  return latest_orientation_->q_w_b;
}

}  // namespace freedog
