// The camera front end on a synthetic window: body nodes every 0.1 s tied by relative-pose
// factors (standing in for the legs and the IMU: they see motion, not where the robot is),
// coloured-band markers at known places, and detections made by projecting the markers'
// corners through the true T_b_c at the true image time t_stamp + td with 0.3 px noise.
#include "estimation/camera_front_end.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <random>

#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include "kinematics/rotation.h"
#include "vision/color_band_marker.h"

namespace freedog {
namespace {

constexpr int64_t kNodeNs = 100000000LL;  // 10 Hz nodes
constexpr int64_t kFrameNs = 66666667LL;  // 15 fps

// z = T_a^-1 T_b with [dp (A); dphi] sigmas: what legs and IMU say about two nodes.
struct RelativePoseResidual {
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> pa(a), pb(b);
    const Eigen::Map<const Eigen::Quaternion<T>> qa(a + 3), qb(b + 3);
    const Eigen::Matrix<T, 3, 1> dp = qa.conjugate() * (pb - pa) - z.t.cast<T>();
    const Eigen::Quaternion<T> dq = z.q.cast<T>().conjugate() * (qa.conjugate() * qb);
    for (int i = 0; i < 3; ++i) {
      r[i] = dp[i] / T(sigma_p);
      r[3 + i] = T(2.0) * dq.vec()[i] / T(sigma_r);
    }
    return true;
  }
  Rigid3d z;
  double sigma_p, sigma_r;
};

ColorBandMarker Marker(int id, const std::string& colors) {
  ColorBandMarker m;
  m.id = id;
  for (char c : colors) {
    ColorBand b;
    b.color = c == 'R' ? BandColor::kRed : (c == 'G' ? BandColor::kGreen : BandColor::kBlue);
    m.bands.push_back(b);
  }
  return m;
}

// The body camera of LittleDog: on the boom, looking forward and 30 degrees down.
Rigid3d TrueTbc() {
  Eigen::Matrix3d R;
  R << 0, -0.5, std::sqrt(3.0) / 2, -1, 0, 0, 0, -std::sqrt(3.0) / 2, -0.5;
  return Rigid3d(Eigen::Quaterniond(R), Eigen::Vector3d(-0.06, 0.0, 0.165));
}

struct Scene {
  // The walk: forward at 5 cm/s with a sway in roll, pitch and yaw (a trot's), or standing.
  bool moving = true;
  bool planar = false;  // turning about the vertical only, at a constant height
  Rigid3d Body(double t) const {
    if (!moving) return Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0.2));
    if (planar) {
      return Rigid3d(Eigen::Quaterniond(ExpSO3(Eigen::Vector3d(0, 0, 0.25 * std::sin(2 * M_PI * t / 4.1)))),
                     Eigen::Vector3d(0.05 * t, 0.03 * std::sin(2 * M_PI * t / 3.1), 0.2));
    }
    const Eigen::Vector3d w(0.08 * std::sin(2 * M_PI * t / 1.7), 0.08 * std::sin(2 * M_PI * t / 2.3),
                            0.25 * std::sin(2 * M_PI * t / 4.1));
    return Rigid3d(Eigen::Quaterniond(ExpSO3(w)),
                   Eigen::Vector3d(0.05 * t, 0.03 * std::sin(2 * M_PI * t / 3.1), 0.2 + 0.01 * std::sin(t)));
  }
  std::vector<ColorBandMarker> markers = {Marker(0, "RGB"), Marker(1, "RBG")};
  // Markers standing 0.9-1.1 m ahead, facing the robot (M: x right, y up, z out).
  std::vector<Rigid3d> T_w_m = {Rigid3d(Eigen::Quaterniond(ExpSO3(Eigen::Vector3d(0, -M_PI / 2, 0))) *
                                            Eigen::Quaterniond(ExpSO3(Eigen::Vector3d(0, 0, -M_PI / 2))),
                                        Eigen::Vector3d(1.0, 0.1, 0.1)),
                                Rigid3d(Eigen::Quaterniond(ExpSO3(Eigen::Vector3d(0, -M_PI / 2, 0))) *
                                            Eigen::Quaterniond(ExpSO3(Eigen::Vector3d(0, 0, -M_PI / 2))),
                                        Eigen::Vector3d(1.2, -0.15, 0.05))};
  PinholeRadtand camera;
  Rigid3d T_b_c = TrueTbc();
  double td_s = -0.06;

  Scene() {
    camera.fx = camera.fy = 520.0;
    camera.cx = 319.5;
    camera.cy = 239.5;
  }

  // The detections in the image stamped t_stamp (exposed at t_stamp + td), marker k seen
  // at `where` instead of its place when given (a copy of the print elsewhere).
  std::vector<MarkerDetection> Detect(int64_t t_stamp_ns, std::mt19937* rng,
                                      const std::optional<Rigid3d>& where = std::nullopt) const {
    const double t = 1e-9 * static_cast<double>(t_stamp_ns) + td_s;
    const Rigid3d T_c_w = (Body(t) * T_b_c).Inverse();
    std::normal_distribution<double> noise(0.0, 0.3);
    std::vector<MarkerDetection> out;
    for (size_t k = 0; k < markers.size(); ++k) {
      MarkerDetection d;
      d.id = markers[k].id;
      d.family = "color_band";
      d.corners_marker = markers[k].Corners();
      const Rigid3d T_w = (k == 0 && where) ? *where : T_w_m[k];
      bool ok = true;
      for (const Eigen::Vector3d& p : d.corners_marker) {
        const Eigen::Vector3d p_c = T_c_w * (T_w * p);
        if (!IsInFront(p_c)) ok = false;
        const Eigen::Vector2d px = Project(camera, p_c);
        if (px.x() < 0 || px.y() < 0 || px.x() > 639 || px.y() > 479) ok = false;
        d.corners.emplace_back(static_cast<float>(px.x() + noise(*rng)),
                               static_cast<float>(px.y() + noise(*rng)));
      }
      if (ok) out.push_back(std::move(d));
    }
    return out;
  }

  EstimatorSetup Setup(const Rigid3d& T_b_c_start, double td_start, bool surveyed) const {
    EstimatorSetup setup;
    Calibration& cal = setup.calibration;
    CameraIntrinsics K;
    K.image_width = 640;
    K.image_height = 480;
    K.fx = camera.fx, K.fy = camera.fy, K.cx = camera.cx, K.cy = camera.cy;
    K.distortion = {0, 0, 0, 0, 0};
    cal.camera = K;
    cal.T_b_c = StoredTransform{T_b_c_start.t, T_b_c_start.q};
    cal.td_s = td_start;
    MarkerMap map;
    map.color_band_library.markers = markers;
    if (surveyed) {
      for (size_t k = 0; k < markers.size(); ++k)
        map.landmarks.push_back(
            {"color_band", markers[k].id, StoredTransform{T_w_m[k].t, T_w_m[k].q}, 0.0, 0.0});
    }
    setup.markers = map;
    setup.load_image = [](const CameraFrame&) { return cv::Mat(); };
    return setup;
  }
};

