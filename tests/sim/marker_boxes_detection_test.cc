// The coloured-band detector (§5.4.1) on rendered marker_boxes frames: detection rate where a
// marker is fully visible and at least 30 px tall, false positives, and corner accuracy
// against the projected truth. The fast test scores a subset; the 500-frame measurement is
// DISABLED_ (run it with --gtest_also_run_disabled_tests --gtest_filter='*FiveHundred*').
#include <cmath>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "datasets/sim/marker_scenario.h"
#include "vision/color_band_detector.h"

namespace freedog {
namespace {

struct Score {
  int eligible = 0;
  int detected = 0;
  int false_positives = 0;
  int other_detections = 0;  // correct detections of markers outside the eligible set
  double sum_sq = 0.0;
  int corners = 0;
  double max_corner_error = 0.0;
  double max_other_corner_error = 0.0;
  double RmsPx() const { return corners ? std::sqrt(sum_sq / corners) : 0.0; }
  double Rate() const { return eligible ? static_cast<double>(detected) / eligible : 1.0; }
};

// A detection is correct when its id is in the frame and every corner is within 3 px of
// the truth; anything else (an id not in view, a marker put in the wrong place) is a false
// positive. Detections of markers outside the scored set (partly occluded, more oblique or
// smaller) are counted separately with their worst corner error.
void ScoreFrame(const MarkerBoxesFrame& f, const std::vector<MarkerDetection>& detections, Score* s,
                std::vector<std::string>* misses) {
  std::map<int, const MarkerTruth*> truth;
  for (const MarkerTruth& t : f.markers) truth[t.id] = &t;
  std::map<int, bool> found;
  for (const MarkerDetection& d : detections) {
    const auto it = truth.find(d.id);
    bool correct =
        it != truth.end() && it->second->in_front && d.corners.size() == it->second->corners.size();
    double sq = 0.0, worst = 0.0;
    if (correct) {
      for (size_t i = 0; i < d.corners.size(); ++i) {
        const double e = cv::norm(d.corners[i] - it->second->corners[i]);
        sq += e * e;
        worst = std::max(worst, e);
      }
      correct = worst < 3.0;
    }
    if (!correct) {
      ++s->false_positives;
      if (misses)
        misses->push_back("frame " + std::to_string(f.index) + ": false positive id " + std::to_string(d.id));
      continue;
    }
    const MarkerTruth& t = *it->second;
    if (t.fully_visible && t.height_px >= 30.0) {
      found[d.id] = true;
      s->sum_sq += sq;
      s->corners += static_cast<int>(d.corners.size());
      s->max_corner_error = std::max(s->max_corner_error, worst);
    } else {
      ++s->other_detections;
      s->max_other_corner_error = std::max(s->max_other_corner_error, worst);
    }
  }
  for (const MarkerTruth& t : f.markers) {
    if (!(t.fully_visible && t.height_px >= 30.0)) continue;
    ++s->eligible;
    if (found.count(t.id)) {
      ++s->detected;
    } else if (misses) {
      char buf[160];
      std::snprintf(buf, sizeof(buf), "frame %d: missed id %d (height %.1f px, view angle %.1f deg)", f.index,
                    t.id, t.height_px, t.view_angle * 180.0 / M_PI);
      misses->push_back(buf);
    }
  }
}

Score ScoreFrames(int first, int count, std::vector<std::string>* misses) {
  MarkerBoxesOptions options;
  options.num_frames = first + count;
  const MarkerBoxesScenario scenario(options);
  const ColorBandDetector detector(scenario.library(), {}, options.camera);
  Score s;
  for (int i = first; i < first + count; ++i) {
    const MarkerBoxesFrame f = scenario.Frame(i);
    ScoreFrame(f, detector.Detect(f.image), &s, misses);
  }
  return s;
}

void Print(const char* what, const Score& s) {
  std::printf(
      "%s: %d eligible, %d detected (%.2f %%), %d false positives, corner RMS %.3f px over %d corners "
      "(max %.3f px); %d further detections of partly occluded, oblique or small markers (worst corner %.2f "
      "px)\n",
      what, s.eligible, s.detected, 100.0 * s.Rate(), s.false_positives, s.RmsPx(), s.corners,
      s.max_corner_error, s.other_detections, s.max_other_corner_error);
}

TEST(MarkerBoxesDetection, RenderedSubsetMeetsTargets) {
  std::vector<std::string> misses;
  const Score s = ScoreFrames(0, 36, &misses);
  Print("marker_boxes frames 0-35", s);
  for (const std::string& m : misses) std::printf("  %s\n", m.c_str());
  EXPECT_GE(s.eligible, 25);
  EXPECT_GE(s.Rate(), 0.99);
  EXPECT_EQ(s.false_positives, 0);
  EXPECT_LE(s.RmsPx(), 0.3);
}

TEST(MarkerBoxesDetection, DISABLED_FiveHundredFrames) {
  std::vector<std::string> misses;
  const Score s = ScoreFrames(0, 500, &misses);
  Print("marker_boxes frames 0-499", s);
  for (const std::string& m : misses) std::printf("  %s\n", m.c_str());
  EXPECT_GE(s.Rate(), 0.99);
  EXPECT_EQ(s.false_positives, 0);
  EXPECT_LE(s.RmsPx(), 0.3);
}

TEST(MarkerBoxesScenario, DeterministicAndTruthConsistent) {
  MarkerBoxesOptions options;
  options.num_frames = 3;
  options.renderer.image_width = 160;
  options.renderer.image_height = 120;
  options.renderer.supersampling = 1;
  options.camera.fx /= 4, options.camera.fy /= 4, options.camera.cx /= 4, options.camera.cy /= 4;
  const MarkerBoxesScenario a(options), b(options);
  const MarkerBoxesFrame fa = a.Frame(2), fb = b.Frame(2);
  EXPECT_EQ(cv::norm(fa.image, fb.image, cv::NORM_INF), 0.0);
  ASSERT_EQ(fa.markers.size(), 9u);
  // T_marker_object maps to the box: the box centre is half a box depth behind the face.
  const ColorBandMarker& m0 = a.library().markers[0];
  const Eigen::Vector3d centre_w = a.T_w_markers()[0] * m0.T_marker_object.t;
  EXPECT_LT((centre_w - a.boxes()[0].T_w_box.t).norm(), 1e-9);
  EXPECT_THROW(a.FrameTruth(3), std::out_of_range);
}

TEST(MarkerBoxesScenario, WritesAReadableDataset) {
  MarkerBoxesOptions options;
  options.num_frames = 2;
  options.renderer.image_width = 160;
  options.renderer.image_height = 120;
  options.renderer.supersampling = 1;
  options.camera.fx /= 4, options.camera.fy /= 4, options.camera.cx /= 4, options.camera.cy /= 4;
  const MarkerBoxesScenario scenario(options);
  const std::string dir = ::testing::TempDir() + "/marker_boxes_dataset";
  WriteOptions write;
  write.overwrite = true;
  WriteDataset(scenario.MakeDataset(), dir, write);
  ReadOptions read;
  read.load_images = true;
  const Dataset d = ReadDataset(dir, read);
  EXPECT_EQ(d.info.scenario, "marker_boxes");
  ASSERT_EQ(d.frames.size(), 2u);
  EXPECT_EQ(d.frame_images[1].pixels.cols, 160);
  EXPECT_EQ(d.mocap.size(), 2u * (1 + 3));  // body and three boxes per frame
  ASSERT_TRUE(d.calibration.camera.has_value());
}

}  // namespace
}  // namespace freedog
