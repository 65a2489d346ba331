// freedog-calibrate all, run as a process on short simulated recordings (chessboard stills, a
// 4 s wiggle, a 6 s sway): one calibration.yaml that the dataset reader accepts, with every
// calibrated value's 1σ, near the truth; the report and both figures. Two recordings of one
// kind exit with status 1, say so, and write nothing.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "datasets/calibration.h"
#include "datasets/dataset.h"
#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"
#include "tests/run_tool.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

class FreedogCalibrateAllTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("freedog_calibrate_all_test_" +
            std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void Write(const std::string& scenario, const fs::path& path, double duration_s) {
    SimScenarioOptions options = ScenarioPreset(scenario);
    if (duration_s > 0.0) options.oscillation.duration_s = duration_s;
    WriteDataset(RunSimulation(RobotModel::LittleDog(), options, 0).dataset, path.string());
  }
  int Run(const std::string& datasets, std::string* output) {
    return RunTool(
        std::string(FREEDOG_CALIBRATE_BIN) + " all " + datasets + " --out " + (dir_ / "out").string(),
        dir_ / "log.txt", output);
  }

  fs::path dir_;
};

// Measured on seed 0 (the recordings the calibration_extrinsic and calibration_latency tests
// use): fx 0.15 px off (z 0.24), T_b_c 0.79 mm / 0.19°, td 0.04 ms. Tolerances: 2 mm / 0.3° and
// 2 ms (4–6 s recordings; the 30 s / 20 s ones of the targets reach 0.2 mm and 0.3 ms), fx
// within 2 px (0.4 %: the nominal calibration.yaml's focal is 2 % off).
TEST_F(FreedogCalibrateAllTest, OneCalibrationFileWithEveryOneSigma) {
  Write("chessboard_intrinsics", dir_ / "stills", 0.0);
  Write("wiggle_extrinsic", dir_ / "wiggle", 4.0);
  Write("sway_latency", dir_ / "sway", 6.0);
  std::string output;
  // Any order: the recordings are told apart by their content.
  ASSERT_EQ(Run("--dataset " + (dir_ / "sway").string() + " --dataset " + (dir_ / "stills").string() +
                    " --dataset " + (dir_ / "wiggle").string(),
                &output),
            0)
      << output;
  const Calibration c = ReadCalibrationYaml((dir_ / "out" / "calibration.yaml").string(), "calibration.yaml");
  const Calibration truth =
      ReadCalibrationYaml((dir_ / "wiggle" / "truth" / "calibration.yaml").string(), "truth");
  ASSERT_TRUE(c.camera && c.T_b_c && c.td_s);
  EXPECT_NEAR(c.camera->fx, truth.camera->fx, 2.0);
  EXPECT_LT((c.T_b_c->translation - truth.T_b_c->translation).norm(), 0.002);
  EXPECT_LT(Eigen::AngleAxisd(truth.T_b_c->rotation.conjugate() * c.T_b_c->rotation).angle(),
            0.3 * M_PI / 180.0);
  EXPECT_NEAR(*c.td_s, *truth.td_s, 0.002);
  for (const char* key : {"fx", "fy", "cx", "cy", "k1", "T_b_c_x", "T_b_c_rz", "td_s"}) {
    ASSERT_TRUE(c.sigma.count(key)) << key;
    EXPECT_GT(c.sigma.at(key), 0.0) << key;
  }
  if (output.find("Against") != std::string::npos) std::printf("%s", output.substr(output.find("Against")).c_str());
  EXPECT_FALSE(c.noise.empty());  // the IMU and noise figures of the wiggle's calibration.yaml
  for (const char* file : {"report.md", "reprojection.png", "T_b_c_frames.png", "latency.png"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / file)) << file;

  // Two stills: refused, nothing written.
  fs::remove_all(dir_ / "out");
  EXPECT_EQ(Run("--dataset " + (dir_ / "stills").string() + " --dataset " + (dir_ / "stills").string() +
                    " --dataset " + (dir_ / "wiggle").string(),
                &output),
            1)
      << output;
  EXPECT_NE(output.find("both intrinsics recordings"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

}  // namespace
}  // namespace freedog
