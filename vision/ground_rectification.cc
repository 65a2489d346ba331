#include "vision/ground_rectification.h"

#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace freedog {

bool GroundRectificationOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "GroundRectificationOptions: " + what;
    return false;
  };
  if (!std::isfinite(ground_height)) return fail("ground_height must be finite");
  if (!(resolution > 0.0) || !std::isfinite(resolution)) return fail("resolution must be positive");
  if (!min_xy.allFinite() || !max_xy.allFinite() || !(max_xy.x() > min_xy.x()) ||
      !(max_xy.y() > min_xy.y())) {
    return fail("need min_xy < max_xy");
  }
  if (static_cast<double>(cols()) * rows() > 64e6) return fail("overhead grid above 64 million cells");
  if (!(max_range > 0.0)) return fail("max_range must be positive");
  return true;
}

int GroundRectificationOptions::cols() const {
  return static_cast<int>(std::ceil((max_xy.x() - min_xy.x()) / resolution - 1e-9));
}
int GroundRectificationOptions::rows() const {
  return static_cast<int>(std::ceil((max_xy.y() - min_xy.y()) / resolution - 1e-9));
}
Eigen::Vector2d GroundRectificationOptions::CellCenter(int row, int col) const {
  return Eigen::Vector2d(min_xy.x() + (col + 0.5) * resolution, max_xy.y() - (row + 0.5) * resolution);
}

std::vector<Eigen::Vector2d> VisibleGroundPolygon(const PinholeRadtand& camera, cv::Size image_size,
                                                  const Rigid3d& T_w_c,
                                                  const GroundRectificationOptions& options,
                                                  int samples_per_side) {
  std::vector<Eigen::Vector2d> polygon;
  const double height = T_w_c.t.z() - options.ground_height;
  if (!(height > 0.0) || samples_per_side < 1) return polygon;
  const double w = image_size.width - 1, h = image_size.height - 1;
  const Eigen::Vector2d corners[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  const Eigen::Matrix3d R_w_c = T_w_c.Rotation();
  for (int side = 0; side < 4; ++side) {
    for (int k = 0; k < samples_per_side; ++k) {
      const Eigen::Vector2d px =
          corners[side] + (corners[(side + 1) % 4] - corners[side]) * k / samples_per_side;
      Eigen::Vector3d ray_c;
      if (!Unproject(camera, px, &ray_c)) continue;
      const Eigen::Vector3d d_w = R_w_c * ray_c;
      const Eigen::Vector2d horizontal = d_w.head<2>();
      // Ray -> ground: p = c + s d with p.z = ground (§5.3.1's ray equation).
      double reach = options.max_range;
      if (d_w.z() < 0.0) {
        const double s = height / -d_w.z();
        reach = std::min(reach, (s * d_w).norm());
      }
      const double horizontal_norm = horizontal.norm();
      if (horizontal_norm < 1e-12) {
        polygon.push_back(T_w_c.t.head<2>());
        continue;
      }
      // Distance along the ground for a 3-D reach (Pythagoras with the camera height).
      const double ground_reach = std::sqrt(std::max(0.0, reach * reach - height * height));
      polygon.push_back(T_w_c.t.head<2>() + horizontal / horizontal_norm * ground_reach);
    }
  }
  return polygon;
}

OverheadImage RectifyGround(const cv::Mat& image, const PinholeRadtand& camera, const Rigid3d& T_w_c,
                            const GroundRectificationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (image.empty()) throw std::invalid_argument("RectifyGround: empty image (unreadable file?)");
  if (image.type() != CV_8UC3)
    throw std::invalid_argument("RectifyGround: expected an 8-bit BGR image (CV_8UC3)");
  const int rows = options.rows(), cols = options.cols();
  // Per cell, the image position of its centre (cv::remap then samples bilinearly).
  cv::Mat map_x(rows, cols, CV_32FC1, cv::Scalar(-1)), map_y(rows, cols, CV_32FC1, cv::Scalar(-1));
  OverheadImage out;
  out.valid = cv::Mat::zeros(rows, cols, CV_8UC1);
  out.range = cv::Mat::zeros(rows, cols, CV_32FC1);
  const Rigid3d T_c_w = T_w_c.Inverse();
  const double max_x = image.cols - 1, max_y = image.rows - 1;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector2d xy = options.CellCenter(r, c);
      const Eigen::Vector3d p_w(xy.x(), xy.y(), options.ground_height);
      const double range = (p_w - T_w_c.t).norm();
      if (range > options.max_range) continue;
      const Eigen::Vector3d p_c = T_c_w * p_w;
      if (p_c.z() < 0.02) continue;
      const Eigen::Vector2d n = p_c.head<2>() / p_c.z();
      // Beyond the fold of the distortion the projection is not the pixel the ray hits.
      if (DistortJacobian(camera, n).determinant() <= 0.0) continue;
      const Eigen::Vector2d px = Project(camera, p_c);
      if (!(px.x() >= 0.0 && px.y() >= 0.0 && px.x() <= max_x && px.y() <= max_y)) continue;
      map_x.at<float>(r, c) = static_cast<float>(px.x());
      map_y.at<float>(r, c) = static_cast<float>(px.y());
      out.valid.at<uint8_t>(r, c) = 255;
      out.range.at<float>(r, c) = static_cast<float>(range);
    }
  }
  cv::remap(image, out.bgr, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  out.bgr.setTo(cv::Scalar::all(0), out.valid == 0);
  return out;
}

}  // namespace freedog
