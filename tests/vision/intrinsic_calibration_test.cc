// Chessboard detection on synthetic images and intrinsic calibration on synthetic corners
// (the rendered end-to-end case is in tests/sim/chessboard_scenario_test.cc).
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "kinematics/rotation.h"
#include "vision/camera_model.h"
#include "vision/chessboard_detector.h"
#include "vision/intrinsic_calibration.h"

namespace freedog {
namespace {

// A distortion-free image of a board by a perspective warp of a flat board picture:
// exact pinhole geometry, so the corner truth is the homography's image of the grid.
cv::Mat SyntheticBoardImage(const ChessboardGeometry& board, const cv::Matx33d& K, const Rigid3d& T_c_board,
                            const cv::Size& size) {
  const int P = 40, B = P;  // pixels per square and border in the flat picture
  cv::Mat flat((board.rows + 1) * P + 2 * B, (board.cols + 1) * P + 2 * B, CV_8UC1, cv::Scalar(235));
  for (int j = 0; j <= board.rows; ++j) {
    for (int i = 0; i <= board.cols; ++i) {
      if ((i + j) % 2 == 0) flat(cv::Rect(B + i * P, B + j * P, P, P)).setTo(25);
    }
  }
  // Flat pixel -> board metres: the first inner corner is at B + P - 0.5 (pixel centres
  // at integers).
  // Pre-filter: the warp shrinks squares about threefold, and sampling hard edges without
  // anti-aliasing would snap them to the pixel grid (≈ 0.3 px corner errors).
  cv::GaussianBlur(flat, flat, cv::Size(0, 0), 1.5);
  const double k = board.square_size / P, o = B + P - 0.5;
  const cv::Matx33d A(k, 0, -o * k, 0, k, -o * k, 0, 0, 1);
  const Eigen::Matrix3d R = T_c_board.Rotation();
  const cv::Matx33d Rt(R(0, 0), R(0, 1), T_c_board.t.x(), R(1, 0), R(1, 1), T_c_board.t.y(), R(2, 0), R(2, 1),
                       T_c_board.t.z());
  cv::Mat image;
  cv::warpPerspective(flat, image, cv::Mat(K * Rt * A), size, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(128));
  return image;
}

Rigid3d BoardPose(double roll, double pitch, double yaw, const Eigen::Vector3d& t) {
  return Rigid3d(ExpSO3<double>(Eigen::Vector3d(roll, pitch, yaw)), t);
}

TEST(ChessboardDetectorTest, FindsCornersOfSyntheticBoard) {
  ChessboardGeometry board;  // 9x6, 25 mm
  const cv::Matx33d K(300, 0, 159.5, 0, 300, 119.5, 0, 0, 1);
  const Rigid3d T_c_board = BoardPose(0.3, -0.2, 0.1, Eigen::Vector3d(-0.1, -0.06, 0.55));
  const cv::Mat image = SyntheticBoardImage(board, K, T_c_board, cv::Size(320, 240));
  std::vector<cv::Point2f> corners;
  ASSERT_TRUE(DetectChessboard(image, board, ChessboardDetectorOptions(), &corners));
  ASSERT_EQ(static_cast<int>(corners.size()), board.NumCorners());
  PinholeRadtand camera;
  camera.fx = camera.fy = 300;
  camera.cx = 159.5;
  camera.cy = 119.5;
  const std::vector<cv::Point3f> object = board.ObjectPoints();
  double direct = 0.0, reversed = 0.0;
  const size_t n = object.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d(corners[i].x, corners[i].y);
    auto truth = [&](size_t j) {
      return Project(camera, Eigen::Vector3d(T_c_board * Eigen::Vector3d(object[j].x, object[j].y, 0.0)));
    };
    direct += (d - truth(i)).squaredNorm();
    reversed += (d - truth(n - 1 - i)).squaredNorm();
  }
  EXPECT_LT(std::sqrt(std::min(direct, reversed) / n), 0.1);
}

TEST(ChessboardDetectorTest, RejectsImagesWithoutTheBoard) {
  ChessboardGeometry board;
  std::vector<cv::Point2f> corners;
  EXPECT_FALSE(DetectChessboard(cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)), board, {}, &corners));
  const cv::Matx33d K(300, 0, 159.5, 0, 300, 119.5, 0, 0, 1);
  const cv::Mat image =
      SyntheticBoardImage(board, K, BoardPose(0, 0, 0, {-0.1, -0.06, 0.5}), cv::Size(320, 240));
  ChessboardGeometry wrong = board;
  wrong.cols = 7;
  wrong.rows = 5;
  EXPECT_FALSE(DetectChessboard(image, wrong, {}, &corners));
  EXPECT_THROW(DetectChessboard(cv::Mat(), board, {}, &corners), std::invalid_argument);
  ChessboardGeometry tiny;
  tiny.cols = 2;
  std::string error;
  EXPECT_FALSE(tiny.IsValid(&error));
}

// Corners of `num_views` board poses projected through `camera`, with Gaussian noise.
std::vector<CalibrationViewResult> SyntheticViews(const PinholeRadtand& camera,
                                                  const ChessboardGeometry& board, int num_views,
                                                  double noise_px, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<CalibrationViewResult> views;
  const Eigen::Vector3d centre((board.cols - 1) * board.square_size / 2,
                               (board.rows - 1) * board.square_size / 2, 0);
  for (int k = 0; k < num_views; ++k) {
    const Eigen::Matrix3d R = ExpSO3<double>(Eigen::Vector3d(0.6 * u(rng), 0.6 * u(rng), 0.3 * u(rng)));
    const Eigen::Vector3d p(0.12 * u(rng), 0.08 * u(rng), 0.45 + 0.1 * u(rng));
    const Rigid3d T_c_board(R, Eigen::Vector3d(p - R * centre));
    CalibrationViewResult view;
    view.name = "view" + std::to_string(k);
    for (const cv::Point3f& q : board.ObjectPoints()) {
      const Eigen::Vector2d px = Project(camera, Eigen::Vector3d(T_c_board * Eigen::Vector3d(q.x, q.y, q.z)));
      view.corners.emplace_back(px.x() + noise(rng), px.y() + noise(rng));
    }
    views.push_back(view);
  }
  return views;
}

