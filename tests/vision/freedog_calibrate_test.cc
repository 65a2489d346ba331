// freedog-calibrate intrinsics, run as a process on synthetic chessboard images: success
// writes the OpenCV-style YAML; bad input (wrong board size, too few views, empty glob,
// unreadable image) exits non-zero with a message naming the problem and writes nothing.
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "kinematics/rotation.h"
#include "tests/run_tool.h"
#include "vision/chessboard_detector.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

// A distortion-free view of a 9x6, 25 mm board by a perspective warp of a flat picture.
cv::Mat BoardImage(const Eigen::Vector3d& w, const Eigen::Vector3d& centre_c) {
  const ChessboardGeometry board;
  const int P = 40, B = P;
  cv::Mat flat((board.rows + 1) * P + 2 * B, (board.cols + 1) * P + 2 * B, CV_8UC1, cv::Scalar(235));
  for (int j = 0; j <= board.rows; ++j) {
    for (int i = 0; i <= board.cols; ++i) {
      if ((i + j) % 2 == 0) flat(cv::Rect(B + i * P, B + j * P, P, P)).setTo(25);
    }
  }
  // Pre-filter: the warp shrinks squares about threefold, and sampling hard edges without
  // anti-aliasing would snap them to the pixel grid (≈ 0.3 px corner errors).
  cv::GaussianBlur(flat, flat, cv::Size(0, 0), 1.5);
  const double k = board.square_size / P, o = B + P - 0.5;
  const cv::Matx33d A(k, 0, -o * k, 0, k, -o * k, 0, 0, 1);
  const Eigen::Matrix3d R = ExpSO3<double>(w);
  const Eigen::Vector3d t = centre_c - R * Eigen::Vector3d(4 * board.square_size, 2.5 * board.square_size, 0);
  const cv::Matx33d Rt(R(0, 0), R(0, 1), t.x(), R(1, 0), R(1, 1), t.y(), R(2, 0), R(2, 1), t.z());
  const cv::Matx33d K(300, 0, 159.5, 0, 300, 119.5, 0, 0, 1);
  cv::Mat image;
  cv::warpPerspective(flat, image, cv::Mat(K * Rt * A), cv::Size(320, 240), cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar(128));
  return image;
}

class FreedogCalibrateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("freedog_calibrate_test_" +
            std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(dir_ / "images");
    const double tilts[8][3] = {{0.3, 0, 0},     {-0.3, 0, 0},       {0, 0.35, 0},       {0, -0.35, 0.1},
                                {0.2, 0.2, 0.2}, {-0.25, 0.2, -0.1}, {0.25, -0.25, 0.3}, {0, 0, 0}};
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d centre(0.03 * ((k % 3) - 1), 0.02 * ((k % 2) * 2 - 1), 0.5 + 0.03 * (k % 3));
      cv::imwrite((dir_ / "images" / ("view" + std::to_string(k) + ".png")).string(),
                  BoardImage(Eigen::Vector3d(tilts[k][0], tilts[k][1], tilts[k][2]), centre));
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs the tool with `args`; returns the exit status and fills `output` (stdout + stderr).
  int Run(const std::string& args, std::string* output = nullptr) {
    return RunTool(std::string(FREEDOG_CALIBRATE_BIN) + " " + args, dir_ / "log.txt", output);
  }

  fs::path dir_;
};