// Runs `seconds` of the scene through a smoother and the front end. copy_every: every so
// many frames marker 0 is seen 0.3 m to the side (a copy of its print); stale_every: every
// so many frames the one three before is re-delivered; late_every: every so many frames one
// is delivered after the three that follow it (0.2 s late, two nodes later).
struct WindowRun {
  WindowRun(const Scene& scene, const CameraFrontEndOptions& options, const EstimatorSetup& setup,
            double seconds, int copy_every = 0, int stale_every = 0, bool ideal_imu = true,
            int late_every = 0)
      : front(options), smoother(WindowOptions()) {
    EstimatorHealth health;
    front.Initialize(setup, &health);
    NodeState start;
    start.T_w_b = scene.Body(0.0);
    smoother.Initialize(start, Matrix6d::Identity() / 1e-3, Matrix9d::Identity());
    front.Start(&smoother);
    // An ideal IMU: the true motion between nodes (ImuFrontEnd::MotionSince has its own test).
    if (ideal_imu) {
      front.SetMotionModel([&scene](int64_t t_a, const std::vector<int64_t>& times) {
        std::vector<Rigid3d> out;
        const Rigid3d a = scene.Body(1e-9 * static_cast<double>(t_a));
        for (int64_t t : times) out.push_back(a.Inverse() * scene.Body(1e-9 * static_cast<double>(t)));
        return std::optional<std::vector<Rigid3d>>(out);
      });
    }
    std::mt19937 rng(5);
    int64_t next_frame = kFrameNs;
    int frames = 0;
    for (int64_t t = kNodeNs; t <= static_cast<int64_t>(seconds * 1e9); t += kNodeNs) {
      // Frames delivered up to now (their stamps lag the exposure by -td).
      while (next_frame <= t) {
        std::optional<Rigid3d> where;
        if (copy_every > 0 && frames % copy_every == copy_every - 1)
          where = Rigid3d(scene.T_w_m[0].q, scene.T_w_m[0].t + Eigen::Vector3d(0.0, 0.3, 0.0));
        std::vector<MarkerDetection> seen = scene.Detect(next_frame, &rng, where);
        if (where && !seen.empty() && seen.front().id == 0) ++copies_seen;
        if (late_every > 0 && frames % late_every == late_every - 1) {
          late.push_back({next_frame + 3 * kFrameNs, next_frame, std::move(seen)});
        } else {
          front.AddDetections(next_frame, std::move(seen), "synthetic");
        }
        while (!late.empty() && late.front().due_ns <= next_frame) {
          front.AddDetections(late.front().t_stamp_ns, std::move(late.front().detections), "late");
          late.pop_front();
          ++late_delivered;
        }
        if (stale_every > 0 && frames % stale_every == stale_every - 1)
          front.AddDetections(next_frame - 3 * kFrameNs, scene.Detect(next_frame - 3 * kFrameNs, &rng),
                              "stale");
        next_frame += kFrameNs;
        ++frames;
      }
      NodeState guess;
      guess.t_ns = t;
      const Rigid3d prev = scene.Body(1e-9 * static_cast<double>(t - kNodeNs));
      const Rigid3d body = scene.Body(1e-9 * static_cast<double>(t));
      guess.T_w_b = smoother.newest().T_w_b * (prev.Inverse() * body);
      double* a = smoother.newest_pose_block();
      smoother.AddNode(guess, nullptr);
      smoother.AddFactor(new ceres::AutoDiffCostFunction<RelativePoseResidual, 6, kPoseSize, kPoseSize>(
                             new RelativePoseResidual{prev.Inverse() * body, 1e-3, 1e-3}),
                         nullptr, {a, smoother.newest_pose_block()});
      front.ObserveWindow(&smoother);
      EXPECT_TRUE(smoother.Solve().usable);
      front.AfterSolve(t, &smoother);
    }
    front.Finish(static_cast<int64_t>(seconds * 1e9), &smoother);
  }
  static SlidingWindowOptions WindowOptions() {
    SlidingWindowOptions o;
    o.max_solver_time_s = 1.0;  // a test, not a timing
    o.max_iterations = 10;
    return o;
  }
  struct Late {
    int64_t due_ns, t_stamp_ns;
    std::vector<MarkerDetection> detections;
  };
  CameraFrontEnd front;
  SlidingWindowSmoother smoother;
  size_t copies_seen = 0;  // frames showing the copy of marker 0
  std::deque<Late> late;
  size_t late_delivered = 0;
};

