#include "vision/ground_mosaic.h"

#include <cmath>
#include <stdexcept>

namespace freedog {

bool GroundMosaicOptions::IsValid(std::string* error) const {
  if (!grid.IsValid(error)) return false;
  if (!(age_half_life_s > 0.0) || !(reference_range > 0.0)) {
    if (error) *error = "GroundMosaicOptions: age_half_life_s and reference_range must be positive";
    return false;
  }
  return true;
}

GroundMosaic::GroundMosaic(const GroundMosaicOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  const int rows = options_.grid.rows(), cols = options_.grid.cols();
  image_ = cv::Mat::zeros(rows, cols, CV_8UC3);
  image_f_ = cv::Mat::zeros(rows, cols, CV_32FC3);
  confidence_ = cv::Mat::zeros(rows, cols, CV_32FC1);
  last_seen_ = cv::Mat::zeros(rows, cols, CV_64FC1);
}

void GroundMosaic::Add(const OverheadImage& view, double t_s) {
  if (view.bgr.size() != image_.size() || view.valid.size() != image_.size() ||
      view.range.size() != image_.size()) {
    throw std::invalid_argument("GroundMosaic::Add: overhead view does not match the mosaic grid");
  }
  const double decay = std::log(2.0) / options_.age_half_life_s;
  for (int r = 0; r < image_.rows; ++r) {
    for (int c = 0; c < image_.cols; ++c) {
      if (!view.valid.at<uint8_t>(r, c)) continue;
      const double range = view.range.at<float>(r, c);
      const double w_new = 1.0 / (1.0 + std::pow(range / options_.reference_range, 2));
      float& conf = confidence_.at<float>(r, c);
      double& seen = last_seen_.at<double>(r, c);
      const double w_old = conf > 0.0f ? conf * std::exp(-decay * std::max(0.0, t_s - seen)) : 0.0;
      const cv::Vec3b& obs = view.bgr.at<cv::Vec3b>(r, c);
      cv::Vec3f& value = image_f_.at<cv::Vec3f>(r, c);
      for (int k = 0; k < 3; ++k)
        value[k] = static_cast<float>((w_old * value[k] + w_new * obs[k]) / (w_old + w_new));
      // Confidence saturates at 1 so that a cell seen often still follows change.
      conf = static_cast<float>(std::min(1.0, w_old + w_new));
      seen = t_s;
      image_.at<cv::Vec3b>(r, c) =
          cv::Vec3b(cv::saturate_cast<uint8_t>(value[0]), cv::saturate_cast<uint8_t>(value[1]),
                    cv::saturate_cast<uint8_t>(value[2]));
    }
  }
}

}  // namespace freedog
