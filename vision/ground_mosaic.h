// The ground map of §5.3.1: overhead views of successive frames (ground_rectification.h)
// "overlaid on a virtual overhead image sized to cover the entire ground area of interest"
// and blended "to smooth slight inconsistencies, the blending factor for which may be based
// on the previous pixel's age or some confidence measure". Both are used here: a cell's
// stored colour carries a confidence that decays with its age, and each new observation a
// confidence that falls with its viewing range (far ground is seen at low resolution); the
// new colour is the confidence-weighted mean.
#ifndef FREEDOG_VISION_GROUND_MOSAIC_H_
#define FREEDOG_VISION_GROUND_MOSAIC_H_

#include <string>

#include <opencv2/core.hpp>

#include "vision/ground_rectification.h"

namespace freedog {

struct GroundMosaicOptions {
  // Grid of the mosaic; every OverheadImage added must come from the same grid.
  GroundRectificationOptions grid;
  // A stored cell's confidence halves every `age_half_life_s` seconds, so that newer views
  // replace older ones (objects move, lighting changes).
  double age_half_life_s = 2.0;
  // An observation at range r has confidence 1 / (1 + (r / reference_range)^2).
  double reference_range = 0.5;  // [m]

  bool IsValid(std::string* error) const;
};

class GroundMosaic {
 public:
  // Throws std::invalid_argument for invalid options.
  explicit GroundMosaic(const GroundMosaicOptions& options = {});

  // Blends an overhead view taken at time t_s (seconds, non-decreasing). Throws
  // std::invalid_argument when its size differs from the grid.
  void Add(const OverheadImage& view, double t_s);

  const cv::Mat& image() const { return image_; }            // CV_8UC3
  const cv::Mat& confidence() const { return confidence_; }  // CV_32FC1, 0 = never seen
  const cv::Mat& last_seen_s() const { return last_seen_; }  // CV_64FC1
  const GroundMosaicOptions& options() const { return options_; }

 private:
  GroundMosaicOptions options_;
  cv::Mat image_;    // 8-bit view of image_f_
  cv::Mat image_f_;  // blended colours
  cv::Mat confidence_;
  cv::Mat last_seen_;
};

}  // namespace freedog

#endif  // FREEDOG_VISION_GROUND_MOSAIC_H_
