// freedog-calibrate latency, run as a process: on a short simulated sway it writes td with its
// 1σ (YAML), the report and the curves before and after alignment (PNG); a sway that does not
// sway and a missing dataset exit with status 1, a message saying why, and write nothing.
#include <chrono>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "datasets/dataset.h"
#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"
#include "tests/run_tool.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

class FreedogCalibrateLatencyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("freedog_calibrate_latency_test_" +
            std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(dir_ / "out");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A 6 s sway_latency (usb, td −60 ms); amplitude 0 keeps the body still.
  void WriteSway(const fs::path& path, double amplitude_m) {
    SimScenarioOptions options = ScenarioPreset("sway_latency");
    options.oscillation.duration_s = 6.0;
    options.oscillation.amplitude_m = Eigen::Vector3d(0.0, amplitude_m, 0.0);
    WriteDataset(RunSimulation(RobotModel::LittleDog(), options, 0).dataset, path.string());
  }

  int Run(const fs::path& dataset, std::string* output) {
    return RunTool(std::string(FREEDOG_CALIBRATE_BIN) + " latency " + dataset.string() + " --out " +
                       (dir_ / "out" / "td.yaml").string(),
                   dir_ / "log.txt", output);
  }

  fs::path dir_;
};

// The library test measured the refinement at −60.02 ms on this run (1σ 0.8 ms): within 2 ms
// of the truth (a 6 s sway; the 20 s one of the target reaches 1 ms) and within 3σ.
TEST_F(FreedogCalibrateLatencyTest, WritesTdTheReportAndTheCurves) {
  WriteSway(dir_ / "ds", 0.02);
  std::string output;
  ASSERT_EQ(Run(dir_ / "ds", &output), 0) << output;
  EXPECT_NE(output.find("tracking the board"), std::string::npos) << output;  // progress
  EXPECT_NE(output.find("| thesis phase offset"), std::string::npos) << output;
  const YAML::Node yaml = YAML::LoadFile((dir_ / "out" / "td.yaml").string());
  EXPECT_EQ(yaml["method"].as<std::string>(), "joint");
  const double td = yaml["td_s"].as<double>(), sigma = yaml["td_sigma_s"].as<double>();
  EXPECT_NEAR(td, -0.060, 0.002) << output;
  EXPECT_GT(sigma, 0.0);
  EXPECT_LT(std::abs(td + 0.060), 3.0 * sigma + 1e-4);
  EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / "td.md"));
  EXPECT_GT(fs::file_size(dir_ / "out" / "td.png"), 1000u);
}

TEST_F(FreedogCalibrateLatencyTest, NoSwayAndNoDatasetAreNamed) {
  WriteSway(dir_ / "still", 0.0);
  std::string output;
  EXPECT_EQ(Run(dir_ / "still", &output), 1) << output;
  EXPECT_NE(output.find("no sway"), std::string::npos) << output;
  EXPECT_TRUE(fs::is_empty(dir_ / "out"));
  EXPECT_EQ(Run(dir_ / "missing", &output), 1) << output;
  EXPECT_NE(output.find("cannot read dataset"), std::string::npos) << output;
  EXPECT_TRUE(fs::is_empty(dir_ / "out"));
}

}  // namespace
}  // namespace freedog
