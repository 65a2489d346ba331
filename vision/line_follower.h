// Line detection for line following (§3.3, the Mobot race): "adaptive color thresholding
// that sought pixels with an intensity at least a fixed number of standard deviations above
// the average intensity of the several preceding frames", then "an offset representing the
// distance of the line from the vertical center of the image in a small band across the
// center of the image", fed to the gait as a scalar steering value.
//
// Sign convention: offset_px > 0 when the line is right of the image centre; steering is a
// yaw-rate-like value, positive to turn left (z up), so steering = -gain * offset (the robot
// turns towards the line).
#ifndef FREEDOG_VISION_LINE_FOLLOWER_H_
#define FREEDOG_VISION_LINE_FOLLOWER_H_

#include <deque>
#include <string>

#include <opencv2/core.hpp>

namespace freedog {

struct LineFollowerOptions {
  // Line pixels are brighter than mean + k_sigma * sigma of the band in recent frames (the
  // moments taken without the brightest pixels, see line_follower.cc).
  double k_sigma = 3.0;
  // "Several preceding frames": how many frames' statistics form the threshold (the current
  // frame's own are used until there is a history).
  int history_frames = 5;
  // The band: centre row as a fraction of the image height (0 = top) and its height as a
  // fraction. Lower in the image is nearer the feet and steadier; higher sees turns sooner.
  double band_center = 0.6;
  double band_height = 0.1;
  // Fewer line pixels than this in the band: no line found.
  int min_pixels = 15;
  // steering = -steering_gain * offset (offset normalised to [-1, 1] over the half width).
  double steering_gain = 1.0;

  bool IsValid(std::string* error) const;
};

struct LineObservation {
  bool found = false;
  double offset_px = 0.0;  // line centre column - image centre column (in the band)
  double offset = 0.0;     // offset_px / (width / 2)
  double steering = 0.0;   // 0 when not found
  int pixels = 0;          // line pixels in the band
  double threshold = 0.0;  // intensity threshold used [8-bit grey]
};

class LineFollower {
 public:
  // Throws std::invalid_argument for invalid options.
  explicit LineFollower(const LineFollowerOptions& options = {});

  // One frame (CV_8UC3 BGR or CV_8UC1). Throws std::invalid_argument for an empty image or
  // another type.
  LineObservation Process(const cv::Mat& image);
  void Reset() { history_.clear(); }

 private:
  struct BandStats {
    double mean = 0.0, mean_sq = 0.0;
  };
  LineFollowerOptions options_;
  std::deque<BandStats> history_;
};

}  // namespace freedog

#endif  // FREEDOG_VISION_LINE_FOLLOWER_H_
