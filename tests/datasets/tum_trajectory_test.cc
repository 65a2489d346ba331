#include "datasets/tum_trajectory.h"

#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "datasets/dataset_error.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

class TumTrajectoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("freedog_tum_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

bool BitEqual(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

TEST_F(TumTrajectoryTest, RoundTripIsLossless) {
  std::vector<StampedPose> poses;
  for (int i = 0; i < 50; ++i) {
    StampedPose pose;
    pose.t_ns = 1234567891 + 3333333 * i;  // odd nanoseconds: 9 decimals must survive
    pose.p = Eigen::Vector3d(0.1 * i, std::sin(i), 1.0 / (i + 3));
    pose.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.07 * i, Eigen::Vector3d(1, 2, 3).normalized()));
    poses.push_back(pose);
  }
  const std::string path = (dir_ / "traj.txt").string();
  WriteTumTrajectory(poses, path);
  const std::vector<StampedPose> read = ReadTumTrajectory(path);
  ASSERT_EQ(read.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(read[i].t_ns, poses[i].t_ns);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(BitEqual(read[i].p[k], poses[i].p[k]));
    for (int k = 0; k < 4; ++k) EXPECT_TRUE(BitEqual(read[i].q.coeffs()[k], poses[i].q.coeffs()[k]));
  }
  // First data line: "t x y z qx qy qz qw" with t in seconds, 9 decimals.
  std::ifstream stream(path);
  std::string comment, line;
  std::getline(stream, comment);
  std::getline(stream, line);
  EXPECT_EQ(comment[0], '#');
  EXPECT_EQ(line.substr(0, 12), "1.234567891 ");
}

TEST_F(TumTrajectoryTest, ReadsCommentsAndWhitespaceAsOtherToolsWriteThem) {
  const std::string path = (dir_ / "evo.txt").string();
  std::ofstream(path) << "# timestamp tx ty tz qx qy qz qw\n"
                      << "1.5 1 2 3 0 0 0 1\n"
                      << "\n"
                      << "  2.25\t1 2 3 0 0 0.7071067811865476 0.7071067811865476\n";
  const std::vector<StampedPose> poses = ReadTumTrajectory(path);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[0].t_ns, 1500000000);
  EXPECT_EQ(poses[1].t_ns, 2250000000);
  EXPECT_EQ(poses[1].q.w(), 0.7071067811865476);  // qw is the last field
}

TEST_F(TumTrajectoryTest, MalformedLineNamesLineAndField) {
  const std::string path = (dir_ / "bad.txt").string();
  std::ofstream(path) << "# header\n"
                      << "1.0 0 0 0 0 0 0 1\n"
                      << "2.0 0 0 0 0 0 zero 1\n";
  try {
    ReadTumTrajectory(path);
    FAIL() << "a non-numeric qz must be rejected";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 3);  // comment lines count
    EXPECT_EQ(e.field(), "qz");
  }
  std::ofstream(path) << "1.0 0 0 0 0 0 0\n";  // 7 fields
  try {
    ReadTumTrajectory(path);
    FAIL() << "a line with 7 fields must be rejected";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.line(), 1);
  }
}

}  // namespace
}  // namespace freedog
