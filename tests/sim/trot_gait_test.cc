#include "datasets/sim/trot_gait.h"

#include <cmath>

#include <gtest/gtest.h>

#include "datasets/sim/simulation.h"

namespace freedog {
namespace {

const Eigen::Vector3d kComOffset(-0.006, 0.0, 0.01);

TEST(SimTrotGait, DiagonalPairsSwingInTurnAndFeetStayPutOnTheGround) {
  const RobotModel robot = RobotModel::LittleDog();
  TrotGaitOptions options;
  options.cycles = 6;
  const TrotGait gait(robot, options, kComOffset);
  EXPECT_NEAR(gait.duration_s(), 2 * options.settle_s + 6 * options.cycle_duration_s, 1e-12);
  EXPECT_EQ(gait.steps_planned(), 12);
  const double radius = robot.leg(0).foot_radius;
  MotionPlan previous = gait.PlanAt(0.0);
  int pair_swings[2] = {0, 0};
  for (double t = 0.005; t <= gait.duration_s(); t += 0.005) {
    const MotionPlan plan = gait.PlanAt(t);
    bool up[4];
    for (int l = 0; l < 4; ++l) up[l] = plan.p_w_f[l].z() > radius + 1e-9;
    // Only diagonal pairs leave the ground: FL with HR, FR with HL.
    EXPECT_EQ(up[0], up[3]) << "t = " << t;
    EXPECT_EQ(up[1], up[2]) << "t = " << t;
    EXPECT_FALSE(up[0] && up[1]) << "t = " << t;
    pair_swings[0] += up[0];
    pair_swings[1] += up[1];
    // A foot on the ground in both plans has not moved.
    for (int l = 0; l < 4; ++l) {
      if (plan.p_w_f[l].z() == radius && previous.p_w_f[l].z() == radius) {
        EXPECT_LT((plan.p_w_f[l] - previous.p_w_f[l]).norm(), 1e-12) << "leg " << l << " t = " << t;
      }
    }
    EXPECT_DOUBLE_EQ(plan.p_w_b.z(), options.foot_depth_m + radius);  // steady height
    previous = plan;
  }
  EXPECT_GT(pair_swings[0], 6 * 20);
  EXPECT_GT(pair_swings[1], 6 * 20);
  // Full speed for 4 of the 6 cycles plus two ramps of one cycle: 5 cycles' worth.
  EXPECT_NEAR(gait.planned_distance_m(), 5 * options.step_length_m, 1e-3);
  const MotionPlan end = gait.PlanAt(gait.duration_s());
  EXPECT_NEAR((end.p_w_b - gait.initial_body_position()).x(), 5 * options.step_length_m, 1e-3);
  // At the end the feet stand around the centre of mass again.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& f : end.p_w_f) centroid += f / 4.0;
  EXPECT_NEAR(centroid.x(), end.p_w_b.x() + kComOffset.x(), 2e-3);
}

TEST(SimTrotGait, SteeringTurnsThePathButNotTheFeetOnTheGround) {
  const RobotModel robot = RobotModel::LittleDog();
  TrotGaitOptions options;
  options.cycles = 8;
  TrotGait gait(robot, options, kComOffset);
  const double radius = robot.leg(0).foot_radius;
  const double t_steer = options.settle_s + 2.1 * options.cycle_duration_s;
  const MotionPlan before = gait.PlanAt(t_steer);
  gait.SetTurnRate(t_steer, 0.5);
  const MotionPlan after = gait.PlanAt(t_steer);
  for (int l = 0; l < 4; ++l) {
    if (before.p_w_f[l].z() == radius) {
      EXPECT_LT((after.p_w_f[l] - before.p_w_f[l]).norm(), 1e-12);
    }
  }
  EXPECT_LT((after.p_w_b - before.p_w_b).norm(), 1e-3);
  // Later the body has turned left, by roughly the commanded rate times the time at speed.
  const MotionPlan end = gait.PlanAt(gait.duration_s());
  const double yaw = 2.0 * std::atan2(end.q_w_b.z(), end.q_w_b.w());
  const double full_speed_time = gait.duration_s() - options.settle_s - t_steer - options.cycle_duration_s;
  EXPECT_GT(yaw, 0.5 * 0.8 * full_speed_time);
  EXPECT_LT(yaw, 0.5 * (full_speed_time + options.cycle_duration_s) + 1e-6);
  EXPECT_GT(end.p_w_b.y(), 0.02);
  // Commands beyond the clamp are clamped.
  gait.SetTurnRate(t_steer + 0.5, 100.0);
  const double yaw_clamped =
      2.0 * std::atan2(gait.PlanAt(gait.duration_s()).q_w_b.z(), gait.PlanAt(gait.duration_s()).q_w_b.w());
  EXPECT_LT(yaw_clamped, yaw + options.max_turn_rate_rad_s * full_speed_time);
}

TEST(SimTrotGait, RejectsBadOptions) {
  std::string error;
  TrotGaitOptions options;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.cycle_duration_s = 0.05;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("cycle_duration_s"), std::string::npos);
  options = TrotGaitOptions();
  options.turn_rate_rad_s = 2.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_THROW(TrotGait(RobotModel::LittleDog(), options, kComOffset), std::invalid_argument);
}

// The trot_straight scenario in MuJoCo: about 0.8 m in 9.5 s on two diagonal feet at a time.
TEST(SimTrotGait, TrotStraightWalksItsDistanceOnDiagonalPairs) {
  const SimResult r = RunSimulation(RobotModel::LittleDog(), ScenarioPreset("trot_straight"), 0);
  const SimSummary& s = r.summary;
  std::cout << s.BriefReport() << "\n";
  EXPECT_EQ(s.steps_completed, s.steps_planned);
  EXPECT_EQ(s.steps_planned, 34);
  EXPECT_FALSE(s.body_touched_ground);
  EXPECT_EQ(s.ik_failures, 0);
  EXPECT_NEAR(s.planned_distance_m, 0.8, 0.01);
  EXPECT_NEAR(s.distance_m, s.planned_distance_m, 0.25 * s.planned_distance_m);
  EXPECT_LT(s.max_height_deviation_m, 0.01);
  EXPECT_LT(s.max_tilt_rad, 0.1);
  // Truth contacts: when exactly two feet are down, they are nearly always a diagonal pair
  // (the rest are touchdown bounces of a few ms), and that is a good part of the walk.
  int two_down = 0, diagonal = 0;
  for (const ContactSample& c : r.dataset.truth.contacts) {
    const int down = c.contact[0] + c.contact[1] + c.contact[2] + c.contact[3];
    if (down != 2) continue;
    ++two_down;
    diagonal += (c.contact[0] && c.contact[3]) || (c.contact[1] && c.contact[2]);
  }
  const double walk_samples = 17 * 0.5 * 1000.0;
  EXPECT_GT(two_down, 0.3 * walk_samples);
  EXPECT_GT(diagonal, 0.9 * two_down);
}

}  // namespace
}  // namespace freedog
