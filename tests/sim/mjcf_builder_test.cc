#include "datasets/sim/mjcf_builder.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "datasets/sim/mujoco_robot.h"
#include "kinematics/gravity.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

TEST(SimMjcfBuilder, OptionsValidate) {
  std::string error;
  EXPECT_TRUE(MjcfOptions().IsValid(&error)) << error;
  MjcfOptions bad;
  bad.contact_time_constant_s = 0.001;  // below 2 timesteps
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("contact_time_constant_s"), std::string::npos);
  EXPECT_THROW(BuildMjcf(RobotModel::LittleDog(), bad), std::invalid_argument);
}

TEST(SimMjcfBuilder, GeneratedModelCarriesTheRobotModelsNumbers) {
  const RobotModel robot = RobotModel::LittleDog();
  MjcfOptions options;
  options.friction = 0.55;
  MujocoRobot sim(robot, options);
  const mjModel* m = sim.model();
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.001);
  EXPECT_EQ(m->nu, robot.num_joints());
  // Free body (7 + 12 positions) and all of the URDF's mass, camera payload included.
  EXPECT_EQ(m->nq, 7 + robot.num_joints());
  double mass = 0.0;
  for (int b = 0; b < m->nbody; ++b) mass += m->body_mass[b];
  EXPECT_NEAR(mass, robot.total_mass(), 1e-9);
  EXPECT_GT(robot.link_mass("camera") + robot.link_mass("camera_boom"), 0.1);
  EXPECT_GE(mj_name2id(m, mjOBJ_BODY, "camera"), 0);
  for (const LegModel& leg : robot.legs()) {
    const int geom = mj_name2id(m, mjOBJ_GEOM, leg.foot_link.c_str());
    ASSERT_GE(geom, 0);
    EXPECT_EQ(m->geom_type[geom], mjGEOM_SPHERE);
    EXPECT_DOUBLE_EQ(m->geom_size[3 * geom], leg.foot_radius);
    EXPECT_DOUBLE_EQ(m->geom_friction[3 * geom], 0.55);
    for (const JointModel& joint : leg.joints) {
      const int j = mj_name2id(m, mjOBJ_JOINT, joint.name.c_str());
      ASSERT_GE(j, 0);
      EXPECT_TRUE(m->jnt_limited[j]);
      EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], joint.lower);
      EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], joint.upper);
      const int a = mj_name2id(m, mjOBJ_ACTUATOR, joint.name.c_str());
      ASSERT_GE(a, 0);
      EXPECT_DOUBLE_EQ(m->actuator_gainprm[mjNGAIN * a], options.kp);
    }
  }
}

// The simulator's foot centres, expressed in the body frame, equal the kinematics' FK of
// the simulated joint angles: the two cannot disagree because the MJCF is generated from
// the same model.
// The contact options reach MuJoCo's model: by default the elliptic cone, impratio 100,
// Newton at 1e-10 and one noslip iteration (contact_physics_test.cc shows why); MuJoCo's own
// defaults (pyramid, impratio 1) when asked.
TEST(SimMjcfBuilder, ContactConeAndImpratioReachTheModel) {
  const RobotModel robot = RobotModel::LittleDog();
  {
    MujocoRobot sim(robot, MjcfOptions());
    EXPECT_EQ(sim.model()->opt.cone, mjCONE_ELLIPTIC);
    EXPECT_DOUBLE_EQ(sim.model()->opt.impratio, 100.0);
    EXPECT_EQ(sim.model()->opt.solver, mjSOL_NEWTON);
    EXPECT_DOUBLE_EQ(sim.model()->opt.tolerance, 1e-10);
    EXPECT_EQ(sim.model()->opt.noslip_iterations, 1);
  }
  {
    MjcfOptions soft;
    soft.elliptic_cone = false;
    soft.impratio = 1.0;
    MujocoRobot sim(robot, soft);
    EXPECT_EQ(sim.model()->opt.cone, mjCONE_PYRAMIDAL);
    EXPECT_DOUBLE_EQ(sim.model()->opt.impratio, 1.0);
  }
  MjcfOptions options;
  options.elliptic_cone = true;
  options.impratio = 100.0;
  MujocoRobot sim(robot, options);
  EXPECT_EQ(sim.model()->opt.cone, mjCONE_ELLIPTIC);
  EXPECT_DOUBLE_EQ(sim.model()->opt.impratio, 100.0);
}

TEST(SimMjcfBuilder, MujocoFootCentresMatchForwardKinematics) {
  const RobotModel robot = RobotModel::LittleDog();
  MujocoRobot sim(robot);
  std::mt19937 rng(1234);
  const Eigen::VectorXd lower = robot.joint_lower_limits(), upper = robot.joint_upper_limits();
  for (int trial = 0; trial < 20; ++trial) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::VectorXd q(robot.num_joints());
    for (int j = 0; j < q.size(); ++j) q[j] = lower[j] + (upper[j] - lower[j]) * u(rng);
    const Eigen::Vector3d p_w_b(u(rng) - 0.5, u(rng) - 0.5, 0.3 + u(rng));
    const Eigen::Quaterniond q_w_b = Eigen::Quaterniond(Eigen::AngleAxisd(
        2.0 * u(rng), Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized()));
    sim.SetState(p_w_b, q_w_b, q);
    const Eigen::VectorXd q_sim = sim.JointAngles();
    ASSERT_EQ(q_sim, q);
    const Eigen::Vector3d p_sim = sim.BodyPosition();
    const Eigen::Quaterniond R_sim = sim.BodyOrientation();
    const std::vector<Eigen::Vector3d> feet_w = sim.FootCentres();
    const std::vector<Eigen::Vector3d> feet_b = FootPositions<double>(robot, q_sim);
    for (int l = 0; l < robot.num_legs(); ++l) {
      const Eigen::Vector3d p_b_f_sim = R_sim.conjugate() * (feet_w[l] - p_sim);
      EXPECT_LT((p_b_f_sim - feet_b[l]).norm(), 1e-6) << "trial " << trial << " leg " << l;
    }
    // The lower-leg axis runs from the foot centre toward the knee.
    const std::vector<Eigen::Vector3d> axes = sim.LowerLegAxes();
    for (const Eigen::Vector3d& a : axes) EXPECT_NEAR(a.norm(), 1.0, 1e-12);
  }
}

TEST(SimMjcfBuilder, StandsStillAtTheNominalStance) {
  const RobotModel robot = RobotModel::LittleDog();
  MujocoRobot sim(robot);
  const double r = robot.leg(0).foot_radius;
  const double z0 = RobotModel::kNominalFootDepth + r;
  sim.SetState(Eigen::Vector3d(0, 0, z0 + 0.002), Eigen::Quaterniond::Identity(),
               robot.NominalStanceJoints());
  for (int i = 0; i < 1000; ++i) sim.Step();
  EXPECT_NEAR(sim.BodyPosition().z(), z0, 0.01);
  EXPECT_FALSE(sim.BodyTouchesGround());
  const std::vector<FootContactState> contacts = sim.FootContacts();
  double fz = 0.0;
  for (const FootContactState& c : contacts) {
    EXPECT_TRUE(c.in_contact);
    fz += c.force_w.z();
  }
  // The feet carry the robot's weight.
  EXPECT_NEAR(fz, robot.total_mass() * kGravity, 0.02 * robot.total_mass() * kGravity);
  // At rest the accelerometer reads +g up.
  EXPECT_NEAR(sim.ImuSpecificForce().z(), kGravity, 0.05);
}

}  // namespace
}  // namespace freedog
