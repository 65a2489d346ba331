#include "kinematics/robot_model.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace freedog {
namespace {

std::string ShippedUrdf() {
  std::ifstream in(RobotModel::LittleDogUrdfPath());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string ReplaceAll(std::string text, const std::string& from, const std::string& to) {
  for (size_t pos = text.find(from); pos != std::string::npos; pos = text.find(from, pos + to.size())) {
    text.replace(pos, from.size(), to);
  }
  return text;
}

// Loads `xml` and returns the RobotModelError message ("" if it loaded).
std::string LoadError(const std::string& xml) {
  try {
    RobotModel::FromUrdfString(xml, "test.urdf");
  } catch (const RobotModelError& e) {
    return e.what();
  }
  return "";
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(RobotModelTest, LoadsLittleDog) {
  const RobotModel robot = RobotModel::LittleDog();
  EXPECT_EQ(robot.name(), "littledog");
  EXPECT_EQ(robot.num_legs(), 4);
  EXPECT_EQ(robot.num_joints(), 12);
  const std::vector<std::string> joints = {"fl_hx", "fl_hy", "fl_k", "fr_hx", "fr_hy", "fr_k",
                                           "hl_hx", "hl_hy", "hl_k", "hr_hx", "hr_hy", "hr_k"};
  EXPECT_EQ(robot.joint_names(), joints);
  EXPECT_EQ(robot.foot_names(), (std::vector<std::string>{"fl", "fr", "hl", "hr"}));
  for (int l = 0; l < 4; ++l) {
    EXPECT_EQ(robot.leg(l).first_joint_index, 3 * l);
    EXPECT_EQ(robot.leg(l).foot_link, robot.foot_names()[l] + "_foot");
    EXPECT_DOUBLE_EQ(robot.leg(l).foot_radius, 0.0103);
  }
  // Per-leg hip-pitch offsets as in the Drake file, hind right -0.0207 (exact decimal copy).
  EXPECT_DOUBLE_EQ(robot.leg(0).joints[1].T_parent_joint.t.y(), 0.0236);
  EXPECT_DOUBLE_EQ(robot.leg(1).joints[1].T_parent_joint.t.y(), -0.0236);
  EXPECT_DOUBLE_EQ(robot.leg(3).joints[1].T_parent_joint.t.y(), -0.0207);
  // Limits from docs/littledog.md: front knee [-3.1, 1.0], hind hip pitch [-2.4, 3.5].
  EXPECT_DOUBLE_EQ(robot.leg(0).joints[2].lower, -3.1);
  EXPECT_DOUBLE_EQ(robot.leg(2).joints[1].upper, 3.5);
  // Mass: 1.8 + 4 (0.0623 + 0.1279 + 0.0464) = 2.7464 kg of robot, 4 x 0.001 kg feet,
  // 0.15 kg of camera and boom: 2.9004 kg (sum of decimal numbers: 1e-12).
  EXPECT_NEAR(robot.total_mass(), 2.7464 + 0.004 + 0.15, 1e-12);
  EXPECT_NEAR(robot.link_mass("body"), 1.8, 1e-15);
  // IMU at the body origin.
  EXPECT_LT((robot.T_b_i().Matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-15);
}

TEST(RobotModelTest, CameraExtrinsic) {
  const RobotModel robot = RobotModel::LittleDog();
  ASSERT_TRUE(robot.has_camera());
  const Rigid3d T_b_c = robot.T_b_c();
  // Top of the 14 cm boom standing at (-0.06, 0, 0.025); URDF decimals: 1e-12.
  EXPECT_LT((T_b_c.t - Eigen::Vector3d(-0.06, 0.0, 0.165)).norm(), 1e-12);
  // OpenCV axes: optical axis forward and 30 deg down, x to the right (-y of B).
  const Eigen::Matrix3d R = T_b_c.Rotation();
  EXPECT_LT((R.col(2) - Eigen::Vector3d(std::cos(M_PI / 6), 0, -std::sin(M_PI / 6))).norm(), 1e-12);
  EXPECT_LT((R.col(0) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);
}

TEST(RobotModelTest, MissingFootLinkNamesIt) {
  std::string xml = ReplaceAll(ShippedUrdf(), "\"hr_foot\"", "\"hr_toe\"");
  const std::string error = LoadError(xml);
  EXPECT_TRUE(Contains(error, "missing foot link 'hr_foot'")) << error;
  EXPECT_TRUE(Contains(error, "test.urdf")) << error;
}

TEST(RobotModelTest, TwoJointLegIsRejected) {
  std::string xml = ReplaceAll(ShippedUrdf(), "<joint name=\"fl_k\" type=\"revolute\">",
                               "<joint name=\"fl_k\" type=\"fixed\">");
  const std::string error = LoadError(xml);
  EXPECT_TRUE(Contains(error, "found 2 revolute joints")) << error;
  EXPECT_TRUE(Contains(error, "need 3")) << error;
  EXPECT_TRUE(Contains(error, "fl")) << error;
}

TEST(RobotModelTest, PrismaticJointIsRejected) {
  std::string xml = ReplaceAll(ShippedUrdf(), "<joint name=\"fr_hy\" type=\"revolute\">",
                               "<joint name=\"fr_hy\" type=\"prismatic\">");
  const std::string error = LoadError(xml);
  EXPECT_TRUE(Contains(error, "'fr_hy'")) << error;
  EXPECT_TRUE(Contains(error, "prismatic")) << error;
}

TEST(RobotModelTest, ContinuousJointIsRejected) {
  std::string xml = ReplaceAll(ShippedUrdf(), "<joint name=\"hl_k\" type=\"revolute\">",
                               "<joint name=\"hl_k\" type=\"continuous\">");
  const std::string error = LoadError(xml);
  EXPECT_TRUE(Contains(error, "'hl_k'") && Contains(error, "continuous")) << error;
}

TEST(RobotModelTest, MissingBodyRootIsRejected) {
  std::string xml = ReplaceAll(ShippedUrdf(), "\"body\"", "\"torso\"");
  const std::string error = LoadError(xml);
  EXPECT_TRUE(Contains(error, "'body'")) << error;
  EXPECT_TRUE(Contains(error, "torso")) << error;
}

TEST(RobotModelTest, InvalidXmlAndUnreadableFile) {
  std::string error = LoadError("<robot name=\"x\"><link name=\"body\"></robot");
  EXPECT_TRUE(Contains(error, "invalid URDF") && Contains(error, "test.urdf")) << error;
  try {
    RobotModel::FromUrdfFile("/nonexistent/dir/robot.urdf");
    FAIL() << "no exception";
  } catch (const RobotModelError& e) {
    EXPECT_TRUE(Contains(e.what(), "/nonexistent/dir/robot.urdf")) << e.what();
  }
}

TEST(RobotModelTest, NoCameraThrowsNoImuIsIdentity) {
  // Drop the camera and IMU links by renaming them; the model still loads.
  std::string xml = ReplaceAll(ShippedUrdf(), "\"camera\"", "\"payload\"");
  xml = ReplaceAll(xml, "\"imu\"", "\"box\"");
  const RobotModel robot = RobotModel::FromUrdfString(xml, "test.urdf");
  EXPECT_FALSE(robot.has_camera());
  EXPECT_THROW(robot.T_b_c(), RobotModelError);
  EXPECT_EQ(robot.T_b_i().t, Eigen::Vector3d::Zero());
}

TEST(RobotModelTest, DataDirFromEnvironment) {
  // The environment variable overrides the compiled-in data folder.
  const char* old = std::getenv("FREEDOG_DATA_DIR");
  const std::string saved = old ? old : "";
  setenv("FREEDOG_DATA_DIR", "/some/where", 1);
  EXPECT_EQ(RobotModel::LittleDogUrdfPath(), "/some/where/robots/littledog.urdf");
  if (old) {
    setenv("FREEDOG_DATA_DIR", saved.c_str(), 1);
  } else {
    unsetenv("FREEDOG_DATA_DIR");
  }
}

}  // namespace
}  // namespace freedog
