// fused_leg_imu and batch_leg_imu: the IMU and the legs fused in one factor graph, where the
// thesis ran each odometry model alone (§4.5: "some form of filtering or other sort of
// optimal estimation should be used ... This was not done").
//
// This class orchestrates; the work is done by
//   * the IMU front end (imu_front_end.h): sample checks, preintegration between nodes, gap
//     detection, propagation of the newest node, relative-attitude factors from the onboard
//     orientation;
//   * the leg front end (leg_front_end.h): joint/force pairing, contact detection,
//     footholds (landmarks opened at touchdown, closed at liftoff) observed through
//     leg-kinematics factors, encoder-jump correction, slip release;
//   * the sliding-window smoother (sliding_window_smoother.h), which knows only nodes,
//     landmarks and factors.
// Per measurement in time order: IMU samples go to the IMU front end; every joint tick
// (100 Hz) goes to the leg front end and, every node_period_s, makes a node: the IMU
// interval (or a random-walk bridge over a gap) joins it to the previous one, the legs
// observe it, the window is solved, and slipped footholds are released.
// Output: a pose per joint tick, the newest node propagated by the IMU between solves.
// Batch mode keeps everything and re-solves the whole run jointly in Finish().
#ifndef FREEDOG_ESTIMATION_FUSED_LEG_IMU_ESTIMATOR_H_
#define FREEDOG_ESTIMATION_FUSED_LEG_IMU_ESTIMATOR_H_

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimation/attitude_factor.h"
#include "estimation/camera_front_end.h"
#include "estimation/estimator.h"
#include "estimation/imu_front_end.h"
#include "estimation/imu_preintegration.h"
#include "estimation/leg_front_end.h"
#include "estimation/leg_kinematics_factor.h"
#include "estimation/leg_velocity_factor.h"
#include "estimation/odometry/contact_detection.h"
#include "estimation/odometry/leg_odometry.h"
#include "estimation/sliding_window_smoother.h"

