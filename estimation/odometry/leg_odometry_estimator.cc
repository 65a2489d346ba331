#include "estimation/odometry/leg_odometry_estimator.h"

#include "estimation/odometry/contact_cues.h"

#include <cmath>
#include <stdexcept>

namespace freedog {
namespace {

bool FiniteQuaternion(const Eigen::Quaterniond& q) {
  return q.coeffs().allFinite() && q.coeffs().norm() > 0.5;
}

}  // namespace

bool LegOdometryEstimatorOptions::IsValid(std::string* error) const {
  if (!contact.IsValid(error)) return false;
  if (!(max_force_age_s >= 0.0) || !(max_orientation_age_s >= 0.0)) {
    if (error) *error = "max_force_age_s and max_orientation_age_s must be >= 0";
    return false;
  }
  return true;
}

LegOdometryEstimator::LegOdometryEstimator(ModelFactory make_model,
                                           const LegOdometryEstimatorOptions& options)
    : make_model_(std::move(make_model)), options_(options), contact_detector_(options.contact) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("LegOdometryEstimatorOptions: " + error);
}

void LegOdometryEstimator::Initialize(const EstimatorSetup& setup) {
  if (!setup.robot) throw std::invalid_argument("LegOdometryEstimator: no robot model");
  robot_ = setup.robot;
  model_ = make_model_(*robot_);
  RequireRobotOrder(*robot_, setup.joint_names, setup.foot_names);
  if (setup.calibration.T_b_i) {
    q_i_b_ = setup.calibration.T_b_i->rotation.normalized().conjugate();
  } else {
    q_i_b_ = robot_->T_b_i().q.conjugate();
  }
  initial_pose_ = setup.initial_pose;
  backlash_ = BacklashModel();
  ReadNoise(setup.calibration, "encoder_backlash", &backlash_.backlash_rad);
  ReadNoise(setup.calibration, "encoder_resolution", &backlash_.resolution_rad);
  ReadNoise(setup.calibration, "joint_torque_sigma", &backlash_.torque_sigma_nm);
  contact_detector_.Reset();
  pairing_ = JointForcePairing(options_.use_foot_force);
  latest_imu_.reset();
  latest_mocap_.reset();
  imu_alignment_.reset();
  q_prev_cue_.reset();
  initialized_ = false;
  trajectory_.clear();
  contacts_.clear();
  health_ = EstimatorHealth();
}

void LegOdometryEstimator::Degraded(const std::string& note) {
  ++health_.degraded;
  health_.Note(note);
}

void LegOdometryEstimator::Add(const Measurement& measurement) {
  ++health_.measurements;
  if (const auto* imu = std::get_if<const ImuSample*>(&measurement)) {
    if ((*imu)->orientation && FiniteQuaternion(*(*imu)->orientation)) {
      latest_imu_ = TimedQuaternion{(*imu)->t_ns, (*imu)->orientation->normalized()};
    }
  } else if (const auto* mocap = std::get_if<const MocapSample*>(&measurement)) {
    if ((*mocap)->object == kMocapBodyObject && FiniteQuaternion((*mocap)->q)) {
      latest_mocap_ = TimedQuaternion{(*mocap)->t_ns, (*mocap)->q.normalized()};
    }
  } else if (const auto* feet = std::get_if<const FootForceSample*>(&measurement)) {
    if (std::optional<JointSample> tick = pairing_.AddForce(**feet)) ProcessTick(*tick);
  } else if (const auto* joints = std::get_if<const JointSample*>(&measurement)) {
    const JointForcePairing::Verdict verdict =
        pairing_.AddJoints(**joints, [this](const JointSample& tick) { ProcessTick(tick); });
    if (verdict != JointForcePairing::Verdict::kAccepted) {
      ++health_.rejected;
      health_.Note("joint sample at " + std::to_string((*joints)->t_ns) +
                   " ns is not after the previous one: ignored");
    }
  }
}

void LegOdometryEstimator::Finish() {
  if (std::optional<JointSample> tick = pairing_.Flush()) ProcessTick(*tick);
}

std::optional<Eigen::Quaterniond> LegOdometryEstimator::OrientationAt(int64_t t_ns) const {
  const int64_t max_age_ns = static_cast<int64_t>(options_.max_orientation_age_s * 1e9);
  using O = LegOdometryEstimatorOptions::Orientation;
  if (options_.orientation == O::kImu && latest_imu_ && imu_alignment_ &&
      t_ns - latest_imu_->t_ns <= max_age_ns) {
    return (*imu_alignment_ * latest_imu_->q * q_i_b_).normalized();
  }
  if (options_.orientation == O::kMocap && latest_mocap_ && t_ns - latest_mocap_->t_ns <= max_age_ns) {
    return latest_mocap_->q;
  }
  return std::nullopt;
}

