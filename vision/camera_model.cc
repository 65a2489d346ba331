#include "vision/camera_model.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

namespace freedog {

bool IsValid(const PinholeRadtand& camera, std::string* error) {
  const Eigen::Matrix<double, 9, 1> v = camera.ToVector();
  if (!v.allFinite()) {
    if (error) *error = "camera parameters must be finite";
    return false;
  }
  if (!(camera.fx > 0.0) || !(camera.fy > 0.0)) {
    if (error) *error = "focal lengths fx, fy must be positive";
    return false;
  }
  return true;
}

PinholeRadtand FromIntrinsics(const CameraIntrinsics& intrinsics) {
  const std::vector<double>& d = intrinsics.distortion;
  if (d.size() != 4 && d.size() != 5) {
    throw std::invalid_argument("FromIntrinsics: expected 4 or 5 distortion coefficients, got " +
                                std::to_string(d.size()));
  }
  PinholeRadtand c;
  c.fx = intrinsics.fx, c.fy = intrinsics.fy, c.cx = intrinsics.cx, c.cy = intrinsics.cy;
  c.k1 = d[0], c.k2 = d[1], c.p1 = d[2], c.p2 = d[3];
  c.k3 = d.size() == 5 ? d[4] : 0.0;
  return c;
}

CameraIntrinsics ToIntrinsics(const PinholeRadtand& camera, int image_width, int image_height) {
  CameraIntrinsics in;
  in.image_width = image_width;
  in.image_height = image_height;
  in.fx = camera.fx, in.fy = camera.fy, in.cx = camera.cx, in.cy = camera.cy;
  in.distortion = {camera.k1, camera.k2, camera.p1, camera.p2, camera.k3};
  return in;
}

cv::Mat CameraMatrix(const PinholeRadtand& camera) {
  return (cv::Mat_<double>(3, 3) << camera.fx, 0.0, camera.cx, 0.0, camera.fy, camera.cy, 0.0, 0.0, 1.0);
}

cv::Mat DistortionCoefficients(const PinholeRadtand& camera) {
  return (cv::Mat_<double>(1, 5) << camera.k1, camera.k2, camera.p1, camera.p2, camera.k3);
}

PinholeRadtand FromOpenCv(const cv::Mat& camera_matrix, const cv::Mat& distortion_coefficients) {
  if (camera_matrix.rows != 3 || camera_matrix.cols != 3) {
    throw std::invalid_argument("FromOpenCv: camera matrix must be 3x3");
  }
  cv::Mat K;
  camera_matrix.convertTo(K, CV_64F);
  if (K.at<double>(0, 1) != 0.0 || K.at<double>(1, 0) != 0.0 || K.at<double>(2, 0) != 0.0 ||
      K.at<double>(2, 1) != 0.0 || K.at<double>(2, 2) != 1.0) {
    throw std::invalid_argument("FromOpenCv: expected a zero-skew matrix [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  cv::Mat D;
  distortion_coefficients.convertTo(D, CV_64F);
  D = D.reshape(1, 1);
  if (D.cols < 4) throw std::invalid_argument("FromOpenCv: expected at least 4 distortion coefficients");
  for (int i = 5; i < D.cols; ++i) {
    if (D.at<double>(0, i) != 0.0) {
      throw std::invalid_argument("FromOpenCv: distortion coefficient " + std::to_string(i) +
                                  " (k4..k6, thin prism or tilt) is not part of this model");
    }
  }
  PinholeRadtand c;
  c.fx = K.at<double>(0, 0), c.fy = K.at<double>(1, 1);
  c.cx = K.at<double>(0, 2), c.cy = K.at<double>(1, 2);
  c.k1 = D.at<double>(0, 0), c.k2 = D.at<double>(0, 1);
  c.p1 = D.at<double>(0, 2), c.p2 = D.at<double>(0, 3);
  c.k3 = D.cols >= 5 ? D.at<double>(0, 4) : 0.0;
  return c;
}

bool ProjectChecked(const PinholeRadtand& camera, const Eigen::Vector3d& p_c, Eigen::Vector2d* pixel) {
  if (!IsInFront(p_c)) return false;
  *pixel = Project(camera, p_c);
  return true;
}

Eigen::Matrix2d DistortJacobian(const PinholeRadtand& c, const Eigen::Vector2d& xy) {
  const double x = xy(0), y = xy(1);
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
  // d radial / d r2.
  const double dradial = c.k1 + r2 * (2.0 * c.k2 + 3.0 * r2 * c.k3);
  Eigen::Matrix2d J;
  J(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * c.p1 * y + 6.0 * c.p2 * x;
  J(0, 1) = 2.0 * x * y * dradial + 2.0 * c.p1 * x + 2.0 * c.p2 * y;
  J(1, 0) = 2.0 * x * y * dradial + 2.0 * c.p1 * x + 2.0 * c.p2 * y;
  J(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * c.p1 * y + 2.0 * c.p2 * x;
  return J;
}

Eigen::Vector2d ProjectWithJacobians(
    const PinholeRadtand& c, const Eigen::Vector3d& p_c, Eigen::Matrix<double, 2, 3>* J_pixel_p_c,
    Eigen::Matrix<double, 2, PinholeRadtand::kNumParams>* J_pixel_intrinsics) {
  const double inv_z = 1.0 / p_c.z();
  const Eigen::Vector2d xy(p_c.x() * inv_z, p_c.y() * inv_z);
  const Eigen::Vector2d d = Distort(c, xy);
  if (J_pixel_p_c) {
    // Chain rule: pixel <- distorted (diag f) <- normalised (DistortJacobian) <- p_c.
    Eigen::Matrix<double, 2, 3> J_xy_p;
    J_xy_p << inv_z, 0.0, -xy(0) * inv_z, 0.0, inv_z, -xy(1) * inv_z;
    const Eigen::Matrix2d F = Eigen::Vector2d(c.fx, c.fy).asDiagonal();
    *J_pixel_p_c = F * DistortJacobian(c, xy) * J_xy_p;
  }
  if (J_pixel_intrinsics) {
    const double x = xy(0), y = xy(1);
    const double r2 = x * x + y * y;
    const double r4 = r2 * r2;
    auto& J = *J_pixel_intrinsics;
    J.setZero();
    J(0, 0) = d(0);
    J(1, 1) = d(1);
    J(0, 2) = 1.0;
    J(1, 3) = 1.0;
    J(0, 4) = c.fx * x * r2, J(1, 4) = c.fy * y * r2;                   // k1
    J(0, 5) = c.fx * x * r4, J(1, 5) = c.fy * y * r4;                   // k2
    J(0, 6) = c.fx * 2.0 * x * y, J(1, 6) = c.fy * (r2 + 2.0 * y * y);  // p1
    J(0, 7) = c.fx * (r2 + 2.0 * x * x), J(1, 7) = c.fy * 2.0 * x * y;  // p2
    J(0, 8) = c.fx * x * r4 * r2, J(1, 8) = c.fy * y * r4 * r2;         // k3
  }
  return Eigen::Vector2d(c.fx * d(0) + c.cx, c.fy * d(1) + c.cy);
}

bool UndistortOptions::IsValid(std::string* error) const {
  if (max_iterations < 1) {
    if (error) *error = "UndistortOptions.max_iterations must be at least 1";
    return false;
  }
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    if (error) *error = "UndistortOptions.tolerance must be positive and finite";
    return false;
  }
  return true;
}

UndistortResult Undistort(const PinholeRadtand& camera, const Eigen::Vector2d& xy_distorted,
                          const UndistortOptions& options) {
  UndistortResult result;
  if (!xy_distorted.allFinite()) return result;
  Eigen::Vector2d xy = xy_distorted;
  Eigen::Vector2d residual = Distort(camera, xy) - xy_distorted;
  result.residual = residual.norm();
  while (result.residual > options.tolerance && result.iterations < options.max_iterations) {
    const Eigen::Matrix2d J = DistortJacobian(camera, xy);
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-12)) break;  // singular: the fold of the distortion
    xy -= J.inverse() * residual;
    ++result.iterations;
    residual = Distort(camera, xy) - xy_distorted;
    result.residual = residual.norm();
    if (!std::isfinite(result.residual)) break;
  }
  result.xy = xy;
  // The physical preimage lies where the distortion is still orientation-preserving; a
  // solution beyond the fold is a second root that no real ray maps to.
  result.converged = std::isfinite(result.residual) && result.residual <= options.tolerance &&
                     DistortJacobian(camera, xy).determinant() > 0.0;
  return result;
}

bool Unproject(const PinholeRadtand& camera, const Eigen::Vector2d& pixel, Eigen::Vector3d* ray_c,
               const UndistortOptions& options) {
  const Eigen::Vector2d xy_d((pixel.x() - camera.cx) / camera.fx, (pixel.y() - camera.cy) / camera.fy);
  const UndistortResult r = Undistort(camera, xy_d, options);
  if (!r.converged) return false;
  *ray_c = Eigen::Vector3d(r.xy(0), r.xy(1), 1.0);
  return true;
}

}  // namespace freedog
