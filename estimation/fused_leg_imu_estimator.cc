#include "estimation/fused_leg_imu_estimator.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace freedog {
namespace {

// Appends to an output history, or keeps only the newest entry when the history is off.
template <typename T>
void Record(std::vector<T>* history, T entry, bool keep_history) {
  if (!keep_history) history->clear();
  history->push_back(std::move(entry));
}

std::string Seconds(int64_t t_ns) { return EstimatorHealth::Seconds(t_ns); }

ImuFrontEndOptions ImuOptions(const FusedLegImuOptions& o) {
  ImuFrontEndOptions imu;
  imu.use_imu = o.use_imu;
  imu.use_imu_orientation = o.use_imu_orientation;
  imu.attitude = o.attitude;
  imu.imu_interval_mean = o.imu_interval_mean;
  imu.max_imu_gap_s = o.max_imu_gap_s;
  return imu;
}

LegFrontEndOptions LegOptions(const FusedLegImuOptions& o) {
  LegFrontEndOptions legs;
  legs.leg_noise = o.leg_noise;
  legs.rolling_correction = o.rolling_correction;
  legs.rolling_fraction = o.rolling_fraction;
  legs.contact = o.contact;
  legs.use_foot_force = o.use_foot_force;
  legs.max_force_age_s = o.max_force_age_s;
  legs.max_joint_step_rad = o.max_joint_step_rad;
  legs.correct_encoder_jumps = o.correct_encoder_jumps;
  legs.use_leg_velocity = o.use_leg_velocity;
  legs.leg_velocity = o.leg_velocity;
  legs.leg_velocity_max_step_rad = o.leg_velocity_max_step_rad;
  legs.slip_release_sigma = o.slip_release_sigma;
  legs.loss = o.window.leg_loss;
  legs.loss_scale = o.window.leg_loss_scale;
  legs.flank_tracking = o.flank_tracking;
  legs.learn_backlash = o.learn_backlash;
  return legs;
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
      !(initial_velocity_sigma_mps > 0.0) || !(initial_gyro_bias_sigma > 0.0) ||
      !(initial_accel_bias_sigma > 0.0))
    return fail("initial sigmas must be > 0");
  if (!(rolling_fraction >= 0.0) || !std::isfinite(rolling_fraction))
    return fail("rolling_fraction must be finite and >= 0");
  if (!(max_imu_gap_s > 0.0) || !(max_joint_step_rad > 0.0) || !(slip_release_sigma > 0.0) ||
      !(max_force_age_s >= 0.0))
    return fail("max_imu_gap_s, max_joint_step_rad, slip_release_sigma must be > 0, max_force_age_s >= 0");
  if (covariance_every_nodes < 0) return fail("covariance_every_nodes must be >= 0");
  if (batch && !record_history) return fail("batch needs record_history (it re-solves every output tick)");
  if (!leg_velocity.IsValid(error) || !camera.IsValid(error)) return false;
  if (!(leg_velocity_max_step_rad > 0.0)) return fail("leg_velocity_max_step_rad must be > 0");
  return true;
}

FusedLegImuEstimator::FusedLegImuEstimator(const FusedLegImuOptions& options)
    : options_(options), imu_(ImuOptions(options)), legs_(LegOptions(options)), camera_(options.camera) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("FusedLegImuOptions: " + error);
}

