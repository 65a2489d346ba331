#include "estimation/imu_front_end.h"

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
