#include "estimation/leg_front_end.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "estimation/odometry/backlash_compensation.h"
#include "estimation/odometry/contact_cues.h"
#include "estimation/state_blocks.h"
#include "kinematics/foot_contact.h"
#include "kinematics/gravity.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

std::string Seconds(int64_t t_ns) { return EstimatorHealth::Seconds(t_ns); }

}  // namespace

LegFrontEnd::LegFrontEnd(const LegFrontEndOptions& options)
    : options_(options),
      loss_(MakeRobustLoss(options.loss, options.loss_scale)),
      contact_detector_(options.contact) {}

void LegFrontEnd::Initialize(const EstimatorSetup& setup, EstimatorHealth* health) {
  robot_ = setup.robot;
  estimator_health_ = health;
  health_ = Health();
  slips_.clear();
  RequireRobotOrder(*robot_, setup.joint_names, setup.foot_names);
  leg_noise_ = LegNoiseOptions::FromCalibration(setup.calibration, options_.leg_noise);
  leg_velocity_noise_ = options_.leg_velocity;
  ReadNoise(setup.calibration, "gyro_noise_density", &leg_velocity_noise_.gyro_noise_density);
  ReadNoise(setup.calibration, "encoder_resolution", &leg_velocity_noise_.encoder_resolution_rad);

  contact_detector_.Reset();
  pairing_ = JointForcePairing(options_.use_foot_force);
  q_prev_cue_.reset();
  foothold_.fill(-1);
  observation_.fill(-1);
  tau_.resize(0);
  q_prev_.resize(0);
  q_last_.resize(0);
  joint_step_.resize(0);
  joint_step_dt_s_ = 0.0;
  joint_offset_ = Eigen::VectorXd::Zero(robot_->num_joints());
  joint_leg_.assign(robot_->num_joints(), -1);
  for (int k = 0; k < kOdometryLegs; ++k) {
    for (int j = 0; j < 3; ++j) joint_leg_[robot_->leg(k).first_joint_index + j] = k;
  }
  jump_candidate_ = Eigen::VectorXd::Zero(robot_->num_joints());
  jump_tau_before_ = Eigen::VectorXd::Constant(robot_->num_joints(), std::nan(""));
  jump_tau_after_ = jump_tau_before_;
  tau_history_.clear();
  previous_step_ = Eigen::VectorXd::Zero(robot_->num_joints());
  BacklashFlankTrackerOptions flank_options;
  flank_options.gears = leg_noise_.Gears();
  flank_options.confident_torque_nm = leg_noise_.measured_torque_nm;
  flank_options.learn_widths = options_.learn_backlash;
  flanks_ = BacklashFlankTracker(robot_->num_joints(), flank_options);
}

Eigen::Vector3d LegFrontEnd::LegAngles(const Eigen::VectorXd& q, int leg) const {
  return LegJoints<double>(*robot_, leg, q);
}

void LegFrontEnd::AddForce(const FootForceSample& force, const TickHandler& process) {
  if (std::optional<JointSample> tick = pairing_.AddForce(force)) process(*tick);
}

void LegFrontEnd::AddJoints(const JointSample& joints, const TickHandler& process) {
  const JointForcePairing::Verdict verdict = pairing_.AddJoints(joints, process);
  if (verdict != JointForcePairing::Verdict::kAccepted) {
    ++estimator_health_->rejected;
    ++health_.joint_rejected;
    estimator_health_->Note(std::string("joint sample at ") + Seconds(joints.t_ns) +
                            (verdict == JointForcePairing::Verdict::kRepeatedStamp
                                 ? " repeats the previous stamp"
                                 : " is out of order") +
                            ": ignored");
  }
}

void LegFrontEnd::Flush(const TickHandler& process) {
  if (std::optional<JointSample> tick = pairing_.Flush()) process(*tick);
}

Eigen::VectorXd LegFrontEnd::ReadJoints(const JointSample& joints) {
  Eigen::VectorXd q = RobotJoints(*robot_, joints);
  if (joint_offset_.size() == q.size()) q -= joint_offset_;
  tau_ = joints.tau.size() == q.size() ? joints.tau : Eigen::VectorXd();
  return q;
}

Eigen::Vector3d LegFrontEnd::StanceLoad(const Eigen::Quaterniond& q_w_b, int stance_feet) const {
  // The static weight shared evenly between the stance feet. (Adding the body's measured
  // acceleration, m f from the accelerometer, was tried: it helps the crawl a little and
  // misleads the trot, whose diagonal pair shares the load unevenly.)
  const double share = robot_->total_mass() * kGravity / std::max(1, stance_feet);
  return q_w_b.conjugate() * Eigen::Vector3d(0.0, 0.0, share);
}