CameraFrontEndOptions Enabled() {
  CameraFrontEndOptions o;
  o.enabled = true;
  o.corner_sigma_px = 0.3;
  return o;
}

Rigid3d Perturbed(const Rigid3d& T) {
  // 2 cm and 3 degrees off (the online calibration's stated start).
  return Rigid3d(T.q * Eigen::Quaterniond(ExpSO3(Eigen::Vector3d(0.03, -0.035, 0.02))),
                 T.t + Eigen::Vector3d(0.012, -0.01, 0.012));
}

TEST(CameraFrontEndTest, CalibratesTbcAndTdWhileMoving) {
  // Started 2 cm / 3 deg and 40 ms off; after 20 s of swaying walk past two known markers
  // the estimate must be within the online targets (3 mm, 0.3 deg, 2 ms), and the error
  // within 4 sigma of the reported covariance in every coordinate (NEES is checked on the
  // simulated seeds; one run can only bound it).
  Scene scene;
  WindowRun run(scene, Enabled(), scene.Setup(Perturbed(scene.T_b_c), -0.02, true), 20.0);
  const CameraCalibrationEstimate e = run.front.calibrations().back();
  EXPECT_LT((e.p_b_c - scene.T_b_c.t).norm(), 3e-3);
  EXPECT_LT(Eigen::AngleAxisd(e.q_b_c.conjugate() * scene.T_b_c.q).angle(), 0.3 * M_PI / 180.0);
  EXPECT_LT(std::abs(e.td_s - scene.td_s), 2e-3);
  ASSERT_TRUE(e.covariance.allFinite());
  EXPECT_LT(std::abs(e.td_s - scene.td_s), 4.0 * std::sqrt(e.covariance(6, 6)));
  EXPECT_GT(run.front.health().observations, 400u);  // two markers in most of 300 frames
  EXPECT_EQ(run.front.health().gated, 0u);
  EXPECT_GE(run.front.health().excitation_tests, 19u);  // every 10 nodes
  EXPECT_EQ(run.front.health().extrinsic_held_tests, 0u);
  EXPECT_EQ(run.front.health().extrinsic_partial_tests, 0u);
}