PinholeRadtand TrueCamera() {
  PinholeRadtand c;
  c.fx = 520.0, c.fy = 516.0, c.cx = 321.0, c.cy = 243.0;
  c.k1 = -0.28, c.k2 = 0.09, c.p1 = 5e-4, c.p2 = -3e-4;
  return c;
}

TEST(IntrinsicCalibrationTest, RecoversCameraFromNoisyCorners) {
  const PinholeRadtand truth = TrueCamera();
  IntrinsicCalibrationOptions options;
  std::vector<CalibrationViewResult> views = SyntheticViews(truth, options.board, 15, 0.05, 1);
  views[3].corners.clear();  // a rejected view
  const IntrinsicCalibrationResult r = CalibrateIntrinsicsFromCorners(views, cv::Size(640, 480), options);
  EXPECT_EQ(r.NumGoodViews(), 14);
  ASSERT_EQ(r.RejectedViews().size(), 1u);
  EXPECT_EQ(r.RejectedViews()[0], "view3");
  // RMS of the 2-D residual norm: sqrt(2) times the per-axis noise.
  EXPECT_NEAR(r.rms_reprojection_error_px, 0.05 * std::sqrt(2.0), 0.01);
  EXPECT_NEAR(r.camera.fx, truth.fx, 0.001 * truth.fx);
  EXPECT_NEAR(r.camera.fy, truth.fy, 0.001 * truth.fy);
  EXPECT_NEAR(r.camera.cx, truth.cx, 1.0);
  EXPECT_NEAR(r.camera.cy, truth.cy, 1.0);
  EXPECT_NEAR(r.camera.k1, truth.k1, 0.005);
  EXPECT_EQ(r.camera.k3, 0.0);
  EXPECT_EQ(r.camera_sigma.k3, 0.0);
  // 1σ: the errors are within 5σ and the σ are small but not zero.
  EXPECT_GT(r.camera_sigma.fx, 0.0);
  EXPECT_LT(std::abs(r.camera.fx - truth.fx), 5.0 * r.camera_sigma.fx);
  EXPECT_LT(std::abs(r.camera.k1 - truth.k1), 5.0 * r.camera_sigma.k1);
  for (const CalibrationViewResult& v : r.views) {
    if (v.board_found) {
      EXPECT_NEAR(v.rms_reprojection_error_px, 0.05 * std::sqrt(2.0), 0.03) << v.name;
    }
  }
  const std::string report = r.Report();
  EXPECT_NE(report.find("view3: rejected"), std::string::npos);
  EXPECT_NE(report.find("fx = "), std::string::npos);
}

TEST(IntrinsicCalibrationTest, FixAspectRatioAndK3) {
  PinholeRadtand truth = TrueCamera();
  truth.fy = truth.fx;
  truth.k3 = -0.02;
  IntrinsicCalibrationOptions options;
  options.fix_aspect_ratio = true;
  options.estimate_k3 = true;
  const IntrinsicCalibrationResult r = CalibrateIntrinsicsFromCorners(
      SyntheticViews(truth, options.board, 15, 0.02, 2), cv::Size(640, 480), options);
  EXPECT_DOUBLE_EQ(r.camera.fx, r.camera.fy);
  EXPECT_NEAR(r.camera.fx, truth.fx, 0.001 * truth.fx);
  EXPECT_NE(r.camera.k3, 0.0);
  EXPECT_GT(r.camera_sigma.k3, 0.0);
}

TEST(IntrinsicCalibrationTest, ClearErrorsForTooFewOrNoViews) {
  IntrinsicCalibrationOptions options;
  std::vector<CalibrationViewResult> views = SyntheticViews(TrueCamera(), options.board, 4, 0.05, 3);
  try {
    CalibrateIntrinsicsFromCorners(views, cv::Size(640, 480), options);
    FAIL() << "expected CalibrationError";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("too few views"), std::string::npos) << e.what();
  }
  for (CalibrationViewResult& v : views) v.corners.clear();
  try {
    CalibrateIntrinsicsFromCorners(views, cv::Size(640, 480), options);
    FAIL() << "expected CalibrationError";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("check the board size"), std::string::npos) << e.what();
  }
  // A lower minimum accepts four views.
  options.min_good_views = 4;
  EXPECT_NO_THROW(CalibrateIntrinsicsFromCorners(SyntheticViews(TrueCamera(), options.board, 4, 0.05, 3),
                                                 cv::Size(640, 480), options));
  options.min_good_views = 0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_THROW(CalibrateIntrinsicsFromCorners(views, cv::Size(640, 480), options), CalibrationError);
  // Images of different sizes.
  EXPECT_THROW(CalibrateIntrinsics({{"a", cv::Mat(240, 320, CV_8UC1, cv::Scalar(0))},
                                    {"b", cv::Mat(480, 640, CV_8UC1, cv::Scalar(0))}},
                                   IntrinsicCalibrationOptions()),
               CalibrationError);
}

}  // namespace
}  // namespace freedog
