#include "estimation/fused_leg_imu_estimator.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "estimation/odometry/contact_cues.h"
#include "kinematics/foot_contact.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

// Appends to an output history, or keeps only the newest entry when the history is off.
template <typename T>
void Record(std::vector<T>* history, T entry, bool keep_history) {
  if (!keep_history) history->clear();
  history->push_back(std::move(entry));
}

bool FiniteImu(const ImuSample& s) { return s.gyro.allFinite() && s.accel.allFinite(); }

std::string Seconds(int64_t t_ns) {
  std::ostringstream out;
  out.precision(3);
  out << std::fixed << 1e-9 * static_cast<double>(t_ns) << " s";
  return out.str();
}

}  // namespace

bool FusedLegImuOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (!(node_period_s > 0.0)) return fail("node_period_s must be > 0");
  if (!window.IsValid(error) || !leg_noise.IsValid(error) || !contact.IsValid(error)) return false;
  if (!(initial_position_sigma_m > 0.0) || !(initial_rotation_sigma_rad > 0.0) ||
      !(initial_velocity_sigma_mps > 0.0) || !(initial_gyro_bias_sigma > 0.0) || !(initial_accel_bias_sigma > 0.0))
    return fail("initial sigmas must be > 0");
  if (!(max_imu_gap_s > 0.0) || !(max_joint_step_rad > 0.0) || !(slip_release_sigma > 0.0) ||
      !(max_force_age_s >= 0.0))
    return fail("max_imu_gap_s, max_joint_step_rad, slip_release_sigma must be > 0, max_force_age_s >= 0");
  if (covariance_every_nodes < 0) return fail("covariance_every_nodes must be >= 0");
  if (batch && !record_history) return fail("batch needs record_history (it re-solves every output tick)");
  if (!leg_velocity.IsValid(error)) return false;
  if (!(leg_velocity_max_step_rad > 0.0)) return fail("leg_velocity_max_step_rad must be > 0");
  return true;
}

FusedLegImuEstimator::FusedLegImuEstimator(const FusedLegImuOptions& options)
    : options_(options), contact_detector_(options.contact) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("FusedLegImuOptions: " + error);
}

void FusedLegImuEstimator::Initialize(const EstimatorSetup& setup) {
  if (!setup.robot) throw std::invalid_argument("FusedLegImuEstimator: no robot model");
  if (setup.robot->num_legs() != kOdometryLegs) throw std::invalid_argument("FusedLegImuEstimator: needs 4 legs");
  robot_ = setup.robot;
  joint_column_ = JointColumns(*robot_, setup.joint_names);
  foot_column_ = FootColumns(*robot_, setup.foot_names);
  q_b_i_ = setup.calibration.T_b_i ? setup.calibration.T_b_i->rotation.normalized() : robot_->T_b_i().q;
  leg_noise_ = LegNoiseOptions::FromCalibration(setup.calibration, options_.leg_noise);
  leg_velocity_noise_ = options_.leg_velocity;
  ReadNoise(setup.calibration, "gyro_noise_density", &leg_velocity_noise_.gyro_noise_density);
  ReadNoise(setup.calibration, "encoder_resolution", &leg_velocity_noise_.encoder_resolution_rad);
  attitude_ = AttitudeNoiseOptions::FromCalibration(setup.calibration, options_.attitude);
  SlidingWindowOptions window = options_.window;
  window.imu = ImuNoiseOptions::FromCalibration(setup.calibration);
  // A calibration may state an ideal IMU (zero noise or bias walk); the factors need a
  // finite weight, so such figures are floored (1e-9 is far below any real unit).
  for (double* v : {&window.imu.gyro_noise_density, &window.imu.accel_noise_density,
                    &window.imu.gyro_bias_random_walk, &window.imu.accel_bias_random_walk}) {
    if (std::isfinite(*v) && *v >= 0.0 && *v < 1e-9) *v = 1e-9;
  }
  window.keep_history = options_.batch;
  smoother_ = std::make_unique<SlidingWindowSmoother>(window);
  initial_pose_ = setup.initial_pose;

  contact_detector_.Reset();
  latest_orientation_.reset();
  node_orientation_.reset();
  last_imu_.reset();
  preint_.reset();
  gap_in_interval_ = false;
  imu_silent_ = false;
  pairing_ = JointForcePairing(options_.use_foot_force);
  q_prev_cue_.reset();
  foothold_.fill(-1);
  joint_offset_ = Eigen::VectorXd::Zero(robot_->num_joints());
  joint_leg_.assign(robot_->num_joints(), -1);
  for (int k = 0; k < kOdometryLegs; ++k) {
    for (int j = 0; j < 3; ++j) joint_leg_[robot_->leg(k).first_joint_index + j] = k;
  }
  jump_candidate_ = Eigen::VectorXd::Zero(robot_->num_joints());
  previous_step_ = Eigen::VectorXd::Zero(robot_->num_joints());
  trajectory_.clear();
  contacts_.clear();
  covariances_.clear();
  solve_times_s_.clear();
  health_ = EstimatorHealth();
  fused_health_ = FusedLegImuHealth();
}