void LegFrontEnd::Start(int64_t t_ns, const Eigen::VectorXd& q, const Rigid3d& T_w_b,
                        SlidingWindowSmoother* smoother) {
  FootFlags all_down;
  all_down.fill(true);
  contact_detector_.SetContact(all_down);
  const Eigen::Vector3d load = StanceLoad(T_w_b.q, kOdometryLegs);
  for (int k = 0; k < kOdometryLegs; ++k) ObserveStanceLeg(k, q, T_w_b, load, true, smoother);
  q_prev_ = q;
  t_prev_ns_ = t_ns;
  tau_history_.assign(1, tau_);
  q_last_ = q;
  stance_last_ = all_down;
  t_last_ns_ = t_ns;
}

LegFrontEnd::Tick LegFrontEnd::Update(int64_t t_ns, Eigen::VectorXd q, const Eigen::Quaterniond& q_w_b,
                                      SlidingWindowSmoother* smoother) {
  // Per-leg usability: finite angles and no suspected encoder jump this tick.
  FootFlags usable;
  usable.fill(true);
  for (int k = 0; k < kOdometryLegs; ++k) {
    if (!LegAngles(q, k).allFinite()) usable[k] = false;
  }
  DetectEncoderJumps(t_ns, &q, &usable, smoother);
  if (!q.allFinite()) {
    ++estimator_health_->degraded;
    estimator_health_->Note("joint sample at " + Seconds(t_ns) +
                            " has non-finite angles: those legs are skipped");
  }

  // Contact detection, with the fused orientation for the kinematic cues.
  if (!q_prev_cue_) q_prev_cue_ = q_w_b;
  TickCueInput cues;
  cues.t_ns = t_ns;
  cues.dt = 1e-9 * static_cast<double>(t_ns - t_prev_ns_);
  cues.q_prev = q_prev_;
  cues.q = q;
  cues.q_w_b_prev = *q_prev_cue_;
  cues.q_w_b = q_w_b;
  cues.force = options_.use_foot_force ? pairing_.latest_force() : nullptr;
  cues.max_force_age_s = options_.max_force_age_s;
  q_prev_cue_ = q_w_b;
  const ContactEstimate& contact =
      contact_detector_.Update(TickContactEvidence(*robot_, contact_detector_.estimate(), cues));
  const FootFlags stance = contact.contact;
  if (options_.flank_tracking) {
    std::vector<bool> joint_in_stance(q.size(), false);
    for (Eigen::Index i = 0; i < q.size(); ++i)
      joint_in_stance[i] = joint_leg_[i] >= 0 && stance[joint_leg_[i]];
    flanks_.Update(q, tau_, joint_in_stance);
  }

  // Merge a repaired leg back: an unusable leg keeps its previous angles for the next check.
  Eigen::VectorXd q_keep = q_prev_;
  for (int k = 0; k < kOdometryLegs; ++k) {
    const Eigen::Vector3d q_leg = LegAngles(q, k);
    if (!q_leg.allFinite()) continue;
    q_keep.segment<3>(robot_->leg(k).first_joint_index) = q_leg;
  }
  if (options_.use_leg_velocity) {
    joint_step_ = q_prev_.size() == q.size() ? Eigen::VectorXd(q - q_prev_) : Eigen::VectorXd();
    joint_step_dt_s_ = 1e-9 * static_cast<double>(t_ns - t_prev_ns_);
  }
  q_prev_ = q_keep;
  t_prev_ns_ = t_ns;
  q_last_ = q;
  stance_last_ = stance;
  t_last_ns_ = t_ns;
  return Tick{t_ns, q, stance, usable};
}

std::optional<LegFrontEnd::Tick> LegFrontEnd::LastTick() const {
  if (q_last_.size() == 0) return std::nullopt;
  Tick tick{t_last_ns_, q_last_, stance_last_, {}};
  for (int k = 0; k < kOdometryLegs; ++k) tick.usable[k] = LegAngles(q_last_, k).allFinite();
  return tick;
}

