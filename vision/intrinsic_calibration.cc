#include "vision/intrinsic_calibration.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/calib3d.hpp>

#include "kinematics/rotation.h"

namespace freedog {

bool IntrinsicCalibrationOptions::IsValid(std::string* error) const {
  if (!board.IsValid(error) || !detector.IsValid(error)) return false;
  if (min_good_views < 1) {
    if (error) *error = "IntrinsicCalibrationOptions.min_good_views must be at least 1";
    return false;
  }
  if (max_iterations < 1 || !(epsilon > 0.0)) {
    if (error) *error = "IntrinsicCalibrationOptions: max_iterations and epsilon must be positive";
    return false;
  }
  return true;
}

int IntrinsicCalibrationResult::NumGoodViews() const {
  int n = 0;
  for (const CalibrationViewResult& v : views) n += v.board_found ? 1 : 0;
  return n;
}

std::vector<std::string> IntrinsicCalibrationResult::RejectedViews() const {
  std::vector<std::string> names;
  for (const CalibrationViewResult& v : views) {
    if (!v.board_found) names.push_back(v.name);
  }
  return names;
}

namespace {

std::string Format(const char* fmt, double a, double b) {
  char buffer[128];
  std::snprintf(buffer, sizeof(buffer), fmt, a, b);
  return buffer;
}

}  // namespace

std::string IntrinsicCalibrationResult::Report() const {
  std::ostringstream out;
  out << "Intrinsic calibration, board " << options.board.cols << "x" << options.board.rows
      << " inner corners, square " << options.board.square_size << " m, image " << image_width << "x"
      << image_height << "\n";
  out << "views: " << views.size() << " given, " << NumGoodViews() << " used, " << RejectedViews().size()
      << " rejected (board not found)\n";
  out << "RMS reprojection error: " << Format("%.4f px", rms_reprojection_error_px, 0) << "\n";
  out << "parameters (± 1 sigma):\n";
  const char* names[] = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
  const Eigen::Matrix<double, 9, 1> value = camera.ToVector();
  const Eigen::Matrix<double, 9, 1> sigma = camera_sigma.ToVector();
  for (int i = 0; i < 9; ++i) {
    if (i == 8 && !options.estimate_k3) {
      out << "  k3 = 0 (fixed)\n";
      continue;
    }
    out << "  " << names[i] << " = " << Format(i < 4 ? "%.4f ± %.4f" : "%.6f ± %.6f", value(i), sigma(i));
    if (i == 1 && options.fix_aspect_ratio) out << " (fx = fy)";
    out << "\n";
  }
  out << "per-view RMS reprojection error:\n";
  for (const CalibrationViewResult& v : views) {
    if (v.board_found) {
      out << "  " << v.name << ": " << Format("%.4f px", v.rms_reprojection_error_px, 0) << "\n";
    } else {
      out << "  " << v.name << ": rejected (board not found)\n";
    }
  }
  return out.str();
}

IntrinsicCalibrationResult CalibrateIntrinsicsFromCorners(const std::vector<CalibrationViewResult>& views,
                                                          const cv::Size& image_size,
                                                          const IntrinsicCalibrationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw CalibrationError("invalid options: " + error);
  if (image_size.width <= 0 || image_size.height <= 0) throw CalibrationError("image size must be positive");

  IntrinsicCalibrationResult result;
  result.options = options;
  result.image_width = image_size.width;
  result.image_height = image_size.height;
  result.views = views;

  const std::vector<cv::Point3f> board_points = options.board.ObjectPoints();
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  std::vector<size_t> used;  // index into result.views of each calibration view
  for (size_t i = 0; i < result.views.size(); ++i) {
    CalibrationViewResult& v = result.views[i];
    v.board_found = static_cast<int>(v.corners.size()) == options.board.NumCorners();
    if (!v.board_found) {
      v.corners.clear();
      continue;
    }
    object_points.push_back(board_points);
    image_points.push_back(v.corners);
    used.push_back(i);
  }
  const std::string board_text =
      std::to_string(options.board.cols) + "x" + std::to_string(options.board.rows);
  if (used.empty()) {
    throw CalibrationError("the " + board_text + " chessboard (inner corners) was found in none of the " +
                           std::to_string(views.size()) + " views; check the board size");
  }
  if (static_cast<int>(used.size()) < options.min_good_views) {
    throw CalibrationError("too few views: the " + board_text + " chessboard was found in " +
                           std::to_string(used.size()) + " of " + std::to_string(views.size()) +
                           " views, at least " + std::to_string(options.min_good_views) + " are needed");
  }

  // With CALIB_FIX_ASPECT_RATIO and no intrinsic guess OpenCV keeps the ratio fx/fy of the
  // input matrix, so an identity matrix means fx = fy (calib3d docs, calibrateCamera).
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat D = cv::Mat::zeros(1, 5, CV_64F);
  int flags = 0;
  if (options.fix_aspect_ratio) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (!options.estimate_k3) flags |= cv::CALIB_FIX_K3;
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat std_intrinsics, std_extrinsics, per_view_errors;
  try {
    result.rms_reprojection_error_px =
        cv::calibrateCamera(object_points, image_points, image_size, K, D, rvecs, tvecs, std_intrinsics,
                            std_extrinsics, per_view_errors, flags,
                            cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS,
                                             options.max_iterations, options.epsilon));
  } catch (const cv::Exception& e) {
    throw CalibrationError(std::string("cv::calibrateCamera failed: ") + e.what());
  }
  result.camera = FromOpenCv(K, D);
  if (!IsValid(result.camera, &error)) throw CalibrationError("calibration diverged: " + error);

