// Marker pose from its corners (§5.4.2): "its known geometry (the sizes of the colored
// rectangles making it up) gives us a set of point correspondences between the image and the
// coordinate frame of the marker", solved here by PnP over all corners — OpenCV's IPPE for
// planar targets (the thesis used the chessboard calibration function), then Levenberg–
// Marquardt refinement of the reprojection error through the full camera model — with the
// reprojection errors and a 6x6 covariance from the Jacobian for the estimator.
//
// Covariance convention: the pose is perturbed on the left in C, T_c_marker = ExpSE3(xi) *
// T_hat with xi = [rho; phi] (translation first, kinematics/rigid_transform.h), and
// cov(xi) = sigma^2 (J^T J)^-1 with J = d(reprojection) / d xi at the solution and sigma the
// corner noise (MarkerPoseOptions::corner_sigma_px).
#ifndef FREEDOG_VISION_MARKER_POSE_H_
#define FREEDOG_VISION_MARKER_POSE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinematics/rigid_transform.h"
#include "vision/camera_model.h"
#include "vision/marker_detection.h"

namespace freedog {

struct MarkerPoseOptions {
  // Standard deviation of one corner coordinate [px] for the covariance. The coloured-band
  // detector reaches about 0.1 px on rendered frames; real prints and lenses add to it.
  double corner_sigma_px = 0.15;
  // Levenberg–Marquardt refinement after IPPE (cv::solvePnPRefineLM). IPPE minimises an
  // algebraic error on undistorted points; the refinement minimises the reprojection error.
  bool refine = true;

  bool IsValid(std::string* error) const;
};

struct MarkerPose {
  bool ok = false;
  std::string message;  // why it failed, empty when ok
  Rigid3d T_c_marker;
  std::vector<double> reprojection_errors_px;  // per corner
  double rms_reprojection_px = 0.0;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // of xi = [rho; phi]
};

// Pose of the marker frame in the camera from a detection (>= 4 corners, planar marker
// frame points z = 0). Not ok (with a message) for too few or mismatched corners, a failed
// solve or a marker behind the camera. Throws std::invalid_argument for invalid options.
MarkerPose EstimateMarkerPose(const MarkerDetection& detection, const PinholeRadtand& camera,
                              const MarkerPoseOptions& options = {});

// d(pixel residuals, 2N) / d xi (2N x 6) for the left perturbation of T_c_marker above.
Eigen::MatrixXd MarkerPoseJacobian(const std::vector<Eigen::Vector3d>& corners_marker,
                                   const Rigid3d& T_c_marker, const PinholeRadtand& camera);

// §5.4.2: T_c_object = T_c_marker * T_marker_object, then T_w_object = T_w_c * T_c_object.
inline Rigid3d ObjectInCamera(const Rigid3d& T_c_marker, const Rigid3d& T_marker_object) {
  return T_c_marker * T_marker_object;
}

}  // namespace freedog

#endif  // FREEDOG_VISION_MARKER_POSE_H_
