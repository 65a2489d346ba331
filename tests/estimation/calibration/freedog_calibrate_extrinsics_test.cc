// freedog-calibrate extrinsics, run as a process: on a short simulated wiggle it writes the YAML
// (T_b_c near the truth, with 1σ) and the Markdown report beside it; on bad datasets it exits
// with status 1, a message naming what is missing, and writes nothing (neither file).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "datasets/dataset.h"
#include "datasets/example_dataset.h"
#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"
#include "tests/run_tool.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

class FreedogCalibrateExtrinsicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("freedog_calibrate_extrinsics_test_" +
            std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(dir_ / "out");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `extrinsics DATASET --out out/T_b_c.yaml`; expects failure and no output.
  std::string RunExpectingFailure(const fs::path& dataset) {
    std::string output;
    const int status = RunTool(std::string(FREEDOG_CALIBRATE_BIN) + " extrinsics " + dataset.string() +
                                   " --out " + (dir_ / "out" / "T_b_c.yaml").string(),
                               dir_ / "log.txt", &output);
    EXPECT_EQ(status, 1) << output;
    EXPECT_TRUE(fs::is_empty(dir_ / "out")) << "a failed run wrote output";
    return output;
  }

  // A short wiggle_extrinsic with calibrated intrinsics and td in calibration.yaml.
  // calibrated = false keeps freedog-sim's nominal calibration.yaml (focal +-2 %, td +-20 ms).
  void WriteWiggle(const fs::path& path, double duration_s, bool yaw_only = false, bool calibrated = true) {
    SimScenarioOptions options = ScenarioPreset("wiggle_extrinsic");
    options.oscillation.duration_s = duration_s;
    if (calibrated) {
      options.camera_options.nominal_focal_error = 0.0;
      options.camera_options.nominal_principal_point_error_px = 0.0;
      options.camera_options.nominal_distortion_error = 0.0;
      options.camera_options.nominal_td_error_s = 0.0;
    }
    if (yaw_only) options.oscillation.amplitude_rad = Eigen::Vector3d(0.0, 0.0, 0.1);
    WriteDataset(RunSimulation(RobotModel::LittleDog(), options, 0).dataset, path.string());
  }

  fs::path dir_;
};

// 4 s of wiggle (as calibration_extrinsic_test, which measured the joint refinement at
// 1.1 mm / 0.17° and td within 0.3 ms on this seed): the YAML holds the joint T_b_c within
// 2 mm / 0.3° of the truth and td within 1 ms, with their 1σ, and the report lists every
// method with its error.
TEST_F(FreedogCalibrateExtrinsicsTest, WritesTheYamlAndTheReport) {
  WriteWiggle(dir_ / "ds", 4.0);
  std::string output;
  const int status = RunTool(std::string(FREEDOG_CALIBRATE_BIN) + " extrinsics " + (dir_ / "ds").string() +
                                 " --out " + (dir_ / "out" / "T_b_c.yaml").string(),
                             dir_ / "log.txt", &output);
  ASSERT_EQ(status, 0) << output;
  EXPECT_NE(output.find("detecting the board"), std::string::npos) << output;  // progress
  EXPECT_NE(output.find("| thesis RANSAC"), std::string::npos) << output;
  EXPECT_NE(output.find("| OpenCV Daniilidis"), std::string::npos) << output;
  ASSERT_TRUE(fs::is_regular_file(dir_ / "out" / "T_b_c.md"));
  const YAML::Node yaml = YAML::LoadFile((dir_ / "out" / "T_b_c.yaml").string());
  const YAML::Node T = yaml["transforms"]["T_b_c"];
  ASSERT_TRUE(T) << output;
  const Calibration truth =
      ReadCalibrationYaml((dir_ / "ds" / "truth" / "calibration.yaml").string(), "truth");
  const Eigen::Vector3d t(T["translation"][0].as<double>(), T["translation"][1].as<double>(),
                          T["translation"][2].as<double>());
  const Eigen::Quaterniond q(T["quaternion_wxyz"][0].as<double>(), T["quaternion_wxyz"][1].as<double>(),
                             T["quaternion_wxyz"][2].as<double>(), T["quaternion_wxyz"][3].as<double>());
  EXPECT_LT((t - truth.T_b_c->translation).norm(), 0.002);
  EXPECT_LT(Eigen::AngleAxisd(truth.T_b_c->rotation.conjugate() * q).angle(), 0.3 * 3.14159265 / 180.0);
  EXPECT_GT(T["translation_sigma"][0].as<double>(), 0.0);
  EXPECT_EQ(yaml["covariance_ok"].as<bool>(), true);
  EXPECT_EQ(yaml["model"].as<std::string>(), "joint");
  EXPECT_NEAR(yaml["td_s"].as<double>(), *truth.td_s, 0.001);
  EXPECT_GT(yaml["td_sigma_s"].as<double>(), 0.0);
  EXPECT_NE(output.find("| ours joint, corners (written)"), std::string::npos) << output;
  // The files are the only ones there (no temporaries left).
  int files = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir_ / "out"))
    files += entry.is_regular_file();
  EXPECT_EQ(files, 2);
}

// An OpenCV FileStorage YAML of `c`, as `freedog-calibrate intrinsics` writes one.
void WriteIntrinsics(const CameraIntrinsics& c, const fs::path& path, bool with_matrix = true) {
  std::ofstream out(path);
  out << "%YAML:1.0\n---\nimage_width: " << c.image_width << "\nimage_height: " << c.image_height << "\n";
  out.precision(17);
  if (with_matrix) {
    out << "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ " << c.fx << ", 0., "
        << c.cx << ", 0., " << c.fy << ", " << c.cy << ", 0., 0., 1. ]\n";
  }
  out << "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: " << c.distortion.size()
      << "\n   dt: d\n   data: [ ";
  for (size_t i = 0; i < c.distortion.size(); ++i) out << (i ? ", " : "") << c.distortion[i];
  out << " ]\n";
}