  // stdDeviationsIntrinsics order: fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6 s1..s4 tx ty.
  std_intrinsics.convertTo(std_intrinsics, CV_64F);
  std_intrinsics = std_intrinsics.reshape(1, 1);
  Eigen::Matrix<double, 9, 1> sigma = Eigen::Matrix<double, 9, 1>::Zero();
  for (int i = 0; i < 9 && i < std_intrinsics.cols; ++i) sigma(i) = std_intrinsics.at<double>(0, i);
  result.camera_sigma = PinholeRadtand::FromArray(sigma.data());

  per_view_errors.convertTo(per_view_errors, CV_64F);
  for (size_t k = 0; k < used.size(); ++k) {
    CalibrationViewResult& v = result.views[used[k]];
    v.rms_reprojection_error_px = per_view_errors.at<double>(static_cast<int>(k));
    cv::Mat r, t;
    rvecs[k].convertTo(r, CV_64F);
    tvecs[k].convertTo(t, CV_64F);
    const Eigen::Vector3d w(r.at<double>(0), r.at<double>(1), r.at<double>(2));
    v.T_c_board =
        Rigid3d(ExpSO3<double>(w), Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
  }
  return result;
}

IntrinsicCalibrationResult CalibrateIntrinsics(const std::vector<CalibrationImage>& images,
                                               const IntrinsicCalibrationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw CalibrationError("invalid options: " + error);
  if (images.empty()) throw CalibrationError("no images given");
  const cv::Size size = images.front().image.size();
  std::vector<CalibrationViewResult> views;
  views.reserve(images.size());
  for (const CalibrationImage& image : images) {
    if (image.image.empty()) throw CalibrationError(image.name + ": empty image");
    if (image.image.size() != size) {
      throw CalibrationError(image.name + ": image is " + std::to_string(image.image.cols) + "x" +
                             std::to_string(image.image.rows) + ", the first one " +
                             std::to_string(size.width) + "x" + std::to_string(size.height));
    }
    CalibrationViewResult view;
    view.name = image.name;
    try {
      view.board_found = DetectChessboard(image.image, options.board, options.detector, &view.corners);
    } catch (const std::invalid_argument& e) {
      throw CalibrationError(image.name + ": " + e.what());
    }
    views.push_back(std::move(view));
  }
  return CalibrateIntrinsicsFromCorners(views, size, options);
}

}  // namespace freedog