void LegFrontEnd::DetectEncoderJumps(int64_t t_ns, Eigen::VectorXd* q, FootFlags* usable,
                                     SlidingWindowSmoother* smoother) {
  // A missed-count jump is a step in one reading between two quiet ones: |step| above
  // max_joint_step_rad with the previous and the next step below half of it. Real motion is
  // smooth at 100 Hz (a trot's knee reaches 0.075 rad per tick at touchdown and liftoff, but
  // with the neighbouring steps as large), so it is confirmed one tick late; the leg sits out
  // the suspect tick.
  //
  // A gear-flank switch is such a step too: the reading moves by the joint's backlash b_j in
  // one tick when its torque changes sign, e.g. a stance knee unloading before liftoff, and
  // b_j plus the joint's motion in that tick passes the threshold once b_j exceeds ~0.03 rad
  // (0.072 rad measured on a hind knee with b_j = 0.061). Subtracted as missed counts, every
  // gait cycle's switch added b_j to the joint's offset. So the switch the torques explain
  // (FlankSwitchStep: the torques of the ticks before the step and of the step's and the
  // confirming tick) is taken out first, and only the rest is tested; what a per-joint width b_j differs from
  // the nominal b is left to the threshold. Without torques the flank cannot be told, and a
  // step counts as a jump only beyond the widest joint's backlash, (1 + spread) b, plus the
  // threshold.
  const double threshold = options_.max_joint_step_rad;
  const bool torques = tau_.size() == q->size();
  const BacklashModel flank = leg_noise_.Gears();
  const double unknown_flank = (1.0 + flank.spread) * flank.backlash_rad;
  for (int i = 0; i < q->size(); ++i) {
    if (!std::isfinite((*q)[i]) || !std::isfinite(q_prev_[i])) continue;
    const double step = (*q)[i] - q_prev_[i];
    const int leg = joint_leg_[i];
    if (jump_candidate_[i] != 0.0) {
      const double candidate = jump_candidate_[i];
      jump_candidate_[i] = 0.0;
      double jump = candidate;
      bool unexplained = true;
      if (torques) {
        // After the step: the torque at the step's tick or at this one, whichever pushes
        // more in the step's direction.
        const double s = candidate > 0.0 ? 1.0 : -1.0;
        const double after = s * tau_[i] > s * jump_tau_after_[i] || !std::isfinite(jump_tau_after_[i])
                                 ? tau_[i]
                                 : jump_tau_after_[i];
        jump -= FlankSwitchStep(candidate, jump_tau_before_[i], after, flank, leg_noise_.measured_torque_nm);
        unexplained = std::abs(jump) > threshold;
      } else {
        unexplained = std::abs(candidate) > threshold + unknown_flank;
      }
      if (unexplained && std::abs(step) < 0.5 * threshold) {
        ++health_.encoder_jumps;
        if (options_.correct_encoder_jumps) {
          // Missed counts persist (§4.1.2 2a): the step, less any flank switch, is the joint's
          // new offset.
          joint_offset_[i] += jump;
          (*q)[i] -= jump;
          estimator_health_->Note("encoder jump of " + std::to_string(jump) + " rad on " +
                                  robot_->joint_names()[i] + " at " + Seconds(t_ns) +
                                  ": subtracted from then on");
        } else {
          estimator_health_->Note("encoder jump on " + robot_->joint_names()[i] + " at " + Seconds(t_ns) +
                                  ": foothold released");
          if (leg >= 0 && foothold_[leg] >= 0) smoother->CloseLandmark(foothold_[leg]);
          if (leg >= 0) foothold_[leg] = -1;
        }
      }
    } else if (std::abs(step) > threshold && std::abs(previous_step_[i]) < 0.5 * threshold) {
      jump_candidate_[i] = step;
      // Before the step: of the last kFlankHistory ticks' torques, the one that held the gear
      // least on the step's flank. The gear switches only once the torque passes its
      // hysteresis, so the measured torque (20 mN m noise) may change sign a tick or two
      // before the reading steps.
      const double s = step > 0.0 ? 1.0 : -1.0;
      double before = std::nan("");
      for (const Eigen::VectorXd& tau : tau_history_) {
        if (tau.size() != q->size() || !std::isfinite(tau[i])) continue;
        if (!std::isfinite(before) || s * tau[i] < s * before) before = tau[i];
      }
      jump_tau_before_[i] = before;
      jump_tau_after_[i] = torques ? tau_[i] : std::nan("");
      if (leg >= 0) (*usable)[leg] = false;
    }
    previous_step_[i] = step;
  }
  tau_history_.push_back(tau_);
  while (tau_history_.size() > kFlankHistory) tau_history_.pop_front();
}

void LegFrontEnd::ObserveNode(const Tick& tick, const Rigid3d& T_w_b,
                              const std::optional<Eigen::Vector3d>& gyro, SlidingWindowSmoother* smoother) {
  observation_.fill(-1);
  int stance_feet = 0;
  for (int k = 0; k < kOdometryLegs; ++k) stance_feet += tick.stance[k] ? 1 : 0;
  const Eigen::Vector3d load = StanceLoad(T_w_b.q, stance_feet);

  for (int k = 0; k < kOdometryLegs; ++k) {
    if (!tick.stance[k]) {
      // Liftoff: the foothold is observed no more.
      if (foothold_[k] >= 0) smoother->CloseLandmark(foothold_[k]);
      foothold_[k] = -1;
      continue;
    }
    if (!tick.usable[k]) continue;
    // Without a recent gyro sample (an IMU gap) the body's attitude is a held guess, and the
    // foot's turn in W, which the rolling correction integrates, with it.
    ObserveStanceLeg(k, tick.q, T_w_b, load, gyro.has_value(), smoother);
    if (options_.use_leg_velocity) ObserveStanceLegVelocity(k, tick.q, gyro, smoother);
  }
}