void FusedLegImuEstimator::Initialize(const EstimatorSetup& setup) {
  if (!setup.robot) throw std::invalid_argument("FusedLegImuEstimator: no robot model");
  if (setup.robot->num_legs() != kOdometryLegs)
    throw std::invalid_argument("FusedLegImuEstimator: needs 4 legs");
  health_ = EstimatorHealth();
  fused_health_ = FusedLegImuHealth();
  legs_.Initialize(setup, &health_);
  camera_.Initialize(setup, &health_);
  camera_.set_record_history(options_.record_history);
  if (options_.use_imu) {
    camera_.SetMotionModel([this](int64_t t_a_ns, const std::vector<int64_t>& times) {
      const std::optional<NodeState> a = smoother_->NodeAt(t_a_ns);
      return a ? imu_.MotionSince(*a, times) : std::nullopt;
    });
  }
  const Eigen::Quaterniond q_b_i =
      setup.calibration.T_b_i ? setup.calibration.T_b_i->rotation.normalized() : setup.robot->T_b_i().q;
  imu_.Reset(q_b_i, AttitudeNoiseOptions::FromCalibration(setup.calibration, options_.attitude), &health_);
  SlidingWindowOptions window = options_.window;
  window.imu = ImuNoiseOptions::FromCalibration(setup.calibration, options_.window.imu);
  // A calibration may state an ideal IMU (zero noise or bias walk); the factors need a
  // finite weight, so such figures are floored (1e-9 is far below any real unit).
  for (double* v : {&window.imu.gyro_noise_density, &window.imu.accel_noise_density,
                    &window.imu.gyro_bias_random_walk, &window.imu.accel_bias_random_walk}) {
    if (std::isfinite(*v) && *v >= 0.0 && *v < 1e-9) *v = 1e-9;
  }
  window.keep_history = options_.batch;
  smoother_ = std::make_unique<SlidingWindowSmoother>(window);
  initial_pose_ = setup.initial_pose;
  trajectory_.clear();
  contacts_.clear();
  covariances_.clear();
  solve_times_s_.clear();
}

void FusedLegImuEstimator::SyncHealth() {
  const ImuFrontEnd::Health& imu = imu_.health();
  fused_health_.imu_duplicates = imu.duplicates;
  fused_health_.imu_out_of_order = imu.out_of_order;
  fused_health_.imu_non_finite = imu.non_finite;
  fused_health_.imu_gaps = imu.gaps;
  const LegFrontEnd::Health& legs = legs_.health();
  fused_health_.joint_rejected = legs.joint_rejected;
  fused_health_.encoder_jumps = legs.encoder_jumps;
  fused_health_.slips_released = legs.slips_released;
}

void FusedLegImuEstimator::Add(const Measurement& measurement) {
  if (!smoother_) throw std::logic_error("FusedLegImuEstimator: Add before Initialize");
  ++health_.measurements;
  const auto process = [this](const JointSample& tick) { ProcessTick(tick); };
  if (const auto* imu = std::get_if<const ImuSample*>(&measurement)) {
    imu_.Add(**imu);
  } else if (const auto* feet = std::get_if<const FootForceSample*>(&measurement)) {
    legs_.AddForce(**feet, process);
  } else if (const auto* joints = std::get_if<const JointSample*>(&measurement)) {
    legs_.AddJoints(**joints, process);
  } else if (const auto* frame = std::get_if<const CameraFrame*>(&measurement)) {
    if (initialized()) camera_.AddFrame(**frame);
  }
  SyncHealth();
}

NodeState FusedLegImuEstimator::ImuRateState() const {
  if (!initialized()) throw std::logic_error("FusedLegImuEstimator::ImuRateState before the first node");
  return imu_.PropagateToNewestSample(smoother_->newest());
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
  legs_.Start(t_ns, q, start.T_w_b, smoother_.get());
  camera_.Start(smoother_.get());
  imu_.AnchorOrientation(t_ns);
  imu_.StartInterval(smoother_->newest(), smoother_->options().imu);
  last_node_t_ns_ = t_ns;
  nodes_since_covariance_ = 0;
  Record(&trajectory_, {t_ns, start.T_w_b.t, start.T_w_b.q}, options_.record_history);
  Record(&contacts_, {t_ns, std::vector<bool>(kOdometryLegs, true)}, options_.record_history);
}

void FusedLegImuEstimator::ProcessTick(const JointSample& joints) {
  const Eigen::VectorXd q = legs_.ReadJoints(joints);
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

  // The contact cues see the fused orientation: the newest node propagated by the IMU.
  const NodeState propagated = imu_.Propagate(smoother_->newest());
  const LegFrontEnd::Tick tick = legs_.Update(joints.t_ns, q, propagated.T_w_b.q, smoother_.get());

  const bool node_due =
      1e-9 * static_cast<double>(joints.t_ns - last_node_t_ns_) >= options_.node_period_s - 1e-4;
  const bool any_usable = std::any_of(tick.usable.begin(), tick.usable.end(), [](bool b) { return b; });
  if (node_due && any_usable) {
    MakeNode(tick);
    const NodeState n = smoother_->newest();
    Record(&trajectory_, {joints.t_ns, n.T_w_b.t, n.T_w_b.q}, options_.record_history);
  } else {
    Record(&trajectory_, {joints.t_ns, propagated.T_w_b.t, propagated.T_w_b.q}, options_.record_history);
  }
  Record(&contacts_, {joints.t_ns, std::vector<bool>(tick.stance.begin(), tick.stance.end())},
         options_.record_history);
}