void FusedLegImuEstimator::Note(const std::string& note) { health_.Note(note); }

Eigen::Vector3d FusedLegImuEstimator::LegAngles(const Eigen::VectorXd& q, int leg) const {
  return LegJoints<double>(*robot_, leg, q);
}

void FusedLegImuEstimator::Add(const Measurement& measurement) {
  if (!smoother_) throw std::logic_error("FusedLegImuEstimator: Add before Initialize");
  ++health_.measurements;
  if (const auto* imu = std::get_if<const ImuSample*>(&measurement)) {
    AddImu(**imu);
  } else if (const auto* feet = std::get_if<const FootForceSample*>(&measurement)) {
    if (std::optional<JointSample> tick = pairing_.AddForce(**feet)) ProcessTick(*tick);
  } else if (const auto* joints = std::get_if<const JointSample*>(&measurement)) {
    const JointForcePairing::Verdict verdict =
        pairing_.AddJoints(**joints, [this](const JointSample& tick) { ProcessTick(tick); });
    if (verdict != JointForcePairing::Verdict::kAccepted) {
      ++health_.rejected;
      ++fused_health_.joint_rejected;
      Note(std::string("joint sample at ") + Seconds((*joints)->t_ns) +
           (verdict == JointForcePairing::Verdict::kRepeatedStamp ? " repeats the previous stamp" : " is out of order") +
           ": ignored");
    }
  }
}

