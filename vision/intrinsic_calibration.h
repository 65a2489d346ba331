// Intrinsic camera calibration from chessboard views (§5.2.2: "capturing frames of a
// chessboard of known geometry ... feeding these to a camera calibration function, such as
// that provided by OpenCV, allows one to solve for the complete projection parameters").
// Detection per view (views without the complete board are rejected and reported), then
// cv::calibrateCamera (Zhang's method + Levenberg–Marquardt) in its extended form, which
// also returns the 1σ standard deviations of the intrinsics and the per-view RMS errors.
#ifndef FREEDOG_VISION_INTRINSIC_CALIBRATION_H_
#define FREEDOG_VISION_INTRINSIC_CALIBRATION_H_

#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "kinematics/rigid_transform.h"
#include "vision/camera_model.h"
#include "vision/chessboard_detector.h"

namespace freedog {

// Thrown for calibration input that cannot give a result: too few good views, the board
// found in no view (usually a wrong board size), images of different sizes, invalid options.
class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct IntrinsicCalibrationOptions {
  ChessboardGeometry board;  // default 9x6 inner corners, 25 mm squares
  ChessboardDetectorOptions detector;
  // Estimate a single focal length (fx = fy; CALIB_FIX_ASPECT_RATIO with ratio 1). For
  // sensors with square pixels this removes a weakly observed parameter.
  bool fix_aspect_ratio = false;
  // Estimate k3. Off by default, as in the thesis' model (§5.2.2): with a narrow field of
  // view k3 is strongly correlated with k1, k2 and only adds variance.
  bool estimate_k3 = false;
  // Views in which the complete board must be found. Five views constrain the 8 intrinsics
  // plus 6 pose parameters per view with a reasonable margin; fewer give a fit that looks
  // good (low RMS) but generalises badly.
  int min_good_views = 5;
  // Levenberg–Marquardt stopping criteria passed to cv::calibrateCamera.
  int max_iterations = 100;
  double epsilon = 1e-12;

  bool IsValid(std::string* error) const;
};

// One input view: a name used in reports (usually the file name) and the image.
struct CalibrationImage {
  std::string name;
  cv::Mat image;
};

// What happened to one view.
struct CalibrationViewResult {
  std::string name;
  bool board_found = false;
  std::vector<cv::Point2f> corners;  // refined corners (empty when not found)
  // Only for views with board_found:
  double rms_reprojection_error_px = 0.0;  // RMS of the corner residuals of this view
  Rigid3d T_c_board;                       // board pose in the camera frame
};

struct IntrinsicCalibrationResult {
  int image_width = 0;
  int image_height = 0;
  PinholeRadtand camera;        // k3 = 0 unless estimate_k3
  PinholeRadtand camera_sigma;  // 1σ of every parameter (0 for fixed ones)
  // RMS reprojection error over all corners of all good views [px] (cv::calibrateCamera's
  // return value).
  double rms_reprojection_error_px = 0.0;
  std::vector<CalibrationViewResult> views;  // every input view, in input order
  IntrinsicCalibrationOptions options;       // the effective options

  int NumGoodViews() const;
  std::vector<std::string> RejectedViews() const;
  // Multi-line, human-readable: parameters ± 1σ, RMS, per-view errors, rejected views.
  std::string Report() const;
};

// Detects the board in every image and calibrates. Throws CalibrationError when the options
// are invalid, an image is empty, the images differ in size, the board is found in no view
// ("check the board size") or in fewer than options.min_good_views views.
IntrinsicCalibrationResult CalibrateIntrinsics(const std::vector<CalibrationImage>& images,
                                               const IntrinsicCalibrationOptions& options);

// The calibration step alone, on corners already detected (views with empty corner lists
// count as rejected). Same errors as above.
IntrinsicCalibrationResult CalibrateIntrinsicsFromCorners(const std::vector<CalibrationViewResult>& views,
                                                          const cv::Size& image_size,
                                                          const IntrinsicCalibrationOptions& options);

}  // namespace freedog

#endif  // FREEDOG_VISION_INTRINSIC_CALIBRATION_H_