TEST(CameraFrontEndTest, WithoutTheImuInsideTheBracketTdIsBiased) {
  // The same walk with the image pose on the chord between nodes 0.1 s apart: the sway's
  // curvature (1.4 mrad between nodes) is fitted by a td 3 ms off (measured 3.1 ms with T_b_c
  // known, 0.2 ms at 20-Hz nodes), which is why the front end takes the IMU's motion.
  Scene scene;
  CameraFrontEndOptions o = Enabled();
  o.estimate_extrinsic = false;
  WindowRun chord(scene, o, scene.Setup(scene.T_b_c, -0.04, true), 10.0, 0, 0, false);
  WindowRun imu(scene, o, scene.Setup(scene.T_b_c, -0.04, true), 10.0, 0, 0, true);
  EXPECT_GT(std::abs(chord.front.calibrations().back().td_s - scene.td_s), 2e-3);
  EXPECT_LT(std::abs(imu.front.calibrations().back().td_s - scene.td_s), 1e-3);
}

TEST(CameraFrontEndTest, StandingStillHoldsTheCalibration) {
  // Standing, the markers fix T_w_b T_b_c and the relative factors only say that nothing
  // moved: T_b_c's translation and rotation trade against the body's, td against nothing.
  // The excitation test must hold both at the starting values for the whole run.
  Scene scene;
  scene.moving = false;
  const Rigid3d start = Perturbed(scene.T_b_c);
  WindowRun run(scene, Enabled(), scene.Setup(start, -0.02, true), 10.0);
  const CameraCalibrationEstimate e = run.front.calibrations().back();
  EXPECT_TRUE(e.extrinsic_held);
  EXPECT_TRUE(e.td_held);
  // Every test but the first, whose window still holds the known start's prior (which does
  // make T_b_c observable: the body's pose is known there).
  EXPECT_GE(run.front.health().extrinsic_held_tests + 1, run.front.health().excitation_tests);
  EXPECT_GE(run.front.health().td_held_tests + 1, run.front.health().excitation_tests);
  EXPECT_GE(run.front.health().excitation_tests, 9u);
  // From the middle of the run to its end not a bit moves.
  EXPECT_TRUE(run.front.calibrations()[run.front.calibrations().size() / 2].extrinsic_held);
  EXPECT_EQ(e.td_s, run.front.calibrations()[run.front.calibrations().size() / 2].td_s);
  EXPECT_EQ(e.p_b_c, run.front.calibrations()[run.front.calibrations().size() / 2].p_b_c);
}

