// The leg front end of the fused estimator: what the joints and the foot sensors say, as
// landmarks and factors of the sliding-window smoother.
//
//   * Joint ticks (100 Hz) are paired with their foot-force sample (joint_force_pairing.h)
//     and mapped to the robot's joint order; they run the contact detector (foot force fused
//     with kinematic cues, as the leg-odometry estimators do).
//   * An encoder jump (a stance joint moving more than max_joint_step_rad in one tick,
//     between two quiet ticks) is flagged and, as missed counts persist (§4.1.2 2a),
//     subtracted from that joint's later readings; the leg sits out the suspect tick.
//   * At each node every stance foot observes its foothold, a 3-value landmark p_w_f (the
//     foot-sphere centre in W) opened at touchdown and closed at liftoff, through a
//     leg-kinematics factor (leg_kinematics_factor.h) with the stance share of the weight
//     for backlash compensation and, optionally, the §4.2 rolling correction; optionally a
//     leg-velocity factor ties the node's velocity to the joint rates and the gyro.
//   * After the solve a foothold whose residual exceeds slip_release_sigma is released (the
//     foot slipped: it starts a new foothold).
// The robust loss of these factors (SlidingWindowOptions::leg_loss) is owned here.
#ifndef FREEDOG_ESTIMATION_LEG_FRONT_END_H_
#define FREEDOG_ESTIMATION_LEG_FRONT_END_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <ceres/loss_function.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datasets/measurements.h"
#include "estimation/estimator.h"
#include "estimation/leg_kinematics_factor.h"
#include "estimation/leg_velocity_factor.h"
#include "estimation/odometry/backlash_flank_tracker.h"
#include "estimation/odometry/contact_detection.h"
#include "estimation/odometry/joint_force_pairing.h"
#include "estimation/odometry/leg_odometry.h"
#include "estimation/sliding_window_smoother.h"
#include "kinematics/rigid_transform.h"

namespace freedog {

// The fused estimator fills these from FusedLegImuOptions (and the loss from its window
// options), whose comments explain them.
struct LegFrontEndOptions {
  LegNoiseOptions leg_noise;  // encoder figures are taken from the calibration when present
  bool rolling_correction = true;
  double rolling_fraction = 0.8;
  ContactDetectorOptions contact;
  bool use_foot_force = true;
  double max_force_age_s = 0.02;
  double max_joint_step_rad = 0.07;
  bool correct_encoder_jumps = true;
  bool use_leg_velocity = false;
  LegVelocityNoiseOptions leg_velocity;
  double leg_velocity_max_step_rad = 0.015;
  double slip_release_sigma = 8.0;
  SlidingWindowOptions::Loss loss = SlidingWindowOptions::Loss::kHuber;
  double loss_scale = 3.0;
  // BacklashFlankTracker instead of each tick's torque (FusedLegImuOptions documents them).
  bool flank_tracking = true;
  bool learn_backlash = true;
};

class LegFrontEnd {
 public:
  struct Health {
    size_t joint_rejected = 0;
    size_t encoder_jumps = 0;
    size_t slips_released = 0;
  };
  // One joint tick as the graph sees it.
  struct Tick {
    int64_t t_ns = 0;
    Eigen::VectorXd q;  // robot order, encoder jumps removed (NaN where unknown)
    FootFlags stance{};
    FootFlags usable{};  // finite angles and no suspected encoder jump
  };
  using TickHandler = std::function<void(const JointSample&)>;

  explicit LegFrontEnd(const LegFrontEndOptions& options = {});

  // Maps the dataset's columns to the robot (setup.robot: four legs; throws
  // std::invalid_argument on a missing joint), takes the noise figures from the
  // calibration and forgets everything. Rejected
  // samples, degraded ticks and notes go to *health (not owned).
  void Initialize(const EstimatorSetup& setup, EstimatorHealth* health);

  // Measurements: each joint tick, once paired with its foot force, goes to `process`.
  void AddForce(const FootForceSample& force, const TickHandler& process);
  void AddJoints(const JointSample& joints, const TickHandler& process);
  void Flush(const TickHandler& process);

  // The tick's joint angles in robot order, encoder-jump offsets removed; keeps its torques.
  Eigen::VectorXd ReadJoints(const JointSample& joints);
  // The first node at t_ns, T_w_b: §4.4, the trials start standing on all four feet, so
  // every foot opens a foothold there.
  void Start(int64_t t_ns, const Eigen::VectorXd& q, const Rigid3d& T_w_b, SlidingWindowSmoother* smoother);
  // A later tick: usability, encoder jumps, and the contact detector with the fused
  // orientation q_w_b for the kinematic cues.
  Tick Update(int64_t t_ns, Eigen::VectorXd q, const Eigen::Quaterniond& q_w_b,
              SlidingWindowSmoother* smoother);
  // The last tick seen (for a closing node), usable where its angles are finite; nullopt
  // before Start.
  std::optional<Tick> LastTick() const;

