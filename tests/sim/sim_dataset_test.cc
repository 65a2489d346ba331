#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "datasets/dataset.h"
#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every file below `dir`, relative path -> contents.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) files[fs::relative(entry.path(), dir).string()] = ReadAll(entry.path());
  }
  return files;
}

class SimDataset : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("freedog_sim_dataset_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // A short walk (4 steps, ~7.5 s) so that the test stays fast.
  static SimScenarioOptions ShortWalk() {
    SimScenarioOptions options = ScenarioPreset("walk_straight");
    options.gait.steps = 4;
    options.encoders.missed_count_rate_hz = 0.2;  // exercise every random stream
    return options;
  }

  fs::path root_;
};

TEST_F(SimDataset, WritesAVersionOneDatasetThatReadsBack) {
  const RobotModel robot = RobotModel::LittleDog();
  const SimResult result = RunSimulation(robot, ShortWalk(), 3);
  const fs::path dir = root_ / "walk";
  WriteDataset(result.dataset, dir.string());
  for (const char* file :
       {"dataset.yaml", "calibration.yaml", "joints.csv", "imu.csv", "feet.csv", "mocap.csv",
        "truth/body.csv", "truth/contacts.csv", "truth/calibration.yaml", "truth/robot.urdf"}) {
    EXPECT_TRUE(fs::exists(dir / file)) << file;
  }
  const Dataset read = ReadDataset(dir.string());
  EXPECT_EQ(read.info.format, "freedog-dataset");
  EXPECT_EQ(read.info.version, 1);
  EXPECT_EQ(read.info.scenario, "walk_straight");
  EXPECT_EQ(read.info.seed, 3u);
  EXPECT_EQ(read.joint_names, robot.joint_names());
  EXPECT_EQ(read.foot_names, robot.foot_names());
  EXPECT_EQ(read.joints.size(), result.dataset.joints.size());
  EXPECT_EQ(read.imu.size(), result.dataset.imu.size());
  ASSERT_TRUE(read.imu.front().orientation.has_value());
  EXPECT_EQ(read.mocap.size(), result.dataset.mocap.size());
  EXPECT_EQ(read.truth.body.size(), result.dataset.truth.body.size());
  ASSERT_TRUE(read.truth.calibration.has_value());
  // The true backlash and encoder zero of every joint and each foot's friction are in the
  // truth calibration.
  for (const std::string& joint : robot.joint_names()) {
    EXPECT_EQ(read.truth.calibration->noise.count("backlash_" + joint), 1u) << joint;
    EXPECT_EQ(read.truth.calibration->noise.count("encoder_zero_offset_" + joint), 1u) << joint;
  }
  for (const std::string& foot : robot.foot_names())
    EXPECT_EQ(read.truth.calibration->noise.count("foot_friction_" + foot), 1u) << foot;
  // The simulated robot loads from the dataset as any URDF does, and it is not the nominal one.
  const RobotModel simulated = RobotModel::FromUrdfFile((dir / "truth" / "robot.urdf").string());
  EXPECT_EQ(simulated.joint_names(), robot.joint_names());
  EXPECT_NE(simulated.total_mass(), robot.total_mass());
  EXPECT_NE(simulated.leg(0).foot_radius, robot.leg(0).foot_radius);
  EXPECT_EQ(read.calibration.noise.count("gyro_noise_density"), 1u);
  // An estimator-visible file never carries the truth values.
  EXPECT_EQ(read.calibration.noise.count("backlash_fl_hx"), 0u);
}

TEST_F(SimDataset, SameSeedGivesIdenticalFiles) {
  const RobotModel robot = RobotModel::LittleDog();
  WriteDataset(RunSimulation(robot, ShortWalk(), 11).dataset, (root_ / "a").string());
  WriteDataset(RunSimulation(robot, ShortWalk(), 11).dataset, (root_ / "b").string());
  WriteDataset(RunSimulation(robot, ShortWalk(), 12).dataset, (root_ / "c").string());
  const auto a = Snapshot(root_ / "a"), b = Snapshot(root_ / "b"), c = Snapshot(root_ / "c");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, contents] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(contents == b.at(name)) << name << " differs between two runs with seed 11";
  }
  // Another seed is another robot (robot_variation.h): other physics and other noise.
  EXPECT_NE(a.at("joints.csv"), c.at("joints.csv"));
  EXPECT_NE(a.at("truth/robot.urdf"), c.at("truth/robot.urdf"));
  EXPECT_NE(a.at("truth/body.csv"), c.at("truth/body.csv"));
}

TEST_F(SimDataset, OnTheNominalRobotOpenLoopAnotherSeedChangesOnlyTheNoise) {
  // physics.variation=0: every seed simulates the same robot; open loop (steering none: the
  // heading controller would feed the mocap noise back) another seed changes the sensor
  // noise but not the physics.
  const RobotModel robot = RobotModel::LittleDog();
  SimScenarioOptions options = ShortWalk();
  options.variation.scale = 0.0;
  options.steering = "none";
  WriteDataset(RunSimulation(robot, options, 11).dataset, (root_ / "a").string());
  WriteDataset(RunSimulation(robot, options, 12).dataset, (root_ / "c").string());
  const auto a = Snapshot(root_ / "a"), c = Snapshot(root_ / "c");
  EXPECT_NE(a.at("joints.csv"), c.at("joints.csv"));
  EXPECT_NE(a.at("imu.csv"), c.at("imu.csv"));
  EXPECT_EQ(a.at("truth/body.csv"), c.at("truth/body.csv"));
  EXPECT_EQ(a.at("truth/robot.urdf").substr(a.at("truth/robot.urdf").find("<robot")),
            c.at("truth/robot.urdf").substr(c.at("truth/robot.urdf").find("<robot")));
}

TEST(SimScenarioOptions, KeysSetAndValidate) {
  SimScenarioOptions options = ScenarioPreset("walk_straight");
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  EXPECT_TRUE(SetScenarioOption(&options, "friction", "0.3", &error)) << error;
  EXPECT_DOUBLE_EQ(options.physics.friction, 0.3);
  EXPECT_TRUE(SetScenarioOption(&options, "steps", "12", &error)) << error;
  EXPECT_EQ(options.gait.steps, 12);
  EXPECT_TRUE(SetScenarioOption(&options, "imu.orientation", "false", &error)) << error;
  EXPECT_FALSE(options.imu.orientation);
  EXPECT_FALSE(SetScenarioOption(&options, "steps", "twelve", &error));
  EXPECT_NE(error.find("steps"), std::string::npos);
  EXPECT_FALSE(SetScenarioOption(&options, "no_such_key", "1", &error));
  EXPECT_NE(error.find("no_such_key"), std::string::npos);
  EXPECT_EQ(options.gait.steps, 12);  // a failed set changes nothing
  EXPECT_TRUE(SetScenarioOption(&options, "friction", "-1", &error));
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("friction"), std::string::npos);
  options = ScenarioPreset("walk_straight");
  options.camera = "kinect";
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("kinect"), std::string::npos);
  options = ScenarioPreset("sway_latency");  // a camera scenario: camera.* keys in use
  EXPECT_THROW(ScenarioPreset("moonwalk"), std::invalid_argument);
  // Every listed key can be set to the value it lists.
  for (const ScenarioOptionKey& key : ScenarioOptionKeys(options))
    EXPECT_TRUE(SetScenarioOption(&options, key.key, key.value, &error)) << key.key << ": " << error;
}

}  // namespace
}  // namespace freedog
