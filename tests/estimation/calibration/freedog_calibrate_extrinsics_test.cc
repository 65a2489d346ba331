// freedog-calibrate extrinsics, run as a process on bad datasets: each exits with status 1, a
// message naming what is missing, and writes nothing (neither the YAML nor the report).
#include <chrono>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "datasets/dataset.h"
#include "datasets/example_dataset.h"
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

  fs::path dir_;
};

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