void FusedLegImuEstimator::AddImu(const ImuSample& raw) {
  if (!options_.use_imu) return;
  if (!FiniteImu(raw)) {
    ++health_.rejected;
    ++fused_health_.imu_non_finite;
    Note("IMU sample at " + Seconds(raw.t_ns) + " is not finite: ignored");
    return;
  }
  if (last_imu_ && raw.t_ns <= last_imu_->t_ns) {
    ++health_.rejected;
    if (raw.t_ns == last_imu_->t_ns) {
      ++fused_health_.imu_duplicates;
      Note("IMU sample at " + Seconds(raw.t_ns) + " repeats the previous stamp: ignored");
    } else {
      ++fused_health_.imu_out_of_order;
      Note("IMU sample at " + Seconds(raw.t_ns) + " is older than the last one: ignored");
    }
    return;
  }
  if (options_.use_imu_orientation && raw.orientation && raw.orientation->coeffs().allFinite() &&
      raw.orientation->coeffs().norm() > 0.5) {
    latest_orientation_ = TimedOrientation{raw.t_ns, (raw.orientation->normalized() * q_b_i_.conjugate()).normalized()};
  }
  ImuSample s;
  s.t_ns = raw.t_ns;
  s.gyro = q_b_i_ * raw.gyro;   // T_b_i is at the body origin on LittleDog: no lever arm
  s.accel = q_b_i_ * raw.accel;
  if (last_imu_ && preint_) {
    const double dt = 1e-9 * static_cast<double>(s.t_ns - last_imu_->t_ns);
    if (dt > options_.max_imu_gap_s) {
      if (!imu_silent_) {
        ++fused_health_.imu_gaps;
        Note("IMU gap of " + std::to_string(dt) + " s ending at " + Seconds(s.t_ns) +
             ": bridged by a random-walk factor");
      }
      gap_in_interval_ = true;
    } else if (!gap_in_interval_) {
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

void FusedLegImuEstimator::ExtendPreintegrationTo(int64_t t_ns) {
  if (!options_.use_imu) gap_in_interval_ = true;
  if (!preint_ || gap_in_interval_) return;
  if (!last_imu_ || 1e-9 * static_cast<double>(t_ns - last_imu_->t_ns) > options_.max_imu_gap_s) {
    // The IMU fell silent: the dropout shows at the node, before any later sample comes.
    if (!imu_silent_) {
      ++fused_health_.imu_gaps;
      Note("no IMU sample for over " + std::to_string(options_.max_imu_gap_s) + " s before " + Seconds(t_ns) +
           ": bridged by a random-walk factor");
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

void FusedLegImuEstimator::ResetPreintegration(int64_t t_ns) {
  const NodeState n = smoother_->newest();
  preint_ = std::make_shared<ImuPreintegration>(n.gyro_bias, n.accel_bias, smoother_->options().imu);
  preint_end_ns_ = t_ns;
  gap_in_interval_ = false;
}

NodeState FusedLegImuEstimator::Propagated() const {
  NodeState n = smoother_->newest();
  if (preint_ && !gap_in_interval_ && preint_->num_samples() > 0) {
    Rigid3d T;
    Eigen::Vector3d v;
    preint_->Predict(n.T_w_b, n.v_w_b, n.gyro_bias, n.accel_bias, &T, &v);
    n.T_w_b = T;
    n.v_w_b = v;
  }
  return n;
}

std::optional<Eigen::Quaterniond> FusedLegImuEstimator::OrientationAt(int64_t t_ns) const {
  if (!latest_orientation_ || 1e-9 * static_cast<double>(t_ns - latest_orientation_->t_ns) > options_.max_imu_gap_s)
    return std::nullopt;
  return latest_orientation_->q_w_b;
}

Eigen::Vector3d FusedLegImuEstimator::StanceLoad(const Eigen::Quaterniond& q_w_b, int stance_feet) const {
  // The static weight shared evenly between the stance feet. (Adding the body's measured
  // acceleration, m f from the accelerometer, was tried: it helps the crawl a little and
  // misleads the trot, whose diagonal pair shares the load unevenly.)
  const double share = robot_->total_mass() * 9.81 / std::max(1, stance_feet);
  return q_w_b.conjugate() * Eigen::Vector3d(0.0, 0.0, share);
}

void FusedLegImuEstimator::DetectEncoderJumps(int64_t t_ns, Eigen::VectorXd* q, FootFlags* usable) {
  // A missed-count jump is a step in one reading between two quiet ones: |step| above
  // max_joint_step_rad with the previous and the next step below half of it. Real motion is
  // smooth at 100 Hz (a trot's knee reaches 0.075 rad per tick at touchdown and liftoff, but
  // with the neighbouring steps as large), so it is confirmed one tick late; the leg sits out
  // the suspect tick.
  const double threshold = options_.max_joint_step_rad;
  for (int i = 0; i < q->size(); ++i) {
    if (!std::isfinite((*q)[i]) || !std::isfinite(q_prev_[i])) continue;
    const double step = (*q)[i] - q_prev_[i];
    const int leg = joint_leg_[i];
    if (jump_candidate_[i] != 0.0) {
      const double jump = jump_candidate_[i];
      jump_candidate_[i] = 0.0;
      if (std::abs(step) < 0.5 * threshold) {
        ++fused_health_.encoder_jumps;
        if (options_.correct_encoder_jumps) {
          // Missed counts persist (§4.1.2 2a): the step is the joint's new offset.
          joint_offset_[i] += jump;
          (*q)[i] -= jump;
          Note("encoder jump of " + std::to_string(jump) + " rad on " + robot_->joint_names()[i] + " at " +
               Seconds(t_ns) + ": subtracted from then on");
        } else {
          Note("encoder jump on " + robot_->joint_names()[i] + " at " + Seconds(t_ns) + ": foothold released");
          if (leg >= 0 && foothold_[leg] >= 0) smoother_->CloseFoothold(foothold_[leg]);
          if (leg >= 0) foothold_[leg] = -1;
        }
      }
    } else if (std::abs(step) > threshold && std::abs(previous_step_[i]) < 0.5 * threshold) {
      jump_candidate_[i] = step;
      if (leg >= 0) (*usable)[leg] = false;
    }
    previous_step_[i] = step;
  }
}

NodeState FusedLegImuEstimator::ImuRateState() const {
  if (!initialized()) throw std::logic_error("FusedLegImuEstimator::ImuRateState before the first node");
  NodeState n = Propagated();
  n.t_ns = preint_ && !gap_in_interval_ ? preint_end_ns_ : smoother_->newest().t_ns;
  return n;
}

void FusedLegImuEstimator::ObserveStanceLeg(int k, const Eigen::VectorXd& q, const Rigid3d& T_w_b,
                                            const Eigen::Vector3d& load) {
  const LegModel& leg = robot_->leg(k);
  const Eigen::Vector3d q_leg = LegAngles(q, k);
  const Eigen::Matrix3d R_w_f = (T_w_b.q * FootPose<double>(leg, q_leg).q).toRotationMatrix();
  const Eigen::Vector3d tau_leg = tau_.size() > 0 ? LegAngles(tau_, k) : Eigen::Vector3d::Constant(std::nan(""));
  const LegKinematicsMeasurement m =
      MakeLegKinematicsMeasurement(leg, q_leg, leg_noise_, &load, tau_leg.allFinite() ? &tau_leg : nullptr);
  if (foothold_[k] < 0 || !smoother_->IsFootholdOpen(foothold_[k])) {
    // Touchdown (or a released foothold): a new foothold where the legs put the foot.
    foothold_[k] = smoother_->AddFoothold(k, T_w_b * m.p_b_f);
    d_roll_[k].setZero();
  } else if (options_.rolling_correction) {
    // §4.2: a sphere rolling without slip moves its centre by dphi x (r n).
    const Eigen::Vector3d dphi = LogSO3<double>(Eigen::Matrix3d(R_w_f * R_w_f_prev_[k].transpose()));
    d_roll_[k] += RollingCentreDisplacement<double>(dphi, Eigen::Vector3d::UnitZ(), leg.foot_radius);
  }
  R_w_f_prev_[k] = R_w_f;
  smoother_->AddLegObservation(foothold_[k], m, d_roll_[k]);
}

void FusedLegImuEstimator::ObserveStanceLegVelocity(int k, const Eigen::VectorXd& q) {
  // The gyro sample must be recent (an IMU gap leaves the rate unknown) and the leg's joints
  // must have moved smoothly over the tick.
  if (!last_imu_ || imu_silent_ || gap_in_interval_ || !(joint_step_dt_s_ > 0.0) || joint_step_.size() != q.size())
    return;
  const Eigen::Vector3d step = LegAngles(joint_step_, k);
  if (!step.allFinite() || step.cwiseAbs().maxCoeff() > options_.leg_velocity_max_step_rad) return;
  const LegVelocityMeasurement m = MakeLegVelocityMeasurement(robot_->leg(k), LegAngles(q, k), step / joint_step_dt_s_,
                                                              joint_step_dt_s_, last_imu_->gyro, leg_velocity_noise_);
  smoother_->AddFactor(MakeLegVelocityFactor(m), smoother_->leg_loss(),
                       {smoother_->newest_pose_block(), smoother_->newest_speed_bias_block()});
}

void FusedLegImuEstimator::StartGraph(int64_t t_ns, const Eigen::VectorXd& q) {
  NodeState start;
  start.t_ns = t_ns;
  start.T_w_b = Rigid3d(initial_pose_.q.normalized(), initial_pose_.p);
  Matrix6d pose_info = Matrix6d::Zero();
  pose_info.diagonal() << Eigen::Vector3d::Constant(1.0 / options_.initial_position_sigma_m),
      Eigen::Vector3d::Constant(1.0 / options_.initial_rotation_sigma_rad);
  Matrix9d sb_info = Matrix9d::Zero();
  sb_info.diagonal() << Eigen::Vector3d::Constant(1.0 / options_.initial_velocity_sigma_mps),
      Eigen::Vector3d::Constant(1.0 / options_.initial_gyro_bias_sigma),
      Eigen::Vector3d::Constant(1.0 / options_.initial_accel_bias_sigma);
  smoother_->Initialize(start, pose_info, sb_info);

  // §4.4: the trials start standing on all four feet.
  FootFlags all_down;
  all_down.fill(true);
  contact_detector_.SetContact(all_down);
  const Eigen::Vector3d load = StanceLoad(start.T_w_b.q, kOdometryLegs);
  for (int k = 0; k < kOdometryLegs; ++k) ObserveStanceLeg(k, q, start.T_w_b, load);
  node_orientation_ = OrientationAt(t_ns);
  ResetPreintegration(t_ns);
  last_node_t_ns_ = t_ns;
  nodes_since_covariance_ = 0;
  q_prev_ = q;
  t_prev_ns_ = t_ns;
  q_last_ = q;
  stance_last_ = all_down;
  t_last_ns_ = t_ns;
  Record(&trajectory_, {t_ns, start.T_w_b.t, start.T_w_b.q}, options_.record_history);
  Record(&contacts_, {t_ns, std::vector<bool>(all_down.begin(), all_down.end())}, options_.record_history);
}

void FusedLegImuEstimator::ProcessTick(const JointSample& joints) {
  Eigen::VectorXd q = RobotJoints(joints, joint_column_);
  if (joint_offset_.size() == q.size()) q -= joint_offset_;
  tau_ = joints.tau.size() == joints.q.size() ? RobotTorques(joints, joint_column_) : Eigen::VectorXd();
  if (!initialized()) {
    if (joints.t_ns < initial_pose_.t_ns) return;  // before the known start
    if (!q.allFinite()) {
      ++health_.degraded;
      Note("joint sample at " + Seconds(joints.t_ns) + " is not finite: start postponed");
      return;
    }
    StartGraph(joints.t_ns, q);
    return;
  }

  // Per-leg usability: finite angles and no suspected encoder jump this tick.
  FootFlags usable;
  usable.fill(true);
  for (int k = 0; k < kOdometryLegs; ++k) {
    if (!LegAngles(q, k).allFinite()) usable[k] = false;
  }
  DetectEncoderJumps(joints.t_ns, &q, &usable);
  if (!q.allFinite()) {
    ++health_.degraded;
    Note("joint sample at " + Seconds(joints.t_ns) + " has non-finite angles: those legs are skipped");
  }

  // Contact detection, with the fused orientation for the kinematic cues.
  const NodeState propagated = Propagated();
  const Eigen::Quaterniond q_cue = propagated.T_w_b.q;
  if (!q_prev_cue_) q_prev_cue_ = q_cue;
  TickCueInput cues;
  cues.t_ns = joints.t_ns;
  cues.dt = 1e-9 * static_cast<double>(joints.t_ns - t_prev_ns_);
  cues.q_prev = q_prev_;
  cues.q = q;
  cues.q_w_b_prev = *q_prev_cue_;
  cues.q_w_b = q_cue;
  cues.force = options_.use_foot_force ? pairing_.latest_force() : nullptr;
  cues.max_force_age_s = options_.max_force_age_s;
  cues.foot_column = &foot_column_;
  q_prev_cue_ = q_cue;
  const ContactEstimate& contact = contact_detector_.Update(TickContactEvidence(*robot_, contact_detector_.estimate(), cues));
  const FootFlags stance = contact.contact;

  // Merge a repaired leg back: an unusable leg keeps its previous angles for the next check.
  Eigen::VectorXd q_keep = q_prev_;
  for (int k = 0; k < kOdometryLegs; ++k) {
    const Eigen::Vector3d q_leg = LegAngles(q, k);
    if (!q_leg.allFinite()) continue;
    q_keep.segment<3>(robot_->leg(k).first_joint_index) = q_leg;
  }
  if (options_.use_leg_velocity) {
    joint_step_ = q_prev_.size() == q.size() ? Eigen::VectorXd(q - q_prev_) : Eigen::VectorXd();
    joint_step_dt_s_ = 1e-9 * static_cast<double>(joints.t_ns - t_prev_ns_);
  }
  q_prev_ = q_keep;
  t_prev_ns_ = joints.t_ns;
  q_last_ = q;
  stance_last_ = stance;
  t_last_ns_ = joints.t_ns;

  const bool node_due = 1e-9 * static_cast<double>(joints.t_ns - last_node_t_ns_) >= options_.node_period_s - 1e-4;
  const bool any_usable = std::any_of(usable.begin(), usable.end(), [](bool b) { return b; });
  if (node_due && any_usable) {
    MakeNode(joints.t_ns, q, stance, usable);
    const NodeState n = smoother_->newest();
    Record(&trajectory_, {joints.t_ns, n.T_w_b.t, n.T_w_b.q}, options_.record_history);
  } else {
    Record(&trajectory_, {joints.t_ns, propagated.T_w_b.t, propagated.T_w_b.q}, options_.record_history);
  }
  Record(&contacts_, {joints.t_ns, std::vector<bool>(stance.begin(), stance.end())}, options_.record_history);
}

void FusedLegImuEstimator::MakeNode(int64_t t_ns, const Eigen::VectorXd& q, const FootFlags& stance,
                                    const FootFlags& usable) {
  ExtendPreintegrationTo(t_ns);
  NodeState guess;
  std::shared_ptr<const ImuPreintegration> imu;
  if (gap_in_interval_) {
    guess = smoother_->newest();  // the legs pull the pose to where it is
    if (options_.use_imu) ++health_.degraded;
  } else {
    guess = Propagated();
    imu = preint_;
  }
  guess.t_ns = t_ns;
  smoother_->AddNode(guess, imu);
  const std::optional<Eigen::Quaterniond> orientation = OrientationAt(t_ns);
  if (orientation && node_orientation_) {
    const double dt = 1e-9 * static_cast<double>(t_ns - last_node_t_ns_);
    smoother_->AddFactorBetweenNewestPoses(
        MakeRelativeAttitudeFactor(node_orientation_->conjugate() * *orientation,
                                   attitude_.RelativeSqrtInformation(dt, node_orientation_->conjugate() *
                                                                             Eigen::Vector3d::UnitZ())));
  }
  node_orientation_ = orientation;

  int stance_feet = 0;
  for (int k = 0; k < kOdometryLegs; ++k) stance_feet += stance[k] ? 1 : 0;
  const Eigen::Vector3d load = StanceLoad(guess.T_w_b.q, stance_feet);

  for (int k = 0; k < kOdometryLegs; ++k) {
    if (!stance[k]) {
      if (foothold_[k] >= 0) smoother_->CloseFoothold(foothold_[k]);
      foothold_[k] = -1;
      continue;
    }
    if (!usable[k]) continue;
    ObserveStanceLeg(k, q, guess.T_w_b, load);
    if (options_.use_leg_velocity) ObserveStanceLegVelocity(k, q);
  }

  const WindowSolveSummary summary = smoother_->Solve();
  ++fused_health_.solves;
  Record(&solve_times_s_, summary.solve_time_s + summary.marginalization_time_s, options_.record_history);
  if (summary.hit_time_limit) {
    if (fused_health_.solver_time_limit_hits++ == 0)
      Note("solver time budget hit at " + Seconds(t_ns) + " (later hits are counted only)");
  }
  if (!summary.usable) {
    ++fused_health_.unusable_solves;
    Note("window solve at " + Seconds(t_ns) + " unusable: " + summary.message);
  }

  // Slip: a foothold the optimum cannot reconcile with the other evidence is released.
  for (int k = 0; k < kOdometryLegs; ++k) {
    if (foothold_[k] < 0) continue;
    const std::optional<double> norm = smoother_->NewestLegResidualNorm(foothold_[k]);
    if (norm && *norm > options_.slip_release_sigma) {
      ++fused_health_.slips_released;
      Note("foot " + robot_->leg(k).name + " slipped at " + Seconds(t_ns) + " (residual " +
           std::to_string(*norm) + " sigma): foothold released");
      smoother_->CloseFoothold(foothold_[k]);
      foothold_[k] = -1;
    }
  }

  if (options_.covariance_every_nodes > 0 && !options_.batch &&
      ++nodes_since_covariance_ >= options_.covariance_every_nodes) {
    nodes_since_covariance_ = 0;
    if (const std::optional<Matrix6d> C = smoother_->NewestPoseCovariance()) {
      const NodeState n = smoother_->newest();
      Record(&covariances_, {t_ns, n.T_w_b.t, n.T_w_b.q, *C}, options_.record_history);
    }
  }
  ResetPreintegration(t_ns);
  last_node_t_ns_ = t_ns;
}

void FusedLegImuEstimator::Finish() {
  if (std::optional<JointSample> tick = pairing_.Flush()) ProcessTick(*tick);
  if (!initialized()) return;
  // A closing node at the last tick, so the run ends on a solved state.
  if (t_last_ns_ > last_node_t_ns_ && q_last_.size() > 0) {
    FootFlags usable;
    for (int k = 0; k < kOdometryLegs; ++k) usable[k] = LegAngles(q_last_, k).allFinite();
    MakeNode(t_last_ns_, q_last_, stance_last_, usable);
    const NodeState n = smoother_->newest();
    trajectory_.back() = {t_last_ns_, n.T_w_b.t, n.T_w_b.q};
  }
  if (options_.batch) {
    const WindowSolveSummary summary = smoother_->SolveBatch();
    if (!summary.usable) Note("batch solve unusable: " + summary.message);
    Note("batch solve: " + std::to_string(summary.iterations) + " iterations, cost " +
         std::to_string(summary.initial_cost) + " -> " + std::to_string(summary.final_cost) + " (" +
         summary.message + ")");
    // Every output tick from the smoothed nodes (interpolated between them).
    const std::vector<NodeState> nodes = smoother_->AllNodes();
    size_t j = 0;
    for (StampedPose& pose : trajectory_) {
      while (j + 1 < nodes.size() && nodes[j + 1].t_ns <= pose.t_ns) ++j;
      Rigid3d T = nodes[j].T_w_b;
      if (j + 1 < nodes.size() && pose.t_ns > nodes[j].t_ns) {
        const double s = static_cast<double>(pose.t_ns - nodes[j].t_ns) /
                         static_cast<double>(nodes[j + 1].t_ns - nodes[j].t_ns);
        T = Interpolate(nodes[j].T_w_b, nodes[j + 1].T_w_b, s);
      }
      pose.p = T.t;
      pose.q = T.q;
    }
  }
  const FusedLegImuHealth& h = fused_health_;
  std::ostringstream summary;
  summary << "fused: " << h.solves << " solves, " << h.solver_time_limit_hits << " at the time budget, "
          << h.imu_gaps << " IMU gaps, " << h.imu_duplicates << " duplicate and " << h.imu_out_of_order
          << " out-of-order IMU samples, " << h.imu_non_finite << " non-finite, " << h.joint_rejected
          << " joint samples rejected, " << h.encoder_jumps << " encoder jumps, " << h.slips_released
          << " footholds released as slipped";
  // The totals always make the report, even when the first kMaxNotes notes filled it.
  health_.notes.push_back(summary.str());
}

}  // namespace freedog
