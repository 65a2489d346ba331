// freedog-calibrate hand-eye, run as a process on synthetic eye-in-hand stops written in the
// freedog pose-list format: a good run writes the YAML (X, the target pose, their 1σ, the
// residual medians, the number of stops) and a report; bad input (a stop missing from one
// file, a malformed field, motions about one axis only, a missing output folder) exits
// non-zero with a message naming the problem and writes nothing.
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "estimation/calibration/hand_eye_io.h"
#include "tests/estimation/calibration/hand_eye_test_poses.h"
#include "tests/run_tool.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

class FreedogCalibrateHandEyeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("freedog_calibrate_hand_eye_test_" +
            std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(dir_);
    std::mt19937_64 rng(21);
    T_b_c_ = RandomPose(rng, 10 * kDeg, 50 * kDeg, 0.05, 0.5);
    const Rigid3d T_w_t = RandomPose(rng, 5 * kDeg, 85 * kDeg, 0.5, 3.5);
    for (int i = 0; i < 15; ++i) {
      const Rigid3d T_w_b = RandomPose(rng, 5 * kDeg, 90 * kDeg, 0.5, 1.5);
      const Rigid3d T_c_t = T_b_c_.Inverse() * T_w_b.Inverse() * T_w_t;
      body_.push_back({100 + i, Perturb(rng, T_w_b, 0.001, 0.001)});
      camera_.push_back({100 + i, Perturb(rng, T_c_t, 0.002, 0.005)});
    }
    WritePoseList((dir_ / "body.txt").string(), body_, "T_w_b");
    WritePoseList((dir_ / "camera.txt").string(), camera_, "T_c_t");
  }
  void TearDown() override { fs::remove_all(dir_); }

  int Run(const std::string& args, std::string* output = nullptr) {
    return RunTool(std::string(FREEDOG_CALIBRATE_BIN) + " " + args, dir_ / "log.txt", output);
  }
  std::string Files(const std::string& body = "body.txt", const std::string& camera = "camera.txt") const {
    return " --body-poses " + (dir_ / body).string() + " --camera-poses " + (dir_ / camera).string();
  }

  fs::path dir_;
  Rigid3d T_b_c_;
  std::vector<KeyedPose> body_, camera_;
};

Rigid3d TransformFrom(const YAML::Node& node) {
  const YAML::Node t = node["translation"], q = node["quaternion_wxyz"];
  return Rigid3d(
      Eigen::Quaterniond(q[0].as<double>(), q[1].as<double>(), q[2].as<double>(), q[3].as<double>()),
      Eigen::Vector3d(t[0].as<double>(), t[1].as<double>(), t[2].as<double>()));
}

TEST_F(FreedogCalibrateHandEyeTest, WritesTheCalibrationOnSuccess) {
  const fs::path out = dir_ / "hand_eye.yaml";
  std::string output;
  ASSERT_EQ(Run("hand-eye" + Files() + " --out " + out.string(), &output), 0) << output;
  EXPECT_NE(output.find("Hand-eye calibration (ax=xb), 15 stops"), std::string::npos) << output;
  EXPECT_NE(output.find("residual of A_i X = Z B_i: median"), std::string::npos) << output;
  const YAML::Node yaml = YAML::LoadFile(out.string());
  EXPECT_EQ(yaml["model"].as<std::string>(), "ax=xb");
  EXPECT_EQ(yaml["stops"].as<int>(), 15);
  const YAML::Node X = yaml["transforms"]["T_b_c"];
  ASSERT_TRUE(X) << output;
  const Rigid3d T_b_c = TransformFrom(X);
  EXPECT_LT(RotationError(T_b_c, T_b_c_), 1e-2);
  EXPECT_LT(TranslationError(T_b_c, T_b_c_), 0.025);
  EXPECT_EQ(X["matrix"].size(), 4u);
  EXPECT_EQ(X["translation_sigma"].size(), 3u);
  EXPECT_GT(X["rotation_sigma"][0].as<double>(), 0.0);
  EXPECT_TRUE(yaml["transforms"]["T_w_t"]);
  EXPECT_GT(yaml["residuals"]["translation_median_m"].as<double>(), 0.0);
  EXPECT_LT(yaml["residuals"]["translation_median_m"].as<double>(), 0.03);
  // No temporary file is left beside the output.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) files += entry.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 4);  // body.txt, camera.txt, log.txt, hand_eye.yaml

  // AX = ZB on the same stops: Z = T_c_b is the inverse of T_b_c.
  const fs::path out2 = dir_ / "robot_world.yaml";
  ASSERT_EQ(Run("hand-eye --model ax=zb" + Files() + " --out " + out2.string(), &output), 0) << output;
  const YAML::Node zb = YAML::LoadFile(out2.string());
  const Rigid3d T_c_b = TransformFrom(zb["transforms"]["T_c_b"]);
  EXPECT_LT(RotationError(T_c_b.Inverse(), T_b_c_), 1e-2);
  EXPECT_TRUE(zb["transforms"]["T_t_w"]);
}