void LegFrontEnd::ObserveStanceLeg(int k, const Eigen::VectorXd& q, const Rigid3d& T_w_b,
                                   const Eigen::Vector3d& load, bool attitude_known,
                                   SlidingWindowSmoother* smoother) {
  const LegModel& leg = robot_->leg(k);
  const Eigen::Vector3d q_leg = LegAngles(q, k);
  const Eigen::Vector3d tau_leg =
      tau_.size() > 0 ? LegAngles(tau_, k) : Eigen::Vector3d::Constant(std::nan(""));
  LegKinematicsMeasurement m;
  if (options_.flank_tracking && leg_noise_.backlash_compensation && tau_leg.allFinite()) {
    Eigen::Vector3d q_link, variance;
    flanks_.Compensate(q_leg, leg.first_joint_index, &q_link, &variance);
    m = MakeLegKinematicsMeasurementFromLink(leg, q_link, variance, leg_noise_.foot_sigma_m);
  } else {
    m = MakeLegKinematicsMeasurement(leg, q_leg, leg_noise_, &load, tau_leg.allFinite() ? &tau_leg : nullptr);
  }
  // The foot turns with the link-side angles FK sees (the backlash taken out as for the
  // position), as odometry II's rolling_bc.
  const Eigen::Matrix3d R_w_f = (T_w_b.q * FootPose<double>(leg, m.q_link).q).toRotationMatrix();
  if (foothold_[k] < 0 || !smoother->IsLandmarkOpen(foothold_[k])) {
    // Touchdown (or a released foothold): a new foothold where the legs put the foot.
    const Eigen::Vector3d p_w_f = T_w_b * m.p_b_f;
    foothold_[k] = smoother->AddLandmark(p_w_f.data(), kFootholdSize);
    d_roll_[k].setZero();
  } else if (options_.rolling_correction && attitude_known) {
    // §4.2: a sphere rolling without slip moves its centre by dphi x (r n); the simulated
    // feet's centres move rolling_fraction of that (rolling_fraction in the options).
    const Eigen::Vector3d dphi = LogSO3<double>(Eigen::Matrix3d(R_w_f * R_w_f_prev_[k].transpose()));
    d_roll_[k] += options_.rolling_fraction *
                  RollingCentreDisplacement<double>(dphi, Eigen::Vector3d::UnitZ(), leg.foot_radius);
  }
  R_w_f_prev_[k] = R_w_f;
  observation_[k] = smoother->AddFactor(MakeLegKinematicsFactor(m, d_roll_[k]), loss_.get(),
                                        {smoother->newest_pose_block()}, {foothold_[k]});
}

void LegFrontEnd::ObserveStanceLegVelocity(int k, const Eigen::VectorXd& q,
                                           const std::optional<Eigen::Vector3d>& gyro,
                                           SlidingWindowSmoother* smoother) {
  // The gyro sample must be recent (an IMU gap leaves the rate unknown) and the leg's joints
  // must have moved smoothly over the tick.
  if (!gyro || !(joint_step_dt_s_ > 0.0) || joint_step_.size() != q.size()) return;
  const Eigen::Vector3d step = LegAngles(joint_step_, k);
  if (!step.allFinite() || step.cwiseAbs().maxCoeff() > options_.leg_velocity_max_step_rad) return;
  const LegVelocityMeasurement m = MakeLegVelocityMeasurement(
      robot_->leg(k), LegAngles(q, k), step / joint_step_dt_s_, joint_step_dt_s_, *gyro, leg_velocity_noise_);
  smoother->AddFactor(MakeLegVelocityFactor(m), loss_.get(),
                      {smoother->newest_pose_block(), smoother->newest_speed_bias_block()});
}

void LegFrontEnd::ReleaseSlips(int64_t t_ns, SlidingWindowSmoother* smoother) {
  // Slip: a foothold the optimum cannot reconcile with the other evidence is released.
  for (int k = 0; k < kOdometryLegs; ++k) {
    if (foothold_[k] < 0 || observation_[k] < 0) continue;
    const std::optional<double> norm = smoother->ResidualNorm(observation_[k]);
    if (norm && *norm > options_.slip_release_sigma) {
      ++health_.slips_released;
      slips_.push_back({t_ns, k});
      estimator_health_->Note("foot " + robot_->leg(k).name + " slipped at " + Seconds(t_ns) + " (residual " +
                              std::to_string(*norm) + " sigma): foothold released");
      smoother->CloseLandmark(foothold_[k]);
      foothold_[k] = -1;
      observation_[k] = -1;
    }
  }
}

}  // namespace freedog