void FusedLegImuEstimator::MakeNode(const LegFrontEnd::Tick& tick) {
  const int64_t t_ns = tick.t_ns;
  imu_.ExtendTo(t_ns);
  NodeState guess;
  std::shared_ptr<const ImuPreintegration> imu;
  if (imu_.gap_in_interval()) {
    guess = smoother_->newest();  // the legs pull the pose to where it is
    if (options_.use_imu) ++health_.degraded;
  } else {
    guess = imu_.Propagate(smoother_->newest());
    imu = imu_.preintegration();
  }
  guess.t_ns = t_ns;
  // Blocks and factors enter the smoother in this order (node, attitude, then each leg's
  // observations), which the solve's floating-point result depends on.
  smoother_->AddNode(guess, imu);
  imu_.AddRelativeAttitude(t_ns, last_node_t_ns_, smoother_.get());
  legs_.ObserveNode(tick, guess.T_w_b, imu_.RecentGyro(), smoother_.get());
  camera_.ObserveWindow(smoother_.get());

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
  legs_.ReleaseSlips(t_ns, smoother_.get());
  camera_.AfterSolve(t_ns, smoother_.get());

  if (options_.covariance_every_nodes > 0 && !options_.batch &&
      ++nodes_since_covariance_ >= options_.covariance_every_nodes) {
    nodes_since_covariance_ = 0;
    if (const std::optional<Matrix6d> C = smoother_->NewestPoseCovariance()) {
      const NodeState n = smoother_->newest();
      Record(&covariances_, {t_ns, n.T_w_b.t, n.T_w_b.q, *C}, options_.record_history);
    }
  }
  imu_.StartInterval(smoother_->newest(), smoother_->options().imu);
  last_node_t_ns_ = t_ns;
}

void FusedLegImuEstimator::Finish() {
  legs_.Flush([this](const JointSample& tick) { ProcessTick(tick); });
  SyncHealth();
  if (!initialized()) return;
  // A closing node at the last tick, so the run ends on a solved state.
  if (const std::optional<LegFrontEnd::Tick> last = legs_.LastTick(); last && last->t_ns > last_node_t_ns_) {
    MakeNode(*last);
    const NodeState n = smoother_->newest();
    trajectory_.back() = {last->t_ns, n.T_w_b.t, n.T_w_b.q};
  }
  SyncHealth();
  if (options_.batch) {
    camera_.ReleaseHolds(smoother_.get());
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
  camera_.Finish(last_node_t_ns_, smoother_.get());
  const FusedLegImuHealth& h = fused_health_;
  std::ostringstream summary;
  summary << "fused: " << h.solves << " solves, " << h.solver_time_limit_hits << " at the time budget, "
          << h.imu_gaps << " IMU gaps, " << h.imu_duplicates << " duplicate and " << h.imu_out_of_order
          << " out-of-order IMU samples, " << h.imu_non_finite << " non-finite, " << h.joint_rejected
          << " joint samples rejected, " << h.encoder_jumps << " encoder jumps, " << h.slips_released
          << " footholds released as slipped";
  // The totals always make the report, even when the first kMaxNotes notes filled it.
  health_.notes.push_back(summary.str());
  if (camera_.enabled()) {
    const CameraFrontEnd::Health& c = camera_.health();
    std::ostringstream camera;
    camera << "camera: " << c.frames << " frames (" << c.stale << " stale, " << c.out_of_order
           << " out of order, " << c.unreadable << " unreadable, " << c.too_late << " too late), "
           << c.frames_with_markers << " with markers, " << c.detections << " detections, " << c.observations
           << " observations, " << c.gated << " gated out, " << c.rejected_pnp << " failed PnP, "
           << c.markers_initialised << " markers initialised; " << c.excitation_tests
           << " excitation tests (T_b_c held in " << c.extrinsic_held_tests << ", td in " << c.td_held_tests
           << "); detection "
           << (c.frames_detected == 0 ? 0.0
                                      : 1e3 * c.detection_time_s / static_cast<double>(c.frames_detected))
           << " ms per frame";
    health_.notes.push_back(camera.str());
  }
}

}  // namespace freedog
