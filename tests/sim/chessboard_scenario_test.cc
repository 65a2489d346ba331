// The chessboard intrinsics scenario: deterministic per seed, consistent truth, and
// calibrating on its stills (in-process and through freedog-calibrate) recovers the true
// intrinsics (§5.2.2).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "datasets/dataset.h"
#include "datasets/sim/chessboard_scenario.h"
#include "vision/camera_model.h"
#include "vision/intrinsic_calibration.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

std::vector<CalibrationImage> Images(const Dataset& d) {
  std::vector<CalibrationImage> images;
  for (size_t i = 0; i < d.frames.size(); ++i) images.push_back({d.frames[i].file, d.frame_images[i].pixels});
  return images;
}

TEST(ChessboardScenarioTest, DeterministicPerSeedWithConsistentTruth) {
  ChessboardScenarioOptions options;
  options.num_views = 3;
  options.renderer.supersampling = 2;
  std::vector<ChessboardView> views;
  const Dataset a = MakeChessboardIntrinsicsDataset(options, &views);
  const Dataset b = MakeChessboardIntrinsicsDataset(options);
  ASSERT_EQ(a.frames.size(), 3u);
  ASSERT_EQ(views.size(), 3u);
  for (size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_EQ(a.frames[i].file, b.frames[i].file);
    EXPECT_EQ(cv::norm(a.frame_images[i].pixels, b.frame_images[i].pixels, cv::NORM_INF), 0.0);
  }
  options.seed = 2;
  const Dataset c = MakeChessboardIntrinsicsDataset(options);
  EXPECT_GT(cv::norm(a.frame_images[0].pixels, c.frame_images[0].pixels, cv::NORM_INF), 0.0);

  EXPECT_EQ(a.info.scenario, "chessboard_intrinsics");
  ASSERT_TRUE(a.truth.calibration && a.truth.calibration->camera && a.calibration.camera);
  EXPECT_EQ(FromIntrinsics(*a.truth.calibration->camera).ToVector(), options.camera.ToVector());
  const PinholeRadtand nominal = FromIntrinsics(*a.calibration.camera);
  EXPECT_NE(nominal.fx, options.camera.fx);
  EXPECT_LT(std::abs(nominal.fx / options.camera.fx - 1.0), options.nominal_focal_error + 1e-12);
  // Mocap: body and board at every still; the board pose matches the view truth.
  ASSERT_EQ(a.mocap.size(), 6u);
  EXPECT_EQ(a.mocap[1].object, "chessboard");
  EXPECT_LT((a.mocap[1].p - views[0].T_w_board.t).norm(), 1e-12);
}

TEST(ChessboardScenarioTest, OptionsValidation) {
  ChessboardScenarioOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.max_distance = 0.1;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_THROW(MakeChessboardIntrinsicsDataset(options), std::invalid_argument);
}

// Calibration on the default scenario (24 stills): the acceptance figures, then the same
// through the command-line tool on the written dataset.
TEST(ChessboardScenarioTest, CalibrationRecoversTrueIntrinsics) {
  ChessboardScenarioOptions options;  // defaults: 24 views, 640x480, seed 1
  const auto t0 = std::chrono::steady_clock::now();
  const Dataset dataset = MakeChessboardIntrinsicsDataset(options);
  const auto t1 = std::chrono::steady_clock::now();
  ASSERT_GE(dataset.frames.size(), 20u);

  IntrinsicCalibrationOptions calibration;
  calibration.board.cols = options.board_cols;
  calibration.board.rows = options.board_rows;
  calibration.board.square_size = options.square_size;
  const IntrinsicCalibrationResult result = CalibrateIntrinsics(Images(dataset), calibration);
  const auto t2 = std::chrono::steady_clock::now();
  const PinholeRadtand& truth = options.camera;
  const PinholeRadtand& c = result.camera;
  std::printf("%s", result.Report().c_str());
  std::printf(
      "relative errors: fx %.4f%% fy %.4f%% cx %.4f%% cy %.4f%%; k1 %+.5f k2 %+.5f p1 %+.6f p2 %+.6f\n",
      100 * (c.fx / truth.fx - 1), 100 * (c.fy / truth.fy - 1), 100 * (c.cx / truth.cx - 1),
      100 * (c.cy / truth.cy - 1), c.k1 - truth.k1, c.k2 - truth.k2, c.p1 - truth.p1, c.p2 - truth.p2);
  std::printf("dataset %.2f s, detection + calibration %.2f s\n",
              std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count());
  EXPECT_EQ(result.NumGoodViews(), static_cast<int>(dataset.frames.size()));
  EXPECT_LT(result.rms_reprojection_error_px, 0.2);
  EXPECT_LT(std::abs(c.fx / truth.fx - 1.0), 0.002);
  EXPECT_LT(std::abs(c.fy / truth.fy - 1.0), 0.002);
  EXPECT_LT(std::abs(c.cx / truth.cx - 1.0), 0.002);
  EXPECT_LT(std::abs(c.cy / truth.cy - 1.0), 0.002);
  EXPECT_LT(std::abs(c.k1 - truth.k1), 0.01);
  // The 1σ figures are plausible: the errors are within 5σ.
  EXPECT_LT(std::abs(c.fx - truth.fx), 5.0 * result.camera_sigma.fx + 0.05);
  EXPECT_GT(result.camera_sigma.fx, 0.0);

#ifdef FREEDOG_CALIBRATE_BIN
  const fs::path dir =
      fs::temp_directory_path() /
      ("freedog_chessboard_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
       std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  WriteDataset(dataset, (dir / "dataset").string());
  const fs::path out = dir / "camera.yaml";
  const std::string command = std::string(FREEDOG_CALIBRATE_BIN) + " intrinsics --dataset " +
                              (dir / "dataset").string() + " --board 9x6 --square 0.025 --out " +
                              out.string() + " > " + (dir / "log.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  cv::FileStorage file(out.string(), cv::FileStorage::READ);
  ASSERT_TRUE(file.isOpened());
  cv::Mat K, D;
  file["camera_matrix"] >> K;
  file["distortion_coefficients"] >> D;
  EXPECT_EQ(static_cast<int>(file["nr_of_frames"]), result.NumGoodViews());
  EXPECT_NEAR(K.at<double>(0, 0), c.fx, 1e-6);  // the PNG round trip is lossless
  EXPECT_NEAR(D.at<double>(0, 0), c.k1, 1e-9);
  file.release();
  fs::remove_all(dir);
#endif
}

}  // namespace
}  // namespace freedog
