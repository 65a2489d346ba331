// Detect-then-track (§5.4.1, last paragraph): the detector initialises the markers, their
// corners are then followed by the pyramidal Lucas–Kanade tracker ("which can track 10 points
// in under 8ms"), and the detector is called again only "to reinitialize tracking if lost or
// when the corners no longer appear to frame a coherent marker". Coherence here: every corner
// passes a forward–backward LK check and the corners of each marker still fit a plane-to-
// image homography (in undistorted coordinates when the camera is known).
#ifndef FREEDOG_VISION_MARKER_TRACKER_H_
#define FREEDOG_VISION_MARKER_TRACKER_H_

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/camera_model.h"
#include "vision/marker_detection.h"

namespace freedog {

struct MarkerTrackerOptions {
  // LK search window side [px] and pyramid levels above the full image (2: motions up to
  // about 4 window sides between frames).
  int window_px = 15;
  int max_pyramid_level = 2;
  // LK iteration stop: this many iterations or a step below epsilon [px].
  int max_iterations = 20;
  double epsilon = 0.01;
  // A corner tracked forward then back must land within this of where it started [px].
  double max_forward_backward_px = 0.5;
  // A marker's tracked corners must fit a homography within this RMS [px].
  double max_homography_rms_px = 1.0;
  // Also re-detect every this many frames (0: only when every track failed), so that markers
  // entering the view, or dropped ones, are picked up.
  int redetect_interval = 10;

  bool IsValid(std::string* error) const;
};

struct MarkerTrackerStats {
  int frames = 0;
  int detector_runs = 0;
  int tracked_frames = 0;  // frames answered by LK alone
  int lost = 0;            // marker tracks dropped because their corners failed
};

class MarkerTracker {
 public:
  // `detector` must outlive the tracker. With a camera, coherence is checked on undistorted
  // corners. Throws std::invalid_argument for invalid options or camera.
  MarkerTracker(const MarkerDetector& detector, const MarkerTrackerOptions& options = {},
                std::optional<PinholeRadtand> camera = std::nullopt);

  // The markers in this frame: tracked from the previous frame (those that stay coherent),
  // detected afresh when none does or re-detection is due. `image` is what the detector takes (BGR for the
  // coloured bands); LK runs on its grey version. Throws std::invalid_argument for an empty
  // image or one whose size differs from the previous frame's.
  std::vector<MarkerDetection> Process(const cv::Mat& image);

  // Whether the last Process() called the detector.
  bool last_frame_detected() const { return last_detected_; }
  const MarkerTrackerStats& stats() const { return stats_; }
  // Forget the tracks (the next frame is detected).
  void Reset();

 private:
  // Tracks every marker into `tracked` (the coherent ones); returns how many were lost.
  int Track(const std::vector<cv::Mat>& pyramid, std::vector<MarkerDetection>* tracked) const;
  double Coherence(const MarkerDetection& marker) const;

  const MarkerDetector& detector_;
  MarkerTrackerOptions options_;
  std::optional<PinholeRadtand> camera_;
  std::vector<cv::Mat> previous_pyramid_;
  std::vector<MarkerDetection> tracks_;
  int frames_since_detection_ = 0;
  bool last_detected_ = false;
  MarkerTrackerStats stats_;
};

}  // namespace freedog

#endif  // FREEDOG_VISION_MARKER_TRACKER_H_
