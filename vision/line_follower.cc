#include "vision/line_follower.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace freedog {

bool LineFollowerOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "LineFollowerOptions: " + what;
    return false;
  };
  if (!(k_sigma >= 0.0)) return fail("k_sigma must be >= 0");
  if (history_frames < 1) return fail("history_frames must be positive");
  if (!(band_height > 0.0 && band_height <= 1.0)) return fail("band_height must be in (0, 1]");
  if (!(band_center - 0.5 * band_height >= 0.0 && band_center + 0.5 * band_height <= 1.0)) {
    return fail("the band must lie inside the image");
  }
  if (min_pixels < 1) return fail("min_pixels must be positive");
  if (!std::isfinite(steering_gain)) return fail("steering_gain must be finite");
  return true;
}

LineFollower::LineFollower(const LineFollowerOptions& options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
}

LineObservation LineFollower::Process(const cv::Mat& image) {
  if (image.empty()) throw std::invalid_argument("LineFollower: empty image (unreadable file?)");
  cv::Mat grey;
  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.type() == CV_8UC1) {
    grey = image;
  } else {
    throw std::invalid_argument("LineFollower: expected an 8-bit grey or BGR image");
  }
  const int top =
      static_cast<int>(std::lround((options_.band_center - 0.5 * options_.band_height) * grey.rows));
  const int bottom = std::max(
      top + 1,
      static_cast<int>(std::lround((options_.band_center + 0.5 * options_.band_height) * grey.rows)));
  const cv::Mat band = grey.rowRange(top, std::min(bottom, grey.rows));
  // Band statistics without the line itself: a bright line covering a few per cent of the
  // band inflates sigma enough to hide itself under mean + k sigma, so the moments are
  // recomputed over the pixels below mean + 2 sigma of a first pass.
  cv::Scalar mean, stddev;
  cv::meanStdDev(band, mean, stddev);
  const cv::Mat background = band <= mean[0] + 2.0 * stddev[0];
  cv::meanStdDev(band, mean, stddev, background);
  BandStats current{mean[0], stddev[0] * stddev[0] + mean[0] * mean[0]};
  // Threshold from the preceding frames (pooled moments); the current frame until then.
  BandStats pooled = current;
  if (!history_.empty()) {
    pooled = BandStats{};
    for (const BandStats& s : history_) pooled.mean += s.mean, pooled.mean_sq += s.mean_sq;
    pooled.mean /= history_.size();
    pooled.mean_sq /= history_.size();
  }
  const double sigma = std::sqrt(std::max(0.0, pooled.mean_sq - pooled.mean * pooled.mean));
  LineObservation out;
  out.threshold = pooled.mean + options_.k_sigma * sigma;
  // The line's column is the median of the bright pixels' columns: scattered bright texture
  // (exposure rising faster than the history follows) must not pull it.
  std::vector<int> columns;
  for (int r = 0; r < band.rows; ++r) {
    const uint8_t* row = band.ptr<uint8_t>(r);
    for (int u = 0; u < band.cols; ++u) {
      if (row[u] > out.threshold) columns.push_back(u);
    }
  }
  out.pixels = static_cast<int>(columns.size());
  history_.push_back(current);
  while (static_cast<int>(history_.size()) > options_.history_frames) history_.pop_front();
  if (out.pixels < options_.min_pixels) return out;
  const double centre = 0.5 * (grey.cols - 1);
  out.found = true;
  std::nth_element(columns.begin(), columns.begin() + columns.size() / 2, columns.end());
  out.offset_px = columns[columns.size() / 2] - centre;
  out.offset = out.offset_px / (0.5 * grey.cols);
  out.steering = -options_.steering_gain * out.offset;
  return out;
}

}  // namespace freedog