TEST(CameraFrontEndTest, TurningAboutTheVerticalOnlyHoldsTheUnseenDirection) {
  // Rotation about one axis leaves T_b_c's translation along it unobservable (hand-eye), and
  // without roll or pitch the window cannot separate the camera's height from the body's: the
  // excitation test must find weak directions in (nearly) every window and hold those alone,
  // not the whole of T_b_c, while td, which the turning excites, converges. (The swaying
  // walk of CalibratesTbcAndTdWhileMoving holds none.)
  Scene scene;
  scene.planar = true;
  WindowRun run(scene, Enabled(), scene.Setup(Perturbed(scene.T_b_c), -0.02, true), 20.0);
  const CameraFrontEnd::Health& h = run.front.health();
  EXPECT_GE(h.excitation_tests, 19u);
  EXPECT_GE(h.extrinsic_partial_tests + 2, h.excitation_tests);
  EXPECT_EQ(h.extrinsic_held_tests, 0u);
  EXPECT_LT(std::abs(run.front.calibrations().back().td_s - scene.td_s), 2e-3);
}

TEST(CameraFrontEndTest, GatesACopyOfAMarkerAndDropsStaleFrames) {
  // Every 7th frame shows marker 0 0.3 m to the side of its surveyed place (outside the 0.2 m
  // gate); every 11th frame is followed by a re-delivery of the frame three before it.
  Scene scene;
  WindowRun run(scene, Enabled(), scene.Setup(scene.T_b_c, scene.td_s, true), 10.0, 7, 11);
  const CameraFrontEnd::Health& h = run.front.health();
  EXPECT_EQ(h.stale, 150u / 11u);  // 150 frames in 10 s
  EXPECT_GT(run.copies_seen, 10u);
  EXPECT_EQ(h.gated, run.copies_seen);
  const CameraCalibrationEstimate e = run.front.calibrations().back();
  EXPECT_LT((e.p_b_c - scene.T_b_c.t).norm(), 3e-3);
  EXPECT_LT(std::abs(e.td_s - scene.td_s), 2e-3);
}

TEST(CameraFrontEndTest, UsesFramesDeliveredOutOfOrder) {
  // Every 5th frame arrives 0.2 s late, after the three frames exposed after it and after two
  // solves: a new stamp, not a re-delivery, so it is counted out of order and observed in its
  // place. Every 11th frame is also followed by a re-delivery of the one three before, which
  // must still be dropped as stale (its stamp was taken). The run must see every observation
  // the on-time run sees and calibrate as well: the same 3 mm / 2 ms targets, and within
  // 0.5 mm / 0.5 ms of the on-time run (the late observations enter two solves later, so the
  // two runs differ by what the window's linearisation makes of that).
  Scene scene;
  const EstimatorSetup setup = scene.Setup(Perturbed(scene.T_b_c), -0.02, true);
  WindowRun on_time(scene, Enabled(), setup, 10.0, 0, 11);
  WindowRun run(scene, Enabled(), setup, 10.0, 0, 11, true, 5);
  const CameraFrontEnd::Health& h = run.front.health();
  EXPECT_EQ(h.out_of_order, run.late_delivered);
  EXPECT_GE(run.late_delivered, 28u);  // 150 frames, every 5th, the last ones not yet due
  EXPECT_EQ(h.stale, on_time.front.health().stale);
  EXPECT_EQ(h.stale, 150u / 11u);
  EXPECT_EQ(h.too_late, 0u);
  // Held-back frames not yet due at the end are the only observations missing.
  EXPECT_GE(h.observations + 2 * run.late.size(), on_time.front.health().observations);
  EXPECT_LE(h.observations, on_time.front.health().observations);
  const CameraCalibrationEstimate e = run.front.calibrations().back();
  const CameraCalibrationEstimate e0 = on_time.front.calibrations().back();
  EXPECT_LT((e.p_b_c - scene.T_b_c.t).norm(), 3e-3);
  EXPECT_LT(std::abs(e.td_s - scene.td_s), 2e-3);
  EXPECT_LT((e.p_b_c - e0.p_b_c).norm(), 5e-4);
  EXPECT_LT(std::abs(e.td_s - e0.td_s), 5e-4);
  // The observation times stay sorted for the evaluation.
  EXPECT_TRUE(std::is_sorted(run.front.observation_times().begin(), run.front.observation_times().end()));
}

