#include "kinematics/urdf_writer.h"

#include <gtest/gtest.h>

#include "kinematics/robot_model.h"

namespace freedog {
namespace {

// Every number of two models of the same structure agrees: translations, masses, inertias,
// limits and radii exactly (they are written with 17 significant digits, which read back as
// the same double), rotations within `rotation_tolerance` (written as roll-pitch-yaw and
// turned back into a quaternion: a few 1e-16).
void ExpectSameModel(const RobotModel& a, const RobotModel& b, double rotation_tolerance) {
  ASSERT_EQ(a.name(), b.name());
  ASSERT_EQ(a.joint_names(), b.joint_names());
  ASSERT_EQ(a.foot_names(), b.foot_names());
  for (int l = 0; l < a.num_legs(); ++l) {
    const LegModel& la = a.leg(l);
    const LegModel& lb = b.leg(l);
    EXPECT_EQ(la.foot_link, lb.foot_link);
    EXPECT_EQ(la.foot_radius, lb.foot_radius) << la.name;
    EXPECT_EQ(la.T_lower_foot.t, lb.T_lower_foot.t) << la.name;
    EXPECT_LE(la.T_lower_foot.q.angularDistance(lb.T_lower_foot.q), rotation_tolerance);
    for (int k = 0; k < 3; ++k) {
      const JointModel& ja = la.joints[k];
      const JointModel& jb = lb.joints[k];
      EXPECT_EQ(ja.child_link, jb.child_link);
      EXPECT_EQ(ja.T_parent_joint.t, jb.T_parent_joint.t) << ja.name;
      EXPECT_LE(ja.T_parent_joint.q.angularDistance(jb.T_parent_joint.q), rotation_tolerance) << ja.name;
      EXPECT_EQ(ja.axis, jb.axis) << ja.name;
      EXPECT_EQ(ja.lower, jb.lower) << ja.name;
      EXPECT_EQ(ja.upper, jb.upper) << ja.name;
      EXPECT_EQ(ja.effort, jb.effort) << ja.name;
      EXPECT_EQ(ja.velocity, jb.velocity) << ja.name;
    }
  }
  ASSERT_EQ(a.link_inertias().size(), b.link_inertias().size());
  for (size_t i = 0; i < a.link_inertias().size(); ++i) {
    const LinkInertia& ia = a.link_inertias()[i];
    const LinkInertia& ib = b.link_inertias()[i];
    EXPECT_EQ(ia.name, ib.name);
    EXPECT_EQ(ia.mass, ib.mass) << ia.name;
    EXPECT_EQ(ia.com, ib.com) << ia.name;
    EXPECT_EQ(ia.inertia, ib.inertia) << ia.name;
  }
  EXPECT_EQ(a.total_mass(), b.total_mass());
  ASSERT_EQ(a.fixed_link_names().size(), b.fixed_link_names().size());
  for (const std::string& name : a.fixed_link_names()) {
    const Rigid3d Ta = a.FixedLinkPose(name);
    const Rigid3d Tb = b.FixedLinkPose(name);
    // The camera's pose is the product of two URDF joints in the shipped file and one in
    // the written one: the same translation double, the rotation within the tolerance.
    EXPECT_EQ(Ta.t, Tb.t) << name;
    EXPECT_LE(Ta.q.angularDistance(Tb.q), rotation_tolerance) << name;
  }
}

TEST(UrdfWriterTest, LittleDogRoundTrips) {
  const RobotModel robot = RobotModel::LittleDog();
  const std::string urdf = WriteUrdf(robot, "written by a test -- with a double dash");
  const RobotModel read = RobotModel::FromUrdfString(urdf, "written.urdf");
  ExpectSameModel(robot, read, 1e-15);
  EXPECT_EQ(read.has_camera(), robot.has_camera());
  // What was read back writes the same text: the file is a fixed point of read and write.
  EXPECT_EQ(WriteUrdf(read, "written by a test -- with a double dash"), urdf);
  // The comment cannot end the XML comment early.
  EXPECT_NE(urdf.find("written by a test - - with a double dash"), std::string::npos);
}

TEST(UrdfWriterTest, ChangedParametersRoundTrip) {
  const RobotModel robot = RobotModel::LittleDog();
  std::vector<LegModel> legs = robot.legs();
  std::vector<LinkInertia> links = robot.link_inertias();
  legs[2].joints[1].T_parent_joint.t.x() += 3.1e-4;
  legs[2].joints[1].T_parent_joint.q =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d(1, 2, 3).normalized()));
  legs[1].T_lower_foot.t.z() -= 2.7e-4;
  legs[3].foot_radius = 0.0101;
  links[0].mass *= 1.03;
  links[0].com.x() += 0.004;
  const RobotModel varied = robot.WithParameters(legs, links, "varied");
  EXPECT_EQ(varied.source(), "varied");
  EXPECT_NEAR(varied.total_mass() - robot.total_mass(), 0.03 * robot.link_inertias()[0].mass, 1e-12);
  ExpectSameModel(varied, RobotModel::FromUrdfString(WriteUrdf(varied), "varied.urdf"), 1e-15);
}

TEST(UrdfWriterTest, WithParametersKeepsTheStructure) {
  const RobotModel robot = RobotModel::LittleDog();
  // The same numbers give the same model, total mass bit for bit.
  const RobotModel same = robot.WithParameters(robot.legs(), robot.link_inertias(), robot.source());
  ExpectSameModel(robot, same, 0.0);
  std::vector<LegModel> legs = robot.legs();
  legs[0].joints[0].name = "renamed";
  EXPECT_THROW(robot.WithParameters(legs, robot.link_inertias(), "x"), RobotModelError);
  std::vector<LinkInertia> links = robot.link_inertias();
  links.pop_back();
  EXPECT_THROW(robot.WithParameters(robot.legs(), links, "x"), RobotModelError);
  links = robot.link_inertias();
  links[1].mass = -1.0;
  EXPECT_THROW(robot.WithParameters(robot.legs(), links, "x"), RobotModelError);
}

}  // namespace
}  // namespace freedog