// calibration.yaml as freedog-sim writes it (nominal intrinsics and td), overridden with the
// intrinsics and latency calibrated first: the same 2 mm as a calibrated dataset
// (same seed and run as WritesTheYamlAndTheReport), and the report states the td used.
// Without the overrides the same run ends 15.9 mm / 2.4° off (measured), so the bound tells.
TEST_F(FreedogCalibrateExtrinsicsTest, IntrinsicsAndTdOverrideTheDatasets) {
  WriteWiggle(dir_ / "ds", 4.0, /*yaw_only=*/false, /*calibrated=*/false);
  const Calibration truth =
      ReadCalibrationYaml((dir_ / "ds" / "truth" / "calibration.yaml").string(), "truth");
  WriteIntrinsics(*truth.camera, dir_ / "camera.yaml");
  std::string output;
  const std::string td = std::to_string(*truth.td_s);
  const int status = RunTool(std::string(FREEDOG_CALIBRATE_BIN) + " extrinsics " + (dir_ / "ds").string() +
                                 " --intrinsics " + (dir_ / "camera.yaml").string() + " --td " + td +
                                 " --out " + (dir_ / "out" / "T_b_c.yaml").string(),
                             dir_ / "log.txt", &output);
  ASSERT_EQ(status, 0) << output;
  char td_ms[32];
  std::snprintf(td_ms, sizeof(td_ms), "td %.1f ms", *truth.td_s * 1e3);
  EXPECT_NE(output.find(td_ms), std::string::npos) << output;
  const YAML::Node T = YAML::LoadFile((dir_ / "out" / "T_b_c.yaml").string())["transforms"]["T_b_c"];
  const Eigen::Vector3d t(T["translation"][0].as<double>(), T["translation"][1].as<double>(),
                          T["translation"][2].as<double>());
  EXPECT_LT((t - truth.T_b_c->translation).norm(), 0.002);
  // An intrinsics file without its camera matrix is named, and nothing is written.
  fs::remove_all(dir_ / "out");
  fs::create_directories(dir_ / "out");
  WriteIntrinsics(*truth.camera, dir_ / "bad.yaml", /*with_matrix=*/false);
  const int bad = RunTool(std::string(FREEDOG_CALIBRATE_BIN) + " extrinsics " + (dir_ / "ds").string() +
                              " --intrinsics " + (dir_ / "bad.yaml").string() + " --out " +
                              (dir_ / "out" / "T_b_c.yaml").string(),
                          dir_ / "log.txt", &output);
  EXPECT_EQ(bad, 1) << output;
  EXPECT_NE(output.find("'camera_matrix'"), std::string::npos) << output;
  EXPECT_TRUE(fs::is_empty(dir_ / "out"));
}

// The body only yaws (2.3° RMS; the physics adds 0.06° / 0.04° RMS about the other axes,
// enough to pass the hand-eye solver's 2° axis-spread check): AX = XB then lands 83 mm / 18°
// off with a 1σ of 255 mm / 5.3° (measured), so the tool refuses it and names the motion,
// while the baseline alone would have been 0.18 mm off; nothing is written.
TEST_F(FreedogCalibrateExtrinsicsTest, RotationAboutOneAxisIsNamed) {
  WriteWiggle(dir_ / "ds", 2.0, /*yaw_only=*/true);
  const std::string output = RunExpectingFailure(dir_ / "ds");
  EXPECT_NE(output.find("calibration failed"), std::string::npos) << output;
  EXPECT_NE(output.find("about one axis only"), std::string::npos) << output;
}

// The example dataset tracks a rig named "board", not "chessboard".
TEST_F(FreedogCalibrateExtrinsicsTest, NoMocapChessboardIsNamed) {
  WriteDataset(MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 3.0, 1),
               (dir_ / "ds").string());
  const std::string output = RunExpectingFailure(dir_ / "ds");
  EXPECT_NE(output.find("no object 'chessboard'"), std::string::npos) << output;
  EXPECT_NE(output.find("board, body"), std::string::npos) << output;  // what it does hold
}

// With the rig renamed, the 64x48 images show no chessboard.
TEST_F(FreedogCalibrateExtrinsicsTest, NoDetectedBoardIsNamed) {
  Dataset dataset = MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 3.0, 1);
  for (MocapSample& s : dataset.mocap) {
    if (s.object == "board") s.object = "chessboard";
  }
  WriteDataset(dataset, (dir_ / "ds").string());
  const std::string output = RunExpectingFailure(dir_ / "ds");
  EXPECT_NE(output.find("shows the complete 9x6 chessboard"), std::string::npos) << output;
}

TEST_F(FreedogCalibrateExtrinsicsTest, MissingDatasetAndNoCameraAreNamed) {
  std::string output = RunExpectingFailure(dir_ / "nowhere");
  EXPECT_NE(output.find("cannot read dataset"), std::string::npos) << output;
  Dataset dataset = MakeExampleDataset(LittleDogJointNames(), LittleDogFootNames(), 3.0, 1);
  dataset.frames.clear();
  dataset.frame_images.clear();
  WriteDataset(dataset, (dir_ / "ds").string());
  output = RunExpectingFailure(dir_ / "ds");
  EXPECT_NE(output.find("no cam0 frames"), std::string::npos) << output;
}

}  // namespace
}  // namespace freedog