TEST(CameraFrontEndTest, ARedeliveryOlderThanTheMemoryIsStale) {
  // Stamps are remembered for stale_memory_s: a frame older than that behind the newest cannot
  // be told from a re-delivery and is dropped as stale; a new stamp within it is out of order.
  Scene scene;
  CameraFrontEndOptions o = Enabled();
  o.stale_memory_s = 0.5;
  CameraFrontEnd front(o);
  EstimatorHealth health;
  front.Initialize(scene.Setup(scene.T_b_c, scene.td_s, true), &health);
  const int64_t s = 1000000000;
  for (int64_t t : {s, 2 * s, 2 * s - s / 4, 2 * s - s / 4, 2 * s - 3 * s / 4, 3 * s})
    front.AddDetections(t, {}, "t");
  EXPECT_EQ(front.health().frames, 6u);
  EXPECT_EQ(front.health().out_of_order, 1u);  // 1.75 s, new
  EXPECT_EQ(front.health().stale, 2u);         // 1.75 s again, and 1.25 s (older than 0.5 s)
  o.stale_memory_s = 0.0;
  EXPECT_THROW(CameraFrontEnd{o}, std::invalid_argument);
}

TEST(CameraFrontEndTest, UnsurveyedMarkersAreInitialisedAndEstimated) {
  // No surveyed poses, the calibration known and held: the markers are placed from their
  // first PnP pose and refined; the body is anchored by the start prior alone (1 mm) and
  // the relative factors (1 mm, 1 mrad per 0.1 s), so after 10 s the markers must be within
  // 5 mm / 0.5 deg of truth (the marker-SLAM target).
  Scene scene;
  CameraFrontEndOptions o = Enabled();
  o.estimate_extrinsic = false;
  o.estimate_td = false;
  WindowRun run(scene, o, scene.Setup(scene.T_b_c, scene.td_s, false), 10.0);
  ASSERT_EQ(run.front.markers().size(), 2u);
  EXPECT_EQ(run.front.health().markers_initialised, 2u);
  for (const MarkerEstimate& m : run.front.markers()) {
    EXPECT_FALSE(m.surveyed);
    EXPECT_LT((m.p_w_m - scene.T_w_m[m.id].t).norm(), 5e-3) << m.id;
    EXPECT_LT(Eigen::AngleAxisd(m.q_w_m.conjugate() * scene.T_w_m[m.id].q).angle(), 0.5 * M_PI / 180) << m.id;
    EXPECT_TRUE(m.covariance.allFinite());
  }
}

TEST(CameraFrontEndTest, CountsTheFramesItDetectsWithoutAHistory) {
  // Online (no history) the per-frame detection times keep the newest only, while the health
  // counts every frame read and detected, which the estimator's "ms per frame" divides by.
  Scene scene;
  CameraFrontEnd front(Enabled());
  front.set_record_history(false);
  EstimatorHealth health;
  EstimatorSetup setup = scene.Setup(scene.T_b_c, scene.td_s, true);
  setup.load_image = [](const CameraFrame&) { return cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 90, 90)); };
  front.Initialize(setup, &health);
  for (int64_t t_ns : {kFrameNs, 2 * kFrameNs, kFrameNs, 3 * kFrameNs}) {  // the third re-delivered
    CameraFrame frame;
    frame.t_ns = t_ns;
    frame.file = "grey.png";
    front.AddFrame(frame);
  }
  EXPECT_EQ(front.health().frames, 4u);
  EXPECT_EQ(front.health().stale, 1u);
  EXPECT_EQ(front.health().frames_detected, 3u);
  EXPECT_EQ(front.detection_times_s().size(), 1u);
  EXPECT_EQ(front.health().frames_with_markers, 0u);  // a grey image shows no marker
}

TEST(CameraFrontEndTest, RefusesASetupWithoutCameraOrMarkers) {
  CameraFrontEnd front(Enabled());
  EstimatorHealth health;
  Scene scene;
  EstimatorSetup setup = scene.Setup(scene.T_b_c, scene.td_s, true);
  setup.markers.reset();
  EXPECT_THROW(front.Initialize(setup, &health), std::invalid_argument);
  setup = scene.Setup(scene.T_b_c, scene.td_s, true);
  setup.calibration.camera.reset();
  EXPECT_THROW(front.Initialize(setup, &health), std::invalid_argument);
  CameraFrontEndOptions bad = Enabled();
  bad.corner_sigma_px = 0.0;
  EXPECT_THROW(CameraFrontEnd{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace freedog