TEST_F(FreedogCalibrateTest, WritesOpenCvYamlOnSuccess) {
  const fs::path out = dir_ / "camera.yaml";
  std::string output;
  ASSERT_EQ(Run("intrinsics --images " + (dir_ / "images").string() +
                    " --board 9x6 --square 0.025 --fix-aspect --out " + out.string(),
                &output),
            0)
      << output;
  EXPECT_NE(output.find("RMS reprojection error"), std::string::npos) << output;
  cv::FileStorage file(out.string(), cv::FileStorage::READ);
  ASSERT_TRUE(file.isOpened());
  EXPECT_EQ(static_cast<int>(file["image_width"]), 320);
  EXPECT_EQ(static_cast<int>(file["image_height"]), 240);
  EXPECT_EQ(static_cast<int>(file["board_width"]), 9);
  EXPECT_EQ(static_cast<int>(file["board_height"]), 6);
  EXPECT_EQ(static_cast<int>(file["nr_of_frames"]), 8);
  EXPECT_DOUBLE_EQ(static_cast<double>(file["square_size"]), 0.025);
  cv::Mat K, D, errors, sigma;
  file["camera_matrix"] >> K;
  file["distortion_coefficients"] >> D;
  file["per_view_reprojection_errors"] >> errors;
  file["intrinsics_std_deviations"] >> sigma;
  EXPECT_NEAR(K.at<double>(0, 0), 300.0, 3.0);
  EXPECT_DOUBLE_EQ(K.at<double>(0, 0), K.at<double>(1, 1));
  EXPECT_EQ(D.total(), 5u);
  EXPECT_EQ(errors.total(), 8u);
  EXPECT_EQ(sigma.total(), 9u);
  EXPECT_LT(static_cast<double>(file["avg_reprojection_error"]), 0.2);
  EXPECT_FALSE(static_cast<std::string>(file["calibration_time"]).empty());
  // No temporary file is left next to the output.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) files += entry.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 2);  // camera.yaml and log.txt

  // A glob pattern selects the same images.
  const fs::path out2 = dir_ / "camera2.yaml";
  EXPECT_EQ(
      Run("intrinsics --images '" + (dir_ / "images" / "view*.png").string() + "' --out " + out2.string()),
      0);
  EXPECT_TRUE(fs::exists(out2));
  // Unquoted, the shell expands the pattern into one argument per file.
  const fs::path out3 = dir_ / "camera3.yaml";
  EXPECT_EQ(
      Run("intrinsics --images " + (dir_ / "images" / "view*.png").string() + " --out " + out3.string()), 0);
  EXPECT_TRUE(fs::exists(out3));
}

TEST_F(FreedogCalibrateTest, WrongBoardSizeFailsAndWritesNothing) {
  const fs::path out = dir_ / "camera.yaml";
  std::string output;
  EXPECT_NE(Run("intrinsics --images " + (dir_ / "images").string() + " --board 7x5 --out " + out.string(),
                &output),
            0);
  EXPECT_NE(output.find("check the board size"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(FreedogCalibrateTest, TooFewViewsFailsAndWritesNothing) {
  for (int k = 3; k < 8; ++k) fs::remove(dir_ / "images" / ("view" + std::to_string(k) + ".png"));
  const fs::path out = dir_ / "camera.yaml";
  std::string output;
  EXPECT_NE(Run("intrinsics --images " + (dir_ / "images").string() + " --out " + out.string(), &output), 0);
  EXPECT_NE(output.find("too few views"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(FreedogCalibrateTest, BadInputIsNamed) {
  const fs::path out = dir_ / "camera.yaml";
  std::string output;
  EXPECT_NE(Run("intrinsics --images '" + (dir_ / "nothing" / "*.png").string() + "' --out " + out.string(),
                &output),
            0);
  EXPECT_NE(output.find("no files match"), std::string::npos) << output;
  {
    std::ofstream garbage(dir_ / "images" / "broken.png");
    garbage << "not a png";
  }
  EXPECT_NE(Run("intrinsics --images " + (dir_ / "images").string() + " --out " + out.string(), &output), 0);
  EXPECT_NE(output.find("broken.png"), std::string::npos) << output;
  EXPECT_NE(Run("intrinsics --images " + (dir_ / "images").string() + " --board nine --out " + out.string(),
                &output),
            0);
  EXPECT_NE(output.find("--board"), std::string::npos) << output;
  EXPECT_NE(Run("intrinsics --dataset " + (dir_ / "images").string() + " --out " + out.string(), &output), 0);
  EXPECT_NE(output.find("cannot read dataset"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(FreedogCalibrateTest, HelpListsEverySubcommandAndMissingArgumentsAreUsageErrors) {
  std::string output;
  EXPECT_EQ(Run("--help", &output), 0);
  for (const char* cmd : {"intrinsics", "hand-eye", "extrinsics", "latency", "all"})
    EXPECT_NE(output.find(cmd), std::string::npos) << cmd << "\n" << output;
  // Without their required arguments: a usage error naming what is missing, not a crash.
  EXPECT_NE(Run("latency", &output), 0);
  EXPECT_NE(output.find("dataset"), std::string::npos) << output;
  EXPECT_NE(Run("all", &output), 0);
  EXPECT_NE(output.find("--dataset"), std::string::npos) << output;
}

}  // namespace
}  // namespace freedog