void LegOdometryEstimator::ProcessTick(const JointSample& joints) {
  if (!robot_ || !model_) throw std::logic_error("LegOdometryEstimator: Add before Initialize");
  Eigen::VectorXd q = RobotJoints(*robot_, joints);
  if (options_.compensate_backlash && joints.tau.size() == q.size()) {
    q = CompensateBacklash(q, joints.tau, backlash_, options_.backlash_torque_nm).q;
  }

  if (!initialized_) {
    // The robot starts standing on all four feet at the known pose (§4.4's trials start
    // from rest).
    if (joints.t_ns < initial_pose_.t_ns) return;  // before the known start
    FootFlags all_down;
    all_down.fill(true);
    const Rigid3d T_w_b0(initial_pose_.q.normalized(), initial_pose_.p);
    const LegOdometryStatus status = model_->Initialize(joints.t_ns, T_w_b0, q, all_down);
    if (status != LegOdometryStatus::kOk) {
      Degraded(std::string("initialisation failed: ") + LegOdometryStatusName(status) + ": " +
               model_->state().message);
      return;
    }
    if (latest_imu_) {
      // The onboard estimate has its own yaw reference: align it once to the known start.
      imu_alignment_ = (T_w_b0.q * (latest_imu_->q * q_i_b_).conjugate()).normalized();
    }
    contact_detector_.SetContact(all_down);
    initialized_ = true;
    q_prev_ = q;
    T_w_b_prev_ = T_w_b0;
    t_prev_ns_ = joints.t_ns;
    trajectory_.push_back({joints.t_ns, T_w_b0.t, T_w_b0.q});
    contacts_.push_back({joints.t_ns, std::vector<bool>(all_down.begin(), all_down.end())});
    return;
  }

  // Contact cues: kinematics from the last pose (the new one is what we are about to
  // compute), foot force when a fresh sample is there.
  const double dt = 1e-9 * static_cast<double>(joints.t_ns - t_prev_ns_);
  // Orientation for the kinematic cues: the IMU's when the dataset has one (its roll and
  // pitch are what matters and they do not drift), else the model's own estimate.
  Eigen::Quaterniond q_w_b_cue = T_w_b_prev_.q;
  if (latest_imu_ && imu_alignment_) q_w_b_cue = (*imu_alignment_ * latest_imu_->q * q_i_b_).normalized();
  if (!q_prev_cue_) q_prev_cue_ = q_w_b_cue;
  TickCueInput cues;
  cues.t_ns = joints.t_ns;
  cues.dt = dt;
  cues.q_prev = q_prev_;
  cues.q = q;
  cues.q_w_b_prev = *q_prev_cue_;
  cues.q_w_b = q_w_b_cue;
  cues.force = options_.use_foot_force ? pairing_.latest_force() : nullptr;
  cues.max_force_age_s = options_.max_force_age_s;
  const ContactEvidence evidence = TickContactEvidence(*robot_, contact_detector_.estimate(), cues);
  q_prev_cue_ = q_w_b_cue;
  const ContactEstimate& contact = contact_detector_.Update(evidence);

  LegOdometryInput input;
  input.t_ns = joints.t_ns;
  input.q = q;
  input.stance = contact.contact;
  if (const std::optional<Eigen::Quaterniond> R = OrientationAt(joints.t_ns)) {
    input.q_w_b = *R;
    input.has_orientation = true;
  }
  const LegOdometryStatus status = model_->Update(input);
  if (status != LegOdometryStatus::kOk) {
    Degraded(std::string(LegOdometryStatusName(status)) + " at t = " +
             std::to_string(1e-9 * static_cast<double>(joints.t_ns)) + " s: " + model_->state().message);
  }
  const LegOdometryState& state = model_->state();
  if (q.allFinite()) {
    q_prev_ = q;
    T_w_b_prev_ = state.T_w_b;
    t_prev_ns_ = joints.t_ns;
  }
  trajectory_.push_back({joints.t_ns, state.T_w_b.t, state.T_w_b.q});
  contacts_.push_back({joints.t_ns, std::vector<bool>(contact.contact.begin(), contact.contact.end())});
}

}  // namespace freedog