  // The newest node (at T_w_b, its initial guess) observes the tick: swing feet close their
  // footholds, usable stance feet observe theirs (opening one at touchdown) and, with
  // use_leg_velocity and the gyro rate `gyro` (B; nullopt in an IMU gap), their velocity.
  void ObserveNode(const Tick& tick, const Rigid3d& T_w_b, const std::optional<Eigen::Vector3d>& gyro,
                   SlidingWindowSmoother* smoother);
  // After the solve: releases the footholds the newest node cannot reconcile (slips).
  void ReleaseSlips(int64_t t_ns, SlidingWindowSmoother* smoother);

  const ContactEstimate& contact_estimate() const { return contact_detector_.estimate(); }
  const Health& health() const { return health_; }
  // Every foothold released as slipped, in order.
  const std::vector<SlipDecision>& slips() const { return slips_; }

 private:
  Eigen::Vector3d LegAngles(const Eigen::VectorXd& q, int leg) const;
  void DetectEncoderJumps(int64_t t_ns, Eigen::VectorXd* q, FootFlags* usable,
                          SlidingWindowSmoother* smoother);
  // Leg k in stance at the newest node: opens a foothold at touchdown, then observes it.
  // attitude_known: false while the IMU is in a gap (ObserveNode's gyro is missing); the
  // rolling correction then adds nothing (a 2 s dropout otherwise moved the footholds by
  // centimetres).
  void ObserveStanceLeg(int k, const Eigen::VectorXd& q, const Rigid3d& T_w_b, const Eigen::Vector3d& load,
                        bool attitude_known, SlidingWindowSmoother* smoother);
  // The leg-velocity factor of stance leg k at the newest node, if its inputs are good.
  void ObserveStanceLegVelocity(int k, const Eigen::VectorXd& q, const std::optional<Eigen::Vector3d>& gyro,
                                SlidingWindowSmoother* smoother);
  // The ground's force on each stance foot in B, the weight shared evenly (for backlash).
  Eigen::Vector3d StanceLoad(const Eigen::Quaterniond& q_w_b, int stance_feet) const;

  LegFrontEndOptions options_;
  std::unique_ptr<ceres::LossFunction> loss_;  // on every factor made here; nullptr: none
  const RobotModel* robot_ = nullptr;
  EstimatorHealth* estimator_health_ = nullptr;
  Health health_;
  std::vector<SlipDecision> slips_;
  ContactDetector contact_detector_;
  JointForcePairing pairing_;   // joint ticks wait for their foot-force sample
  std::vector<int> joint_leg_;  // robot joint -> its leg
  LegNoiseOptions leg_noise_;
  LegVelocityNoiseOptions leg_velocity_noise_;

  Eigen::VectorXd tau_;          // this tick's actuator torques in robot order (empty: none)
  BacklashFlankTracker flanks_;  // gear flanks and learned widths, robot order
  Eigen::VectorXd q_prev_;       // last finite joint vector
  int64_t t_prev_ns_ = 0;
  Eigen::VectorXd q_last_;  // last tick's joints and contact (for the closing node)
  FootFlags stance_last_{};
  int64_t t_last_ns_ = 0;
  Eigen::VectorXd joint_step_;    // this tick's joints minus the previous tick's (robot order)
  double joint_step_dt_s_ = 0.0;  // and the time between them
  std::optional<Eigen::Quaterniond> q_prev_cue_;
  Eigen::VectorXd joint_offset_;    // encoder-jump corrections, robot order
  Eigen::VectorXd jump_candidate_;  // step of a suspected jump (0: none)
  // Torques around a suspected jump, for telling a gear-flank switch (NaN: unknown): before
  // the step (of the last kFlankHistory ticks, the one least on the step's flank) and at it.
  Eigen::VectorXd jump_tau_before_;
  Eigen::VectorXd jump_tau_after_;
  static constexpr size_t kFlankHistory = 3;
  std::deque<Eigen::VectorXd> tau_history_;  // the last ticks' torques (empty vectors: none)
  Eigen::VectorXd previous_step_;            // last tick's step per joint

  std::array<int64_t, kOdometryLegs> foothold_{};     // open foothold (landmark id) per leg, -1 none
  std::array<int64_t, kOdometryLegs> observation_{};  // its factor at the newest node, -1 none
  std::array<Eigen::Vector3d, kOdometryLegs> d_roll_{};
  std::array<Eigen::Matrix3d, kOdometryLegs> R_w_f_prev_{};
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_LEG_FRONT_END_H_
