#include "estimation/camera_front_end.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "estimation/marginalization.h"
#include "estimation/prior_factors.h"
#include "vision/apriltag_detector.h"
#include "vision/color_band_detector.h"
#include "vision/marker_pose.h"

namespace freedog {
namespace {

std::string Seconds(int64_t t_ns) { return EstimatorHealth::Seconds(t_ns); }

constexpr int64_t kCalibrationHistoryNs = 1000000000;  // one calibration entry a second

// A Gaussian prior on a scalar block: r = (x - x0) / sigma.
class ScalarPrior final : public ceres::SizedCostFunction<1, 1> {
 public:
  ScalarPrior(double x0, double sigma) : x0_(x0), sigma_(sigma) {}
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    r[0] = (x[0][0] - x0_) / sigma_;
    if (J && J[0]) J[0][0] = 1.0 / sigma_;
    return true;
  }

 private:
  double x0_, sigma_;
};

// The pose (block) at fraction s between two pose blocks.
Rigid3d InterpolatedPose(const SlidingWindowSmoother::PoseBracket& b, int64_t t_ns) {
  const double s = static_cast<double>(t_ns - b.t_a_ns) / static_cast<double>(b.t_b_ns - b.t_a_ns);
  return Interpolate(PoseFromBlock(b.pose_a), PoseFromBlock(b.pose_b), s);
}

// The information of rows [start, start + size) after the other rows are eliminated,
// scaled by `sigma` (an eigenvalue >= 1: that direction resolved to sigma or better).
Eigen::MatrixXd ScaledBlockInformation(const Eigen::MatrixXd& info, int start, int size,
                                       const Eigen::VectorXd& sigma) {
  return sigma.asDiagonal() * InformationOnRows(info, start, size) * sigma.asDiagonal();
}

}  // namespace

bool CameraFrontEndOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (!(corner_sigma_px > 0.0) || !(loss_scale > 0.0))
    return fail("corner_sigma_px and loss_scale must be > 0");
  if (!(gate_position_m > 0.0) || !(gate_rotation_rad > 0.0)) return fail("the gates must be > 0");
  if (min_corners < 4) return fail("min_corners must be >= 4 (PnP)");
  if (!(max_pnp_rms_px > 0.0)) return fail("max_pnp_rms_px must be > 0");
  if (!(stale_memory_s > 0.0) || !std::isfinite(stale_memory_s)) return fail("stale_memory_s must be > 0");
  if (!(extrinsic_position_sigma_m > 0.0) || !(extrinsic_rotation_sigma_rad > 0.0) || !(td_sigma_s > 0.0))
    return fail("the calibration prior sigmas must be > 0");
  if (excitation_every_nodes < 0 || covariance_every_nodes < 0)
    return fail("excitation_every_nodes and covariance_every_nodes must be >= 0");
  if (!(excitation_horizon_s > 0.0)) return fail("excitation_horizon_s must be > 0");
  if (!(excitation_min_rotation_rad >= 0.0) || !(excitation_min_translation_m >= 0.0))
    return fail("the excitation motion thresholds must be >= 0");
  if (!(excitation_position_sigma_m > 0.0) || !(excitation_rotation_sigma_rad > 0.0) ||
      !(excitation_td_sigma_s > 0.0))
    return fail("the excitation sigmas must be > 0");
  return true;
}

CameraFrontEnd::CameraFrontEnd(const CameraFrontEndOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("CameraFrontEndOptions: " + error);
}