TEST_F(FreedogCalibrateHandEyeTest, BadInputFailsWithAReasonAndWritesNothing) {
  const fs::path out = dir_ / "hand_eye.yaml";
  std::string output;
  // A stop missing from the camera file.
  std::vector<KeyedPose> fewer(camera_.begin(), camera_.end() - 1);
  WritePoseList((dir_ / "fewer.txt").string(), fewer);
  EXPECT_EQ(Run("hand-eye" + Files("body.txt", "fewer.txt") + " --out " + out.string(), &output), 1);
  EXPECT_NE(output.find("stop 114 is in"), std::string::npos) << output;
  // A malformed field: file, line and field are named.
  {
    std::ofstream bad(dir_ / "bad.txt");
    bad << "# T_c_t\n0 0.1 0.2 0.3 1 0 0 0\n1 0.1 0.2 0.3 one 0 0 0\n";
  }
  EXPECT_EQ(Run("hand-eye" + Files("body.txt", "bad.txt") + " --out " + out.string(), &output), 1);
  EXPECT_NE(output.find("bad.txt:3: qw: 'one' is not a finite number"), std::string::npos) << output;
  // Motions about one axis only: what cannot be determined is named.
  std::vector<KeyedPose> yaw_body, yaw_camera;
  for (int i = 0; i < 6; ++i) {
    const Rigid3d T_w_b(QuaternionExp<double>(Eigen::Vector3d(0, 0, 0.4 * i)),
                        Eigen::Vector3d(0.2 * i, 0.1, 0));
    yaw_body.push_back({i, T_w_b});
    yaw_camera.push_back({i, T_b_c_.Inverse() * T_w_b.Inverse()});
  }
  WritePoseList((dir_ / "yaw_body.txt").string(), yaw_body);
  WritePoseList((dir_ / "yaw_camera.txt").string(), yaw_camera);
  EXPECT_EQ(Run("hand-eye" + Files("yaw_body.txt", "yaw_camera.txt") + " --out " + out.string(), &output), 1);
  EXPECT_NE(output.find("calibration failed"), std::string::npos) << output;
  EXPECT_NE(output.find("cannot be determined"), std::string::npos) << output;
  // Unknown model, and an output folder that does not exist.
  EXPECT_EQ(Run("hand-eye --model ax=yb" + Files() + " --out " + out.string(), &output), 1);
  EXPECT_NE(output.find("--model 'ax=yb'"), std::string::npos) << output;
  EXPECT_EQ(Run("hand-eye" + Files() + " --out " + (dir_ / "no_such_folder" / "x.yaml").string(), &output),
            1);
  EXPECT_NE(output.find("cannot write"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(out));
  // Tabb's format with a truncated robot file.
  {
    std::ofstream robot(dir_ / "robot_cali.txt");
    robot << "2\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  }
  EXPECT_EQ(Run("hand-eye --format tabb" + Files("robot_cali.txt", "camera.txt") + " --out " + out.string(),
                &output),
            1);
  EXPECT_NE(output.find("robot_cali.txt: the count says 2 matrices but the file ends after 1"),
            std::string::npos)
      << output;
  EXPECT_FALSE(fs::exists(out));
  // The pose-file format is documented in --help.
  EXPECT_EQ(Run("hand-eye --help", &output), 0);
  EXPECT_NE(output.find("stop px py pz qw qx qy qz"), std::string::npos) << output;
  EXPECT_NE(output.find("p_w = T_w_b p_b"), std::string::npos) << output;
}

}  // namespace
}  // namespace freedog
