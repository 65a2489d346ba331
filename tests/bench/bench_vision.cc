// Vision throughput on one core: the camera model (projection, analytic Jacobians, iterative
// unprojection), the coloured-band detector of §5.4.1 on 640x480 frames (thesis: about 20 ms
// per marker on a 2007 desktop; target 2 ms), OpenCV's aruco detectMarkers and libapriltag on
// frames of the same size and similar content, and Lucas–Kanade tracking of 10 corners per
// frame (thesis: under 8 ms; target 0.5 ms), and ground rectification (§5.3.1). Absolute figures depend on
// the shared machine; the ratios printed at the end compare the detectors run to run.
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/aruco.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "kinematics/rotation.h"
#include "tests/vision/synthetic_marker_image.h"
#include "vision/apriltag_detector.h"
#include "vision/camera_model.h"
#include "vision/color_band_detector.h"
#include "vision/ground_rectification.h"
#include "vision/marker_tracker.h"

namespace {

using freedog::testing_util::Apply;
using freedog::testing_util::PlaneHomography;

freedog::PinholeRadtand Camera() {
  freedog::PinholeRadtand c;
  c.fx = 522.4, c.fy = 519.7, c.cx = 323.1, c.cy = 237.6;
  c.k1 = -0.25, c.k2 = 0.08, c.p1 = 6e-4, c.p2 = -4e-4;
  return c;
}

std::vector<Eigen::Vector3d> Points() {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 1024; ++i)
    points.emplace_back(0.6 * ((i % 32) / 31.0 - 0.5), 0.45 * ((i / 32) / 31.0 - 0.5), 1.0);
  return points;
}

void BM_Project(benchmark::State& state) {
  const freedog::PinholeRadtand camera = Camera();
  const std::vector<Eigen::Vector3d> points = Points();
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : points) benchmark::DoNotOptimize(freedog::Project(camera, p));
  }
  state.SetItemsProcessed(state.iterations() * points.size());
}
BENCHMARK(BM_Project);

void BM_ProjectWithJacobians(benchmark::State& state) {
  const freedog::PinholeRadtand camera = Camera();
  const std::vector<Eigen::Vector3d> points = Points();
  Eigen::Matrix<double, 2, 3> J_p;
  Eigen::Matrix<double, 2, 9> J_k;
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : points) {
      benchmark::DoNotOptimize(freedog::ProjectWithJacobians(camera, p, &J_p, &J_k));
    }
  }
  state.SetItemsProcessed(state.iterations() * points.size());
}
BENCHMARK(BM_ProjectWithJacobians);

void BM_Unproject(benchmark::State& state) {
  const freedog::PinholeRadtand camera = Camera();
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& p : Points()) pixels.push_back(freedog::Project(camera, p));
  Eigen::Vector3d ray;
  for (auto _ : state) {
    for (const Eigen::Vector2d& px : pixels) benchmark::DoNotOptimize(freedog::Unproject(camera, px, &ray));
  }
  state.SetItemsProcessed(state.iterations() * pixels.size());
}
BENCHMARK(BM_Unproject);

// --- Marker detection on 640x480 frames --------------------------------------------------

const cv::Size kFrame(640, 480);

Eigen::Matrix3d K() {
  Eigen::Matrix3d k;
  k << 520, 0, 320, 0, 520, 240, 0, 0, 1;
  return k;
}

// A marker 0.7 m ahead, tilted, seen from the front (M's y up -> image up).
Eigen::Matrix3d MarkerHomography(double x, double tilt) {
  Eigen::Matrix3d R0;
  R0 << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return PlaneHomography(K(), R0 * freedog::ExpSO3<double>(Eigen::Vector3d(0.2, tilt, 0.1)),
                         Eigen::Vector3d(x, 0.0, 0.7));
}

freedog::ColorBandMarkerLibrary Library() {
  freedog::ColorBandMarkerLibrary library;
  int id = 0;
  for (const std::string& order : freedog::CanonicalColorOrders(3)) {
    freedog::ColorBandMarker m;
    m.id = id++;
    for (char c : order) {
      freedog::ColorBand b;
      b.color = c == 'R' ? freedog::BandColor::kRed
                         : (c == 'G' ? freedog::BandColor::kGreen : freedog::BandColor::kBlue);
      m.bands.push_back(b);
    }
    library.markers.push_back(m);
  }
  return library;
}