void CameraFrontEnd::Initialize(const EstimatorSetup& setup, EstimatorHealth* health) {
  health_note_ = health;
  run_ = Run();
  detectors_.clear();
  if (!options_.enabled) return;
  const Calibration& cal = setup.calibration;
  if (!cal.camera || !cal.T_b_c || !cal.td_s)
    throw std::invalid_argument("camera front end: calibration.yaml has no camera (intrinsics, T_b_c, td_s)");
  if (!setup.load_image && !setup.frame_detections)
    throw std::invalid_argument("camera front end: no image source (load_image or frame_detections)");
  if (!setup.markers)
    throw std::invalid_argument("camera front end: no markers.yaml (the markers to look for)");
  map_ = setup.markers;
  load_image_ = setup.load_image;
  frame_detections_ = setup.frame_detections;
  camera_ = FromIntrinsics(*cal.camera);
  if (!map_->color_band_library.markers.empty()) {
    detectors_.push_back(
        std::make_unique<ColorBandDetector>(map_->color_band_library, ColorBandDetectorOptions(), camera_));
  }
  for (const std::string& family : map_->apriltag_families) {
    AprilTagDetectorOptions o;
    o.tag_size = map_->apriltag_size_m;
    const std::optional<AprilTagFamily> f = AprilTagFamilyFromName(family);
    if (!f)
      throw std::invalid_argument("camera front end: markers.yaml names an unknown AprilTag family '" +
                                  family + "'");
    o.family = *f;
    detectors_.push_back(std::make_unique<AprilTagDetector>(o));
  }
  if (detectors_.empty())
    throw std::invalid_argument("camera front end: markers.yaml lists no marker to detect");

  T_b_c_start_.q = cal.T_b_c->rotation.normalized();
  T_b_c_start_.t = cal.T_b_c->translation;
  td_start_s_ = *cal.td_s;
  SetPoseBlock(T_b_c_start_, T_b_c_.data());
  td_s_ = td_start_s_;
  // The prior's sigma: calibration.yaml's sigma map where it states one (freedog-calibrate all
  // writes it), else the options' rough guess.
  const auto sigma = [&](const char* key, double fallback) {
    const auto it = cal.sigma.find(key);
    return it != cal.sigma.end() && it->second > 0.0 ? it->second : fallback;
  };
  extrinsic_sigma_ << sigma("T_b_c_x", options_.extrinsic_position_sigma_m),
      sigma("T_b_c_y", options_.extrinsic_position_sigma_m),
      sigma("T_b_c_z", options_.extrinsic_position_sigma_m),
      sigma("T_b_c_rx", options_.extrinsic_rotation_sigma_rad),
      sigma("T_b_c_ry", options_.extrinsic_rotation_sigma_rad),
      sigma("T_b_c_rz", options_.extrinsic_rotation_sigma_rad);
  td_sigma_s_ = sigma("td_s", options_.td_sigma_s);
  if (options_.use_surveyed_poses) {
    for (const MapLandmark& m : map_->landmarks) {
      auto l = std::make_unique<Landmark>();
      l->family = m.family;
      l->id = m.id;
      SetPoseBlock(Rigid3d(m.T_w_m.rotation.normalized(), m.T_w_m.translation), l->pose.data());
      l->surveyed = true;
      run_.landmarks.push_back(std::move(l));
    }
  }
}

void CameraFrontEnd::Start(SlidingWindowSmoother* smoother) {
  if (!options_.enabled) return;
  // The calibration blocks and their prior. The translation prior is in the manifold's
  // [dp; dphi] tangent: dp in B, dphi about C's axes (the sigma map's convention is about
  // B's: the difference is a rotation of the sigmas, negligible for a near-isotropic prior).
  smoother->AddStaticBlock(T_b_c_.data(), kPoseSize, &pose_manifold_);
  smoother->AddStaticBlock(&td_s_, 1);
  Matrix6d L = Matrix6d::Zero();
  L.diagonal() = extrinsic_sigma_.cwiseInverse();
  smoother->AddFactor(MakePosePriorFactor(T_b_c_start_, L), nullptr, {T_b_c_.data()});
  smoother->AddFactor(new ScalarPrior(td_start_s_, td_sigma_s_), nullptr, {&td_s_});
  // Estimated until the first excitation test: held from the start, the first window's
  // observations would enter the marginal prior linearised at the starting values (2 cm, 3 deg
  // and 40 ms off), and td then crept back at 0.5 ms/s (CameraFrontEndTest's sway).
  run_.extrinsic_held = !options_.estimate_extrinsic;
  run_.td_held = !options_.estimate_td;
  smoother->SetStaticBlockConstant(T_b_c_.data(), run_.extrinsic_held);
  smoother->SetStaticBlockConstant(&td_s_, run_.td_held);
  for (const auto& l : run_.landmarks) {
    const MapLandmark* m = map_->Find(l->family, l->id);
    smoother->AddStaticBlock(l->pose.data(), kPoseSize, &pose_manifold_);
    if (m->position_sigma_m > 0.0 && m->rotation_sigma_rad > 0.0) {
      Matrix6d Lm = Matrix6d::Zero();
      Lm.diagonal() << Eigen::Vector3d::Constant(1.0 / m->position_sigma_m),
          Eigen::Vector3d::Constant(1.0 / m->rotation_sigma_rad);
      smoother->AddFactor(MakePosePriorFactor(PoseFromBlock(l->pose.data()), Lm), nullptr, {l->pose.data()});
    } else {
      smoother->SetStaticBlockConstant(l->pose.data(), true);  // exact
    }
  }
}