namespace freedog {

struct FusedLegImuOptions {
  // Node rate: 10 Hz, ten joint ticks per node. The crawl moves ~1.5 cm/s, so a node every
  // 0.1 s sees each stance several times while keeping the window small.
  double node_period_s = 0.1;
  SlidingWindowOptions window;
  // Relative-attitude factors from the IMU's onboard orientation estimate (imu.csv qw..qz)
  // between consecutive nodes; noise from calibration.yaml when it states it.
  bool use_imu_orientation = true;
  AttitudeNoiseOptions attitude;
  // Ablation: ignore the IMU (every node interval bridged by the random-walk factor), leaving
  // the legs alone in the graph.
  bool use_imu = true;
  // Batch (full smoothing) instead of the window's latest estimate.
  bool batch = false;
  LegNoiseOptions leg_noise;  // encoder figures are taken from calibration.yaml when present
  // §4.2 rolling-contact correction of the foothold: the centre of a sphere of radius r
  // that turns by dphi moves dphi x (r n). The simulated feet roll (elliptic cone, impratio
  // 100): their centres move ~3 mm per stance, from the leg angles with the true gear flanks
  // and the true body pose (walk_straight seeds 0-2), and left as fixed footholds the walk
  // ends 3.8-4.9 cm behind. The centres do not follow pure rolling, though: over all
  // footholds of a walk they moved 0.66-0.68 of r theta forward at the nominal friction (the
  // contact creeps back under the propulsive load) and 1.31-1.40 of it at friction 0.6 (the
  // feet slide forward with the body). rolling_fraction scales the correction; 0.8 sits
  // between them, seeds 0-2 final error (nominal / backlash 0.05 / friction 0.6, cm):
  // 0.67: 1.0-1.9 / 0.9-2.1 / 2.9-3.2; 0.8: 1.3-2.0 / 0.5-1.9 / 2.1-2.6; 0.9: 2.0-2.5 /
  // 0.9-2.6 / 1.5-2.2; 1.0 (pure rolling): 2.4-2.9 on the nominal walk.
  bool rolling_correction = true;
  double rolling_fraction = 0.8;
  ContactDetectorOptions contact;
  bool use_foot_force = true;
  double max_force_age_s = 0.02;
  // Priors at the known start (§4.4): pose as given, at rest, biases unknown within a MEMS
  // unit's turn-on spread.
  double initial_position_sigma_m = 1e-3;
  double initial_rotation_sigma_rad = 1e-3;
  double initial_velocity_sigma_mps = 0.02;
  double initial_gyro_bias_sigma = 0.01;  // rad/s
  double initial_accel_bias_sigma = 0.1;  // m/s^2
  // How a sample relates to its stamp. true: it is the mean rate and specific force over
  // the interval since the previous sample (an averaging or delta-angle/delta-velocity
  // unit, as freedog-sim writes), held over that interval. false: a point sample at its
  // stamp, integrated with the midpoint of consecutive samples. On simulated data the wrong
  // choice costs 4.4 mm/s rms of velocity per 0.1 s instead of 1.2.
  bool imu_interval_mean = true;
  // Longest IMU interval integrated; beyond it the node interval is a gap [s].
  double max_imu_gap_s = 0.05;
  // A reading that steps by more than this between two quiet ticks (steps under half of it)
  // is an encoder jump [rad], once the gear-flank switch the joint torques explain (a step of
  // the backlash b when the torque changes sign) is taken out; without torques only beyond
  // (1 + backlash_spread) b more. The simulated crawl's joints move at most 0.045 rad per
  // tick, a trot's 0.08 but smoothly; the threshold also covers a joint's backlash differing
  // from the nominal b (0.02-0.06 rad against a nominal 0.04 leaves 0.02).
  double max_joint_step_rad = 0.07;
  // Treat a jump as missed counts that persist and subtract it from that joint from then on
  // (else the leg's foothold is released and the offset stays in its readings).
  bool correct_encoder_jumps = true;
  // Leg-velocity factors (leg_velocity_factor.h): each stance foot at rest also ties the
  // node's velocity to the joint rates over the last tick and the gyro. A leg whose joint
  // stepped more than leg_velocity_max_step_rad in that tick is left out (a backlash flank
  // switch, 0.035 rad, is not motion; stance joints of the crawl and the trot move under
  // 0.01 rad per tick). Noise figures from calibration.yaml where it states them.
  // Off: the positions already carry the velocity through the preintegration, and the
  // extra factor did not pay (seeds 0-9 medians: walk 0.60 -> 0.60 cm, trot 1.78 -> 2.96 cm,
  // walk with a 5 s IMU dropout 1.24 -> 1.19 cm).
  bool use_leg_velocity = false;
  LegVelocityNoiseOptions leg_velocity;
  double leg_velocity_max_step_rad = 0.015;
  // Whitened leg residual norm (sigma) above which a foothold is released as slipped.
  double slip_release_sigma = 8.0;
  // Keep the output history (a pose and a contact decision per joint tick, the solve times
  // and the pose covariances; about 1 MB per minute) for trajectory() and the benchmark.
  // Off, only the newest entry of each is kept, so an online process runs in flat memory.
  bool record_history = true;
  // Gear flanks tracked and held (BacklashFlankTracker), each joint's backlash width learned
  // from its switch steps in stance. Off, each tick's torque alone decides the flank. On
  // trot_straight seeds 0-9 the fused error went 3.16 -> 0.89 cm (lateral drift from the
  // hip-roll joints, whose torques sit near zero); the crawl 2.63 -> 1.88 cm (seeds 0-4).
  bool flank_tracking = true;
  bool learn_backlash = true;
  // Pose covariance (ceres::Covariance) is computed every this many nodes (0: never).
  int covariance_every_nodes = 10;
  // The camera's marker observations with online T_b_c and td (camera_front_end.h); off in
  // fused_leg_imu, on in fused_leg_imu_markers.
  CameraFrontEndOptions camera;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("node_period_s", node_period_s, "time between graph nodes [s]");
    v.Group("window", window);
    v.Field("use_imu_orientation", use_imu_orientation,
            "relative-attitude factors from the onboard orientation");
    v.Group("attitude", attitude);
    v.Field("use_imu", use_imu, "false: the legs alone (ablation)");
    v.Field("batch", batch, "smooth the whole run instead of the window");
    v.Group("leg_noise", leg_noise);
    v.Field("rolling_correction", rolling_correction, "§4.2 rolling-contact correction of the footholds");
    v.Field("rolling_fraction", rolling_fraction,
            "share of the §4.2 rolling displacement r theta the foot centres follow");
    v.Group("contact", contact);
    v.Field("use_foot_force", use_foot_force, "use the foot force sensors in contact detection");
    v.Field("max_force_age_s", max_force_age_s, "longest a joint tick waits for its foot force [s]");
    v.Field("initial_position_sigma_m", initial_position_sigma_m, "prior on the known start [m]");
    v.Field("initial_rotation_sigma_rad", initial_rotation_sigma_rad, "prior on the known start [rad]");
    v.Field("initial_velocity_sigma_mps", initial_velocity_sigma_mps, "prior on the start velocity [m/s]");
    v.Field("initial_gyro_bias_sigma", initial_gyro_bias_sigma, "[rad/s]");
    v.Field("initial_accel_bias_sigma", initial_accel_bias_sigma, "[m/s^2]");
    v.Field("imu_interval_mean", imu_interval_mean,
            "samples are means over the interval since the previous one");
    v.Field("max_imu_gap_s", max_imu_gap_s, "longest IMU interval integrated [s]");
    v.Field("max_joint_step_rad", max_joint_step_rad, "one-tick step that is an encoder jump [rad]");
    v.Field("correct_encoder_jumps", correct_encoder_jumps, "subtract a jump from later readings");
    v.Field("use_leg_velocity", use_leg_velocity, "leg-velocity factors");
    v.Group("leg_velocity", leg_velocity);
    v.Field("leg_velocity_max_step_rad", leg_velocity_max_step_rad,
            "joint step that leaves a leg out of the velocity factor [rad]");
    v.Field("slip_release_sigma", slip_release_sigma, "whitened leg residual that releases a foothold");
    v.Field("record_history", record_history, "keep the per-tick output history");
    v.Field("flank_tracking", flank_tracking, "track and hold each gear flank between switches");
    v.Field("learn_backlash", learn_backlash, "learn each joint's backlash width from its flank switches");
    v.Field("covariance_every_nodes", covariance_every_nodes,
            "pose covariance every this many nodes (0: never)");
    v.Group("camera", camera);
  }

