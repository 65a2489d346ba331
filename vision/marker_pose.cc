#include "vision/marker_pose.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "kinematics/rotation.h"

namespace freedog {

bool MarkerPoseOptions::IsValid(std::string* error) const {
  if (!(corner_sigma_px > 0.0) || !std::isfinite(corner_sigma_px)) {
    if (error) *error = "MarkerPoseOptions.corner_sigma_px must be positive";
    return false;
  }
  return true;
}

Eigen::MatrixXd MarkerPoseJacobian(const std::vector<Eigen::Vector3d>& corners_marker,
                                   const Rigid3d& T_c_marker, const PinholeRadtand& camera) {
  Eigen::MatrixXd J(2 * corners_marker.size(), 6);
  for (size_t i = 0; i < corners_marker.size(); ++i) {
    const Eigen::Vector3d p_c = T_c_marker * corners_marker[i];
    Eigen::Matrix<double, 2, 3> J_pixel_p;
    ProjectWithJacobians(camera, p_c, &J_pixel_p, nullptr);
    // Exp(xi) p ~ p + rho + phi x p: d p / d rho = I, d p / d phi = -[p]x.
    Eigen::Matrix<double, 3, 6> J_p_xi;
    J_p_xi.leftCols<3>().setIdentity();
    J_p_xi.rightCols<3>() = -Hat<double>(p_c);
    J.block<2, 6>(2 * i, 0) = J_pixel_p * J_p_xi;
  }
  return J;
}

MarkerPose EstimateMarkerPose(const MarkerDetection& detection, const PinholeRadtand& camera,
                              const MarkerPoseOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (!IsValid(camera, &error)) throw std::invalid_argument("EstimateMarkerPose: " + error);
  MarkerPose out;
  const size_t n = detection.corners.size();
  if (n < 4 || detection.corners_marker.size() != n) {
    out.message = "marker " + std::to_string(detection.id) +
                  ": need >= 4 corners paired with marker points, got " + std::to_string(n) + " and " +
                  std::to_string(detection.corners_marker.size());
    return out;
  }
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = detection.corners_marker[i];
    if (std::abs(p.z()) > 1e-12) {
      out.message = "marker " + std::to_string(detection.id) + ": corners_marker must lie in the plane z = 0";
      return out;
    }
    object.emplace_back(p.x(), p.y(), p.z());
    image.emplace_back(detection.corners[i].x, detection.corners[i].y);
  }
  const cv::Mat K = CameraMatrix(camera), dist = DistortionCoefficients(camera);
  cv::Mat rvec, tvec;
  bool solved = false;
  try {
    solved = cv::solvePnP(object, image, K, dist, rvec, tvec, false, cv::SOLVEPNP_IPPE);
    if (solved && options.refine) cv::solvePnPRefineLM(object, image, K, dist, rvec, tvec);
  } catch (const cv::Exception& e) {
    out.message = "marker " + std::to_string(detection.id) + ": solvePnP failed: " + e.what();
    return out;
  }
  if (!solved) {
    out.message = "marker " + std::to_string(detection.id) + ": solvePnP found no solution";
    return out;
  }
  Eigen::Vector3d r, t;
  cv::cv2eigen(rvec, r);
  cv::cv2eigen(tvec, t);
  out.T_c_marker = Rigid3d(QuaternionExp<double>(r), t);
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p_c = out.T_c_marker * detection.corners_marker[i];
    if (!IsInFront(p_c)) {
      out.message = "marker " + std::to_string(detection.id) + ": solution puts a corner behind the camera";
      return out;
    }
    const double e = (Project(camera, p_c) - Eigen::Vector2d(image[i].x, image[i].y)).norm();
    out.reprojection_errors_px.push_back(e);
    sum += e * e;
  }
  out.rms_reprojection_px = std::sqrt(sum / n);
  const Eigen::MatrixXd J = MarkerPoseJacobian(detection.corners_marker, out.T_c_marker, camera);
  const Eigen::Matrix<double, 6, 6> JtJ = J.transpose() * J;
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(JtJ);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0.0)) {
    out.message = "marker " + std::to_string(detection.id) + ": pose not observable from these corners";
    return out;
  }
  out.covariance =
      options.corner_sigma_px * options.corner_sigma_px * ldlt.solve(Eigen::Matrix<double, 6, 6>::Identity());
  out.ok = true;
  return out;
}

}  // namespace freedog