void CameraFrontEnd::AddFrame(const CameraFrame& frame) {
  if (!options_.enabled) return;
  if (IsStale(frame.t_ns, frame.file)) return;
  if (frame_detections_) {
    Queue(frame.t_ns, frame_detections_(frame));
    return;
  }
  const auto start = std::chrono::steady_clock::now();
  const cv::Mat image = load_image_(frame);
  std::vector<MarkerDetection> detections;
  if (image.empty()) {
    if (run_.health.unreadable++ == 0) Note("camera frame " + frame.file + " could not be read: skipped");
  } else {
    for (const auto& detector : detectors_) {
      std::vector<MarkerDetection> found = detector->Detect(image);
      for (MarkerDetection& d : found) detections.push_back(std::move(d));
    }
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run_.health.detection_time_s += elapsed;
  ++run_.health.frames_detected;
  if (!record_history_) run_.detection_times_s.clear();
  run_.detection_times_s.push_back(elapsed);
  Queue(frame.t_ns, std::move(detections));
}

void CameraFrontEnd::AddDetections(int64_t t_stamp_ns, std::vector<MarkerDetection> detections,
                                   const std::string& source) {
  if (!options_.enabled || IsStale(t_stamp_ns, source)) return;
  Queue(t_stamp_ns, std::move(detections));
}

bool CameraFrontEnd::IsStale(int64_t t_stamp_ns, const std::string& source) {
  ++run_.health.frames;
  std::set<int64_t>& taken = run_.taken_stamps;
  const int64_t memory_ns = std::llround(options_.stale_memory_s * 1e9);
  const bool newest = taken.empty() || t_stamp_ns > *taken.rbegin();
  if (!newest) {
    const bool remembered = t_stamp_ns >= *taken.rbegin() - memory_ns;
    if (!remembered || taken.count(t_stamp_ns) > 0) {
      if (run_.health.stale++ == 0)
        Note("camera frame " + source + " stamped " + Seconds(t_stamp_ns) +
             (remembered ? " repeats a frame already taken: a re-delivered stale frame, dropped"
                         : " is older than the stamps remembered (stale_memory_s): dropped as stale") +
             " (later ones counted only)");
      return true;
    }
    if (run_.health.out_of_order++ == 0)
      Note("camera frame " + source + " stamped " + Seconds(t_stamp_ns) +
           " arrived after the frame stamped " + Seconds(*taken.rbegin()) +
           ": used in its place (later ones counted only)");
  }
  taken.insert(t_stamp_ns);
  // Forget what is older than the memory behind the newest (the set stays a few dozen long).
  taken.erase(taken.begin(), taken.lower_bound(*taken.rbegin() - memory_ns));
  return false;
}

void CameraFrontEnd::Queue(int64_t t_stamp_ns, std::vector<MarkerDetection> detections) {
  if (detections.empty()) return;
  ++run_.health.frames_with_markers;
  // In stamp order, so a late frame waits (or is observed) in its place in time.
  const auto after = std::upper_bound(run_.pending.begin(), run_.pending.end(), t_stamp_ns,
                                      [](int64_t t, const PendingFrame& f) { return t < f.t_stamp_ns; });
  run_.pending.insert(after, {t_stamp_ns, std::move(detections)});
}

CameraFrontEnd::Landmark* CameraFrontEnd::FindLandmark(const std::string& family, int id) {
  for (const auto& l : run_.landmarks) {
    if (l->family == family && l->id == id) return l.get();
  }
  return nullptr;
}

const ceres::LossFunction* CameraFrontEnd::LossFor(int num_residuals) {
  std::unique_ptr<ceres::LossFunction>& loss = losses_[num_residuals];
  if (!loss) loss = std::make_unique<ceres::CauchyLoss>(options_.loss_scale * std::sqrt(num_residuals));
  return loss.get();
}

void CameraFrontEnd::ObserveWindow(SlidingWindowSmoother* smoother) {
  if (!options_.enabled) return;
  while (!run_.pending.empty()) {
    const int64_t t_true = CameraTrueTimeNs(run_.pending.front().t_stamp_ns, td_s_);
    if (t_true < smoother->oldest_t_ns()) {
      if (run_.health.too_late++ == 0)
        Note("camera frame stamped " + Seconds(run_.pending.front().t_stamp_ns) +
             " arrived after its time left the window: dropped (later ones counted only)");
      run_.pending.pop_front();
      continue;
    }
    if (t_true > smoother->newest().t_ns) break;  // waits for a later node
    Observe(run_.pending.front(), smoother);
    run_.pending.pop_front();
  }
}

void CameraFrontEnd::Observe(const PendingFrame& frame, SlidingWindowSmoother* smoother) {
  const int64_t t_true = CameraTrueTimeNs(frame.t_stamp_ns, td_s_);
  const std::optional<SlidingWindowSmoother::PoseBracket> bracket = smoother->Bracket(t_true);
  if (!bracket) return;
  const Rigid3d T_w_c = InterpolatedPose(*bracket, t_true) * PoseFromBlock(T_b_c_.data());
  MarkerPoseOptions pnp;
  pnp.corner_sigma_px = options_.corner_sigma_px;
  for (const MarkerDetection& d : frame.detections) {
    ++run_.health.detections;
    Landmark* l = FindLandmark(d.family, d.id);
    if (!l && options_.use_surveyed_poses && !map_->landmarks.empty() && !map_->Find(d.family, d.id)) {
      // A surveyed map that does not list the marker: estimated like any unknown one.
      ++run_.health.unknown_ids;
    }
    if (static_cast<int>(d.corners.size()) < options_.min_corners) {
      ++run_.health.rejected_pnp;
      continue;
    }
    const MarkerPose pose = EstimateMarkerPose(d, camera_, pnp);
    if (!pose.ok || pose.rms_reprojection_px > options_.max_pnp_rms_px) {
      ++run_.health.rejected_pnp;
      continue;
    }
    if (l) {
      // The gate: where the estimate says the marker is, in the camera.
      const Rigid3d predicted = T_w_c.Inverse() * PoseFromBlock(l->pose.data());
      const double dp = (predicted.t - pose.T_c_marker.t).norm();
      const double dr = predicted.q.angularDistance(pose.T_c_marker.q);
      if (dp > options_.gate_position_m || dr > options_.gate_rotation_rad) {
        if (run_.health.gated++ < 3)
          Note("marker " + d.family + " " + std::to_string(d.id) + " at " + Seconds(frame.t_stamp_ns) +
               " is " + std::to_string(dp) + " m / " + std::to_string(dr) +
               " rad from where the estimate puts it: gated out");
        continue;
      }
    } else {
      // First sight of an unsurveyed marker: its PnP pose through the current estimate.
      auto created = std::make_unique<Landmark>();
      created->family = d.family;
      created->id = d.id;
      SetPoseBlock(T_w_c * pose.T_c_marker, created->pose.data());
      l = created.get();
      run_.landmarks.push_back(std::move(created));
      smoother->AddStaticBlock(l->pose.data(), kPoseSize, &pose_manifold_);
      ++run_.health.markers_initialised;
    }
    TargetPointsMeasurement m;
    m.t_stamp_minus_t_a_s = 1e-9 * static_cast<double>(frame.t_stamp_ns - bracket->t_a_ns);
    m.t_b_minus_t_a_s = 1e-9 * static_cast<double>(bracket->t_b_ns - bracket->t_a_ns);
    m.p_t = d.corners_marker;
    for (const cv::Point2f& c : d.corners) m.pixels.emplace_back(c.x, c.y);
    m.sigma_px = options_.corner_sigma_px;
    if (options_.use_detector_covariance && d.corner_covariances.size() == d.corners.size()) {
      // The detector's covariance of each corner plus what no single image shows (the floor).
      const Eigen::Matrix2d floor =
          Eigen::Matrix2d::Identity() * options_.corner_sigma_px * options_.corner_sigma_px;
      for (const Eigen::Matrix2d& C : d.corner_covariances)
        m.sqrt_information.push_back(TargetPointsMeasurement::SqrtInformation(C + floor));
    }
    CorrectInsideBracket(*bracket, t_true, &m);
    const int residuals = 2 * static_cast<int>(m.pixels.size());
    if (smoother->IsStaticBlockConstant(l->pose.data())) {
      // A marker known exactly: its pose is a constant of the factor (fewer derivatives).
      smoother->AddFactor(MakeMarkerPointsFactor(m, camera_, PoseFromBlock(l->pose.data())),
                          LossFor(residuals), {bracket->pose_a, bracket->pose_b, T_b_c_.data(), &td_s_});
    } else {
      smoother->AddFactor(MakeMarkerPointsFactor(m, camera_), LossFor(residuals),
                          {bracket->pose_a, bracket->pose_b, T_b_c_.data(), &td_s_, l->pose.data()});
    }
    ++l->observations;
    ++run_.health.observations;
    // Kept sorted (a late frame's time goes in its place).
    std::vector<int64_t>& times = run_.observation_times;
    if (!record_history_) times.clear();
    const auto at = std::lower_bound(times.begin(), times.end(), t_true);
    if (at == times.end() || *at != t_true) times.insert(at, t_true);
  }
}

void CameraFrontEnd::CorrectInsideBracket(const SlidingWindowSmoother::PoseBracket& bracket, int64_t t_true,
                                          TargetPointsMeasurement* m) {
  if (!motion_) return;
  // C(s) = chord(s)^-1 T(s) of the IMU's own trajectory from node a: velocity and bias errors
  // bend it only at second order, and its chord takes the linear part, so C is the curvature
  // the nodes' chord cannot show. Linearised about s0 over +-5 ms (kept inside the bracket).
  const int64_t span = bracket.t_b_ns - bracket.t_a_ns;
  const int64_t h = std::min<int64_t>(5000000, span / 4);
  const int64_t t0 = std::clamp(t_true, bracket.t_a_ns + h, bracket.t_b_ns - h);
  const std::optional<std::vector<Rigid3d>> T = motion_(bracket.t_a_ns, {t0 - h, t0, t0 + h, bracket.t_b_ns});
  if (!T) {
    ++run_.health.uncorrected;
    return;
  }
  const auto C = [&](int k, int64_t t) {
    const double s = static_cast<double>(t - bracket.t_a_ns) / static_cast<double>(span);
    return Interpolate(Rigid3d(), (*T)[3], s).Inverse() * (*T)[k];
  };
  const Rigid3d c_minus = C(0, t0 - h), c0 = C(1, t0), c_plus = C(2, t0 + h);
  const double ds = 2.0 * static_cast<double>(h) / static_cast<double>(span);
  m->correction_s0 = static_cast<double>(t0 - bracket.t_a_ns) / static_cast<double>(span);
  m->correction_q0 = c0.q;
  m->correction_p0 = c0.t;
  const Eigen::AngleAxisd plus(c0.q.conjugate() * c_plus.q), minus(c0.q.conjugate() * c_minus.q);
  m->correction_w_rate = (plus.angle() * plus.axis() - minus.angle() * minus.axis()) / ds;
  m->correction_p_rate = (c_plus.t - c_minus.t) / ds;
}

void CameraFrontEnd::AfterSolve(int64_t t_ns, SlidingWindowSmoother* smoother) {
  if (!options_.enabled) return;
  if (options_.excitation_every_nodes > 0 && (options_.estimate_extrinsic || options_.estimate_td) &&
      ++run_.nodes_since_test >= options_.excitation_every_nodes) {
    run_.nodes_since_test = 0;
    if (const std::optional<Eigen::MatrixXd> window =
            smoother->RecentStaticInformation({T_b_c_.data(), &td_s_})) {
      ++run_.health.excitation_tests;
      // The disjoint windows of the horizon carry independent information: it adds.
      run_.recent_information.emplace_back(t_ns, *window);
      while (1e-9 * static_cast<double>(t_ns - run_.recent_information.front().first) >=
             options_.excitation_horizon_s - 1e-6)
        run_.recent_information.pop_front();
      Eigen::MatrixXd info = Eigen::MatrixXd::Zero(7, 7);
      for (const auto& [t, w] : run_.recent_information) info += w;
      Eigen::VectorXd sigma_extrinsic(6);
      sigma_extrinsic << Eigen::Vector3d::Constant(options_.excitation_position_sigma_m),
          Eigen::Vector3d::Constant(options_.excitation_rotation_sigma_rad);
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> extrinsic(
          ScaledBlockInformation(info, 0, 6, sigma_extrinsic));
      const double lt = ScaledBlockInformation(
          info, 6, 1, Eigen::VectorXd::Constant(1, options_.excitation_td_sigma_s))(0, 0);
      // The window's own motion, oldest node to newest.
      bool moved = false;
      if (const std::optional<NodeState> oldest = smoother->NodeAt(smoother->oldest_t_ns())) {
        const Rigid3d delta = oldest->T_w_b.Inverse() * smoother->newest().T_w_b;
        moved =
            Eigen::Quaterniond::Identity().angularDistance(delta.q) >= options_.excitation_min_rotation_rad ||
            delta.t.norm() >= options_.excitation_min_translation_m;
      }
      // T_b_c: the directions resolved are estimated, the others held along them alone.
      int weak = 0;
      for (int i = 0; i < 6; ++i) weak += extrinsic.eigenvalues()(i) < 1.0 ? 1 : 0;
      if (!options_.estimate_extrinsic || !moved) weak = 6;
      smoother->RemoveFactor(run_.hold_factor);
      run_.hold_factor = -1;
      if (weak > 0 && weak < 6) {
        // Rows u_i^T D^-1 for the weak eigenvectors u_i (scaled coordinates), held to 1e-4 of
        // the excitation sigma: stiff, yet far from the solver's round-off.
        Matrix6d L = Matrix6d::Zero();
        for (int i = 0; i < weak; ++i)
          L.row(i) = (extrinsic.eigenvectors().col(i).cwiseQuotient(sigma_extrinsic)).transpose() * 1e4;
        run_.hold_factor = smoother->AddFactor(MakePosePriorFactor(PoseFromBlock(T_b_c_.data()), L), nullptr,
                                               {T_b_c_.data()});
      }
      const bool hold_extrinsic = weak == 6;
      const bool hold_td = !options_.estimate_td || !moved || lt < 1.0;
      if (hold_extrinsic != run_.extrinsic_held || weak != run_.extrinsic_held_directions ||
          hold_td != run_.td_held) {
        Note(Seconds(t_ns) + ": camera calibration T_b_c " +
             (hold_extrinsic ? std::string("held")
              : weak > 0     ? std::to_string(weak) + " of 6 directions held"
                             : std::string("estimated")) +
             ", td " + (hold_td ? "held" : "estimated") + " (excitation test)");
      }
      run_.extrinsic_held = hold_extrinsic;
      run_.extrinsic_held_directions = weak;
      run_.td_held = hold_td;
      if (run_.extrinsic_held) ++run_.health.extrinsic_held_tests;
      if (weak > 0 && weak < 6) ++run_.health.extrinsic_partial_tests;
      if (run_.td_held) ++run_.health.td_held_tests;
      smoother->SetStaticBlockConstant(T_b_c_.data(), run_.extrinsic_held);
      smoother->SetStaticBlockConstant(&td_s_, run_.td_held);
    }
  }
  const bool covariance =
      options_.covariance_every_nodes > 0 && ++run_.nodes_since_covariance >= options_.covariance_every_nodes;
  if (covariance) run_.nodes_since_covariance = 0;
  RecordCalibration(t_ns, smoother, covariance);
}

CameraCalibrationEstimate CameraFrontEnd::CurrentCalibration(int64_t t_ns) const {
  CameraCalibrationEstimate e;
  e.t_ns = t_ns;
  const Rigid3d T = PoseFromBlock(T_b_c_.data());
  e.p_b_c = T.t;
  e.q_b_c = T.q;
  e.td_s = td_s_;
  e.extrinsic_held = run_.extrinsic_held;
  e.td_held = run_.td_held;
  return e;
}

void CameraFrontEnd::RecordCalibration(int64_t t_ns, SlidingWindowSmoother* smoother, bool with_covariance) {
  CameraCalibrationEstimate e = CurrentCalibration(t_ns);
  if (with_covariance) {
    // The covariance of what is estimated: a held block keeps its information in the prior,
    // so both are freed for the moment, and the partial hold (no information) is left out.
    const bool held_e = smoother->IsStaticBlockConstant(T_b_c_.data());
    const bool held_t = smoother->IsStaticBlockConstant(&td_s_);
    smoother->SetStaticBlockConstant(T_b_c_.data(), false);
    smoother->SetStaticBlockConstant(&td_s_, false);
    if (const std::optional<Eigen::MatrixXd> C =
            smoother->StaticBlockCovariance({T_b_c_.data(), &td_s_}, {run_.hold_factor}))
      e.covariance = *C;
    smoother->SetStaticBlockConstant(T_b_c_.data(), held_e);
    smoother->SetStaticBlockConstant(&td_s_, held_t);
  }
  // The history: an entry a second and at each covariance (kept), then the newest, which the
  // next calls replace until the next entry is due. Without history only the newest.
  if (!record_history_) {
    run_.calibrations.assign(1, e);
    return;
  }
  if (run_.calibrations.empty() || with_covariance ||
      t_ns - run_.last_kept_calibration_ns >= kCalibrationHistoryNs) {
    if (run_.newest_slot) run_.calibrations.pop_back();
    run_.calibrations.push_back(e);
    run_.last_kept_calibration_ns = t_ns;
    run_.newest_slot = false;
  } else if (run_.newest_slot) {
    run_.calibrations.back() = e;
  } else {
    run_.calibrations.push_back(e);
    run_.newest_slot = true;
  }
}

void CameraFrontEnd::ReleaseHolds(SlidingWindowSmoother* smoother) {
  if (!options_.enabled) return;
  smoother->RemoveFactor(run_.hold_factor);
  run_.hold_factor = -1;
  run_.extrinsic_held = !options_.estimate_extrinsic;
  run_.td_held = !options_.estimate_td;
  run_.extrinsic_held_directions = 0;
  smoother->SetStaticBlockConstant(T_b_c_.data(), run_.extrinsic_held);
  smoother->SetStaticBlockConstant(&td_s_, run_.td_held);
}

void CameraFrontEnd::Finish(int64_t t_ns, SlidingWindowSmoother* smoother) {
  if (!options_.enabled) return;
  RecordCalibration(t_ns, smoother, true);
  run_.marker_estimates.clear();
  for (const auto& l : run_.landmarks) {
    MarkerEstimate m;
    m.family = l->family;
    m.id = l->id;
    const Rigid3d T = PoseFromBlock(l->pose.data());
    m.p_w_m = T.t;
    m.q_w_m = T.q;
    m.surveyed = l->surveyed;
    m.observations = l->observations;
    if (l->observations > 0 && !smoother->IsStaticBlockConstant(l->pose.data())) {
      if (const std::optional<Eigen::MatrixXd> C = smoother->StaticBlockCovariance({l->pose.data()}))
        m.covariance = *C;
    }
    run_.marker_estimates.push_back(m);
  }
}

}  // namespace freedog