cv::Mat BandFrame(int num_markers) {
  const freedog::ColorBandMarkerLibrary library = Library();
  std::vector<freedog::ColorBandMarker> markers;
  std::vector<Eigen::Matrix3d> H;
  for (int i = 0; i < num_markers; ++i) {
    markers.push_back(library.markers[i]);
    H.push_back(MarkerHomography(-0.2 + 0.2 * i, 0.3 - 0.3 * i));
  }
  return freedog::testing_util::DrawBandMarkers(markers, H, kFrame, 5);
}

void BM_ColorBandDetect(benchmark::State& state) {
  const cv::Mat frame = BandFrame(static_cast<int>(state.range(0)));
  const freedog::ColorBandDetector detector(Library(), {}, Camera());
  size_t found = 0;
  for (auto _ : state) {
    const std::vector<freedog::MarkerDetection> d = detector.Detect(frame);
    found = d.size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["markers"] = static_cast<double>(found);
}
BENCHMARK(BM_ColorBandDetect)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

// A square tag of `cells` (one pixel per cell, with its white quiet zone) 8 cm wide.
cv::Mat TagFrame(const cv::Mat& cells, bool grey) {
  const double cell = 0.08 / cells.cols;
  cv::Mat bgr = freedog::testing_util::DrawCells(cells, cell, 0.01, MarkerHomography(0.0, 0.3), kFrame, 5);
  if (!grey) return bgr;
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

void BM_ArucoDetect(benchmark::State& state) {
  const cv::Ptr<cv::aruco::Dictionary> dictionary =
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250);
  cv::Mat marker;
  cv::aruco::drawMarker(dictionary, 23, 8, marker, 1);  // 6x6 bits + black border, one pixel per cell
  cv::Mat cells(10, 10, CV_8UC1, cv::Scalar(255));
  marker.copyTo(cells(cv::Rect(1, 1, 8, 8)));
  const cv::Mat frame = TagFrame(cells, true);
  const cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  size_t found = 0;
  for (auto _ : state) {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(frame, dictionary, corners, ids, parameters);
    found = ids.size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["markers"] = static_cast<double>(found);
}
BENCHMARK(BM_ArucoDetect)->Unit(benchmark::kMillisecond);

void BM_AprilTagDetect(benchmark::State& state) {
  const auto family =
      state.range(0) == 0 ? freedog::AprilTagFamily::kTag36h11 : freedog::AprilTagFamily::kTagStandard41h12;
  const cv::Mat frame = TagFrame(freedog::AprilTagCells(family, 5), true);
  freedog::AprilTagDetectorOptions options;
  options.family = family;
  const freedog::AprilTagDetector detector(options);
  size_t found = 0;
  for (auto _ : state) {
    found = detector.Detect(frame).size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["markers"] = static_cast<double>(found);
}
BENCHMARK(BM_AprilTagDetect)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// --- LK tracking ---------------------------------------------------------------------------

// Two grey frames of one marker, the second moved by a few pixels; the marker's first 10
// corners as the points to track.
struct TrackPair {
  cv::Mat a, b;
  std::vector<cv::Point2f> points;
};

TrackPair MakeTrackPair() {
  const freedog::ColorBandMarkerLibrary library = Library();
  const freedog::ColorBandMarker& m = library.markers[0];
  const Eigen::Matrix3d Ha = MarkerHomography(0.0, 0.3), Hb = MarkerHomography(0.004, 0.31);
  TrackPair p;
  cv::cvtColor(freedog::testing_util::DrawBandMarkers({m}, {Ha}, kFrame, 5), p.a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(freedog::testing_util::DrawBandMarkers({m}, {Hb}, kFrame, 5), p.b, cv::COLOR_BGR2GRAY);
  const std::vector<Eigen::Vector3d> corners = m.Corners();
  for (int i = 0; i < 10; ++i) p.points.push_back(Apply(Ha, corners[i].x(), corners[i].y()));
  return p;
}

// Per frame: the new frame's pyramid (the previous one is kept) and one forward LK pass.
void BM_LKTrack10Corners(benchmark::State& state) {
  const TrackPair pair = MakeTrackPair();
  const cv::Size window(15, 15);
  std::vector<cv::Mat> pyramid_a, pyramid_b;
  cv::buildOpticalFlowPyramid(pair.a, pyramid_a, window, 2, false);
  std::vector<cv::Point2f> next;
  std::vector<uchar> status;
  std::vector<float> err;
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01);
  for (auto _ : state) {
    cv::buildOpticalFlowPyramid(pair.b, pyramid_b, window, 2, false);
    cv::calcOpticalFlowPyrLK(pyramid_a, pyramid_b, pair.points, next, status, err, window, 2, criteria);
    benchmark::DoNotOptimize(next.data());
  }
}
BENCHMARK(BM_LKTrack10Corners)->Unit(benchmark::kMillisecond);

// Per frame: what MarkerTracker::Process does on a tracked frame (BGR to grey, pyramid,
// forward and backward LK of the marker's 12 corners, homography coherence check).
void BM_MarkerTrackerFrame(benchmark::State& state) {
  const freedog::ColorBandMarkerLibrary library = Library();
  const freedog::ColorBandMarker& m = library.markers[0];
  const cv::Mat a = freedog::testing_util::DrawBandMarkers({m}, {MarkerHomography(0.0, 0.3)}, kFrame, 5);
  const cv::Mat b = freedog::testing_util::DrawBandMarkers({m}, {MarkerHomography(0.002, 0.305)}, kFrame, 5);
  const freedog::ColorBandDetector detector(library, {}, std::nullopt);
  freedog::MarkerTrackerOptions options;
  options.redetect_interval = 0;
  freedog::MarkerTracker tracker(detector, options);
  tracker.Process(a);
  bool flip = false;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tracker.Process(flip ? a : b).size());
    flip = !flip;
  }
  state.counters["detector_runs"] = tracker.stats().detector_runs;
}
BENCHMARK(BM_MarkerTrackerFrame)->Unit(benchmark::kMillisecond);

// --- Ground rectification (§5.3.1) ----------------------------------------------------------

// A 1.4 x 1.4 m overhead window at 1 cm (19600 cells) from a 640x480 frame.
void BM_RectifyGround(benchmark::State& state) {
  const cv::Mat frame = freedog::testing_util::Downsample(freedog::testing_util::Background(kFrame, 9));
  Eigen::Matrix3d R_forward;
  R_forward << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const freedog::Rigid3d T_w_c(
      Eigen::Matrix3d(R_forward * freedog::ExpSO3<double>(Eigen::Vector3d(-0.35, 0, 0))),
      Eigen::Vector3d(0, 0, 0.3));
  freedog::GroundRectificationOptions options;
  options.min_xy = Eigen::Vector2d(0.3, -0.7);
  options.max_xy = Eigen::Vector2d(1.7, 0.7);
  for (auto _ : state)
    benchmark::DoNotOptimize(freedog::RectifyGround(frame, Camera(), T_w_c, options).bgr.data);
}
BENCHMARK(BM_RectifyGround)->Unit(benchmark::kMillisecond);

// Collects real time per iteration by benchmark name for the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Iteration && r.iterations > 0) {
        ms_[r.benchmark_name()] = 1e3 * r.real_accumulated_time / static_cast<double>(r.iterations);
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void PrintRatios() const {
    auto get = [&](const std::string& name) {
      const auto it = ms_.find(name);
      return it == ms_.end() ? -1.0 : it->second;
    };
    const double band = get("BM_ColorBandDetect/1"), aruco = get("BM_ArucoDetect"),
                 tag36 = get("BM_AprilTagDetect/0"), tag41 = get("BM_AprilTagDetect/1"),
                 lk = get("BM_LKTrack10Corners");
    if (band > 0) {
      std::printf(
          "\nColour-band detection, one marker, 640x480: %.3f ms (target 2 ms; thesis about 20 ms: %.0fx "
          "faster)\n",
          band, 20.0 / band);
      if (aruco > 0) std::printf("  aruco detectMarkers / colour band   = %.2f\n", aruco / band);
      if (tag36 > 0) std::printf("  AprilTag tag36h11 / colour band     = %.2f\n", tag36 / band);
      if (tag41 > 0) std::printf("  AprilTag tagStandard41h12 / colour band = %.2f\n", tag41 / band);
    }
    if (lk > 0) std::printf("LK, 10 corners per frame: %.3f ms (target 0.5 ms; thesis < 8 ms)\n", lk);
  }

 private:
  std::map<std::string, double> ms_;
};

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core: OpenCV would otherwise spread LK and aruco over threads
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatios();
  benchmark::Shutdown();
  return 0;
}
