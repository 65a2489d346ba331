// Detect-then-track (§5.4.1) on a rendered sequence: the camera sweeps past a marked box,
// LK carries the 12 corners from frame to frame, the detector runs only to start, every
// redetect_interval (10) frames and after the marker has been hidden for two frames.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "datasets/sim/marker_scenario.h"
#include "kinematics/rotation.h"
#include "vision/color_band_detector.h"
#include "vision/marker_tracker.h"

namespace freedog {
namespace {

TEST(MarkerTrackerRender, TracksAndRedetectsAfterOcclusion) {
  MarkerBoxesOptions options;
  options.num_frames = 1;
  // Half resolution keeps the test fast; the tracker is size-agnostic.
  options.renderer.image_width = 320;
  options.renderer.image_height = 240;
  options.renderer.supersampling = 2;
  options.camera.fx /= 2, options.camera.fy /= 2, options.camera.cx = (options.camera.cx + 0.5) / 2 - 0.5,
                                                  options.camera.cy = (options.camera.cy + 0.5) / 2 - 0.5;
  options.noise_sigma = 1.0;
  const MarkerBoxesScenario scenario(options);
  const CameraRenderer renderer(options.camera, options.renderer);
  const ColorBandDetector detector(scenario.library(), {}, options.camera);
  MarkerTracker tracker(detector, {}, options.camera);

  const RenderScene lit_scene = scenario.SceneForFrame(0);
  const int target = 0;
  const Rigid3d& T_w_m = scenario.T_w_markers()[target];
  const Eigen::Vector3d n_w = T_w_m.Rotation().col(2);
  const int num_frames = 30, hidden_first = 15, hidden_last = 16;
  double sum_sq = 0.0;
  int corners = 0, frames_with_marker = 0;
  for (int i = 0; i < num_frames; ++i) {
    const double yaw = -0.3 + 0.02 * i;
    const Eigen::Vector3d dir =
        (ExpSO3<double>(Eigen::Vector3d(0, 0, yaw)) * n_w + Eigen::Vector3d(0, 0, 0.35)).normalized();
    const Eigen::Vector3d p = T_w_m.t + 0.5 * dir;
    const Eigen::Vector3d z = (T_w_m.t - p).normalized(), x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Matrix3d R;
    R << x, z.cross(x), z;
    const Rigid3d T_w_c(R, p);
    // One lighting for the whole sequence (the scenario draws a new light per frame).
    RenderScene scene = lit_scene;
    if (i >= hidden_first && i <= hidden_last) scene.plates.clear();  // the markers are covered
    PhotometricOptions photometric;
    photometric.noise_sigma = options.noise_sigma;
    photometric.noise_seed = 1000 + i;
    MarkerBoxesFrame f;
    f.markers = scenario.MarkerTruths(T_w_c);
    f.image = renderer.Render(scene, T_w_c, photometric);
    const std::vector<MarkerDetection> markers = tracker.Process(f.image);
    if (i == 0 || i == hidden_first || i == hidden_last || i == hidden_last + 1) {
      EXPECT_TRUE(tracker.last_frame_detected()) << "frame " << i;
    }
    if (i >= hidden_first && i <= hidden_last) {
      EXPECT_TRUE(markers.empty()) << "frame " << i;
      continue;
    }
    const MarkerDetection* m = nullptr;
    for (const MarkerDetection& d : markers) {
      if (d.id == scenario.library().markers[target].id) m = &d;
    }
    ASSERT_NE(m, nullptr) << "frame " << i;
    ++frames_with_marker;
    for (size_t k = 0; k < m->corners.size(); ++k) {
      const double e = cv::norm(m->corners[k] - f.markers[target].corners[k]);
      sum_sq += e * e;
      ++corners;
    }
  }
  const MarkerTrackerStats& stats = tracker.stats();
  const double rms = std::sqrt(sum_sq / corners);
  std::printf(
      "tracker: %d frames, %d detector runs, %d tracked, %d lost; corner RMS %.3f px over %d frames\n",
      stats.frames, stats.detector_runs, stats.tracked_frames, stats.lost, rms, frames_with_marker);
  // Start, frame 10, loss at the occlusion, one empty re-detection while hidden, recovery, 27.
  EXPECT_LE(stats.detector_runs, 6);
  EXPECT_GE(stats.lost, 1);
  EXPECT_LT(rms, 0.5);
}

TEST(MarkerTracker, BadInput) {
  ColorBandMarkerLibrary library = DefaultMarkerBoxesLibrary();
  const ColorBandDetector detector(library);
  MarkerTracker tracker(detector);
  EXPECT_THROW(tracker.Process(cv::Mat()), std::invalid_argument);
  MarkerTrackerOptions bad;
  bad.window_px = 4;
  EXPECT_THROW(MarkerTracker(detector, bad), std::invalid_argument);
  tracker.Process(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(128)));
  EXPECT_THROW(tracker.Process(cv::Mat(40, 64, CV_8UC3, cv::Scalar::all(128))), std::invalid_argument);
}

}  // namespace
}  // namespace freedog