  bool IsValid(std::string* error) const;
};

// What the fused estimator saw, beyond EstimatorHealth's totals.
struct FusedLegImuHealth {
  size_t imu_duplicates = 0;
  size_t imu_out_of_order = 0;
  size_t imu_non_finite = 0;
  size_t imu_gaps = 0;
  size_t joint_rejected = 0;
  size_t encoder_jumps = 0;
  size_t slips_released = 0;
  size_t solves = 0;
  size_t solver_time_limit_hits = 0;
  size_t unusable_solves = 0;
};

class FusedLegImuEstimator : public Estimator {
 public:
  explicit FusedLegImuEstimator(const FusedLegImuOptions& options = {});

  void Initialize(const EstimatorSetup& setup) override;
  void Add(const Measurement& measurement) override;
  void Finish() override;
  const std::vector<StampedPose>& trajectory() const override { return trajectory_; }
  const EstimatorHealth& health() const override { return health_; }
  const std::vector<ContactDecision>* contact_decisions() const override { return &contacts_; }
  // The footholds released as slipped (slip_release_sigma).
  const std::vector<SlipDecision>* slip_decisions() const override { return &legs_.slips(); }
  // The newest node's pose covariance every covariance_every_nodes nodes (window mode).
  const std::vector<StampedPoseCovariance>* pose_covariances() const override { return &covariances_; }
  // With the camera: T_b_c and td over the run, and the markers at the end.
  const std::vector<CameraCalibrationEstimate>* camera_calibrations() const override {
    return camera_.enabled() ? &camera_.calibrations() : nullptr;
  }
  const std::vector<MarkerEstimate>* marker_estimates() const override {
    return camera_.enabled() ? &camera_.markers() : nullptr;
  }
  const std::vector<int64_t>* marker_observation_times() const override {
    return camera_.enabled() ? &camera_.observation_times() : nullptr;
  }
  const CameraFrontEnd& camera() const { return camera_; }

  // --- Embeddable API -------------------------------------------------------------------
  bool initialized() const { return smoother_ && smoother_->initialized(); }
  // The newest node's state (after its solve).
  NodeState latest_node() const { return smoother_->newest(); }
  // The latest output pose (IMU-propagated beyond the newest node), at the last joint tick.
  const StampedPose& latest_pose() const { return trajectory_.back(); }
  // The state at the newest IMU sample: the newest node propagated through the samples
  // integrated since (between solves, at the IMU rate). The newest node itself during an
  // IMU gap.
  NodeState ImuRateState() const;
  // Marginal covariance of the newest node's pose (computed now).
  std::optional<Matrix6d> LatestPoseCovariance() {
    return initialized() ? smoother_->NewestPoseCovariance() : std::nullopt;
  }
  const SlidingWindowSmoother* smoother() const { return smoother_.get(); }
  const std::vector<StampedPoseCovariance>& covariances() const { return covariances_; }
  const FusedLegImuHealth& fused_health() const { return fused_health_; }
  // The contact detector's belief after the latest joint tick (which feet are in stance).
  const ContactEstimate& contact_estimate() const { return legs_.contact_estimate(); }
  // Wall time of every window solve (Ceres + marginalisation) [s], for latency statistics.
  const std::vector<double>& solve_times_s() const { return solve_times_s_; }
  const FusedLegImuOptions& options() const { return options_; }

 private:
  void ProcessTick(const JointSample& joints);
  void StartGraph(int64_t t_ns, const Eigen::VectorXd& q);
  void MakeNode(const LegFrontEnd::Tick& tick);
  void Note(const std::string& note) { health_.Note(note); }
  // Copies the front ends' counts into fused_health_ (which counts the solves itself).
  void SyncHealth();

  FusedLegImuOptions options_;
  // The front ends own the losses of their factors, so they are declared before (and
  // outlive) the smoother.
  ImuFrontEnd imu_;
  LegFrontEnd legs_;
  CameraFrontEnd camera_;
  std::unique_ptr<SlidingWindowSmoother> smoother_;  // made in Initialize (IMU noise from calibration)
  StampedPose initial_pose_;
  int64_t last_node_t_ns_ = 0;
  int nodes_since_covariance_ = 0;

  std::vector<StampedPose> trajectory_;
  std::vector<ContactDecision> contacts_;
  std::vector<StampedPoseCovariance> covariances_;
  std::vector<double> solve_times_s_;
  EstimatorHealth health_;
  FusedLegImuHealth fused_health_;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_FUSED_LEG_IMU_ESTIMATOR_H_
