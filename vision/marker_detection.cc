#include "vision/marker_detection.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

namespace freedog {

cv::Mat ReadImageForDetection(const std::string& path) {
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty())
    throw std::runtime_error("cannot read image '" + path + "' (missing or not a decodable image)");
  return image;
}

double HomographyRms(const std::vector<Eigen::Vector3d>& marker_points,
                     const std::vector<cv::Point2f>& image_points, double scale) {
  const size_t n = marker_points.size();
  if (n < 4 || image_points.size() != n) return std::numeric_limits<double>::infinity();
  std::vector<cv::Point2f> plane(n);
  for (size_t i = 0; i < n; ++i)
    plane[i] =
        cv::Point2f(static_cast<float>(marker_points[i].x()), static_cast<float>(marker_points[i].y()));
  const cv::Mat H = cv::findHomography(plane, image_points, 0);
  if (H.empty()) return std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double x = plane[i].x, y = plane[i].y;
    const double w = H.at<double>(2, 0) * x + H.at<double>(2, 1) * y + H.at<double>(2, 2);
    const double u = (H.at<double>(0, 0) * x + H.at<double>(0, 1) * y + H.at<double>(0, 2)) / w;
    const double v = (H.at<double>(1, 0) * x + H.at<double>(1, 1) * y + H.at<double>(1, 2)) / w;
    sum +=
        (u - image_points[i].x) * (u - image_points[i].x) + (v - image_points[i].y) * (v - image_points[i].y);
  }
  return scale * std::sqrt(sum / n);
}

}  // namespace freedog
