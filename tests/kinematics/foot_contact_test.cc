#include "kinematics/foot_contact.h"

#include <gtest/gtest.h>

#include "kinematics/leg_kinematics.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

// With the foot frame turned by the leg, the contact point in foot coordinates is
// -r R_b_f^T n, and mapping it back through T_b_f gives p_b_f - r n (§4.2).
TEST(FootContactTest, ContactPointInFootMapsBackToBody) {
  const RobotModel robot = RobotModel::LittleDog();
  const LegModel& leg = robot.leg(0);
  const Rigid3d T_b_f = FootPose<double>(leg, Eigen::Vector3d(0.2, -0.6, -1.3));
  const Eigen::Vector3d n_b = Eigen::Vector3d(0.1, -0.05, 1.0).normalized();
  const double r = leg.foot_radius;
  EXPECT_NEAR(r, 0.0103, 1e-15);  // URDF sphere radius
  const Eigen::Vector3d p_f = ContactPointInFoot<double>(T_b_f, n_b, r);
  EXPECT_NEAR(p_f.norm(), r, 1e-15);  // on the sphere
  EXPECT_LT((ContactPointInFoot<double>(T_b_f.Rotation(), n_b, r) - p_f).norm(), 1e-16);
  // Round-off on numbers of order 0.2 m.
  EXPECT_LT((ContactPointInBody<double>(T_b_f, n_b, r) - ContactPoint<double>(T_b_f.t, n_b, r)).norm(),
            1e-15);
  // Rolling without slip about +y by 0.1 rad on flat ground (the top of the sphere moving
  // forward) carries the centre forward by the arc length 0.1 r: phi x (r n).
  const Eigen::Vector3d d =
      RollingCentreDisplacement<double>(Eigen::Vector3d(0, 0.1, 0), Eigen::Vector3d::UnitZ(), r);
  EXPECT_LT((d - Eigen::Vector3d(0.1 * r, 0, 0)).norm(), 1e-17);
}

}  // namespace
}  // namespace freedog
