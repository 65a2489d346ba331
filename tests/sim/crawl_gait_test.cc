#include "datasets/sim/crawl_gait.h"

#include <cmath>

#include <gtest/gtest.h>

#include "kinematics/leg_kinematics.h"

namespace freedog {
namespace {

TEST(SimCrawlGait, SupportMarginIsSignedDistanceToTheNearestEdge) {
  const Eigen::Vector2d a(0, 0), b(1, 0), c(0, 1);
  EXPECT_NEAR(SupportMargin(Eigen::Vector2d(0.25, 0.25), a, b, c), 0.25, 1e-12);
  EXPECT_NEAR(SupportMargin(Eigen::Vector2d(0.25, 0.25), a, c, b), 0.25, 1e-12);  // either winding
  EXPECT_NEAR(SupportMargin(Eigen::Vector2d(-0.1, 0.5), a, b, c), -0.1, 1e-12);
}

TEST(SimCrawlGait, StableComTargetMovesOnlyAsFarAsTheMarginNeeds) {
  const Eigen::Vector2d a(0, 0), b(0.2, 0), c(0, 0.2);
  // Already inside with margin: unchanged.
  const Eigen::Vector2d inside(0.05, 0.05);
  EXPECT_EQ(StableComTarget(inside, a, b, c, 0.02), inside);
  // On an edge: moved in until the margin is exactly met.
  const Eigen::Vector2d moved = StableComTarget(Eigen::Vector2d(0.1, 0.1), a, b, c, 0.02);
  EXPECT_NEAR(SupportMargin(moved, a, b, c), 0.02, 1e-9);
  // A margin larger than the inradius (0.0586) gives the incentre.
  const Eigen::Vector2d incentre = StableComTarget(Eigen::Vector2d(0.1, 0.1), a, b, c, 0.1);
  EXPECT_NEAR(incentre.x(), incentre.y(), 1e-12);
  EXPECT_NEAR(SupportMargin(incentre, a, b, c), 0.2 / (2.0 + std::sqrt(2.0)), 1e-9);
}

TEST(SimCrawlGait, PlanKeepsTheCentreOfMassOverTheSupportTriangle) {
  const RobotModel robot = RobotModel::LittleDog();
  CrawlGaitOptions options;
  options.steps = 8;
  const Eigen::Vector3d com_offset(-0.004, 0.0, 0.01);
  const CrawlGait gait(robot, options, com_offset);
  EXPECT_NEAR(gait.duration_s(), 2 * options.settle_s + 8 * options.step_duration_s, 1e-12);
  int lifts = 0;
  for (double t = 0.0; t <= gait.duration_s(); t += 0.01) {
    const MotionPlan plan = gait.PlanAt(t);
    ASSERT_EQ(plan.p_w_f.size(), 4u);
    if (plan.swing_leg < 0) continue;
    ++lifts;
    std::vector<Eigen::Vector2d> support;
    for (int l = 0; l < 4; ++l)
      if (l != plan.swing_leg) support.push_back(plan.p_w_f[l].head<2>());
    // The body's yaw follows the stance's heading (up to 2 mrad here: the stance is not
    // exactly symmetric), which turns the centre-of-mass offset with it.
    const Eigen::Vector2d com = plan.p_w_b.head<2>() + (plan.q_w_b * com_offset).head<2>();
    EXPECT_GE(SupportMargin(com, support[0], support[1], support[2]), options.stability_margin_m - 1e-9)
        << "t = " << t;
    EXPECT_GT(plan.p_w_f[plan.swing_leg].z(), robot.leg(0).foot_radius - 1e-12);
  }
  EXPECT_GT(lifts, 8 * 50);
  // After two gait cycles every foot and the body have advanced by two steps.
  const MotionPlan start = gait.PlanAt(0.0), end = gait.PlanAt(gait.duration_s());
  for (int l = 0; l < 4; ++l)
    EXPECT_NEAR(end.p_w_f[l].x() - start.p_w_f[l].x(), 2 * options.step_length_m, 1e-12);
  EXPECT_NEAR(end.p_w_b.x() - start.p_w_b.x(), 2 * options.step_length_m, 0.02);
}

TEST(SimCrawlGait, JointTargetsPutTheFeetWhereThePlanSays) {
  const RobotModel robot = RobotModel::LittleDog();
  CrawlGaitOptions options;
  options.steps = 4;
  const CrawlGait gait(robot, options, Eigen::Vector3d::Zero());
  Eigen::VectorXd q = robot.NominalStanceJoints();
  int failures = 0;
  for (double t = 0.0; t <= gait.duration_s(); t += 0.01) {
    q = gait.JointTargetsAt(t, q, &failures);
    const MotionPlan plan = gait.PlanAt(t);
    const std::vector<Eigen::Vector3d> feet_b = FootPositions<double>(robot, q);
    for (int l = 0; l < 4; ++l)
      EXPECT_LT((feet_b[l] - plan.q_w_b.conjugate() * (plan.p_w_f[l] - plan.p_w_b)).norm(), 1e-8);
  }
  EXPECT_EQ(failures, 0);
}

// Foothold feedback (walk_rough): a step replans from the measured feet without a jump in
// the plan, and the stance feet reach their measured places by the end of the body shift.
TEST(SimCrawlGait, MeasuredFeetReplanTheStepWithoutAJump) {
  const RobotModel robot = RobotModel::LittleDog();
  CrawlGaitOptions options;
  options.steps = 8;
  options.measured_feet = true;
  const Eigen::Vector3d com_offset(-0.004, 0.0, 0.01);
  CrawlGait gait(robot, options, com_offset);
  const CrawlGait open_loop(robot, options, com_offset);
  // Step 2 starts with every foot 1.5 cm ahead and 5 mm to the left of its planned place (the
  // rolling feet's drift, walk_straight seed 0 step 8), the front left one 1 cm further.
  const double step_start = options.settle_s + 2 * options.step_duration_s;
  const double t2 = step_start + 1e-3;
  std::vector<Eigen::Vector3d> measured = open_loop.PlanAt(t2).p_w_f;
  for (Eigen::Vector3d& f : measured) f += Eigen::Vector3d(0.015, 0.005, 0.004);  // z: ignored
  measured[0].x() += 0.01;
  gait.SetMeasuredFeet(t2, measured);
  // At the instant of the replan the plan is where it was (the first 1 ms of the shift's
  // smoothstep moves it by micrometres).
  const MotionPlan before = open_loop.PlanAt(t2), after = gait.PlanAt(t2);
  EXPECT_LT((after.p_w_b - before.p_w_b).norm(), 1e-5);
  for (int l = 0; l < 4; ++l) EXPECT_LT((after.p_w_f[l] - before.p_w_f[l]).norm(), 1e-5) << l;
  // By the end of the shift the stance feet are the measured ones, on the ground (flat here:
  // the foot radius above z = 0).
  const double shift_end = step_start + options.shift_fraction * options.step_duration_s;
  const MotionPlan shifted = gait.PlanAt(shift_end);
  const double r = robot.leg(0).foot_radius;
  for (int l = 0; l < 4; ++l) {
    EXPECT_NEAR(shifted.p_w_f[l].x(), measured[l].x(), 1e-9) << l;
    EXPECT_NEAR(shifted.p_w_f[l].y(), measured[l].y(), 1e-9) << l;
    EXPECT_NEAR(shifted.p_w_f[l].z(), r, 1e-12) << l;
  }
  // The centre of mass keeps its margin over the measured support triangle of the step.
  const int swing = gait.PlanAt(shift_end + 0.1).swing_leg;
  ASSERT_GE(swing, 0);
  std::vector<Eigen::Vector2d> support;
  for (int l = 0; l < 4; ++l) {
    if (l != swing) support.push_back(measured[l].head<2>());
  }
  const Eigen::Vector2d com = shifted.p_w_b.head<2>() + com_offset.head<2>();  // the body stays level
  EXPECT_GE(SupportMargin(com, support[0], support[1], support[2]), options.stability_margin_m - 1e-9);
  // A second call in the same step changes nothing; without the option the gait ignores it.
  gait.SetMeasuredFeet(t2 + 0.01, open_loop.PlanAt(t2).p_w_f);
  EXPECT_NEAR((gait.PlanAt(shift_end).p_w_f[0] - measured[0]).head<2>().norm(), 0.0, 1e-9);
  CrawlGaitOptions off = options;
  off.measured_feet = false;
  CrawlGait ignoring(robot, off, com_offset);
  ignoring.SetMeasuredFeet(t2, measured);
  EXPECT_EQ(ignoring.PlanAt(shift_end).p_w_f[0], open_loop.PlanAt(shift_end).p_w_f[0]);
}

// On rough ground the body goes lower for a step whose feet it could not reach otherwise,
// and every foot of the plan stays reachable.
TEST(SimCrawlGait, RoughGroundPlanKeepsEveryFootInReach) {
  const RobotModel robot = RobotModel::LittleDog();
  TerrainOptions terrain_options;
  terrain_options.kind = "rough";
  std::vector<double> tracks;
  for (const Eigen::Vector3d& f : robot.NominalStanceFeet()) tracks.push_back(f.y());
  CrawlGaitOptions options;
  options.step_height_m = 0.05;
  // Seed 0: the front left foot lies beyond reach at steps 19 and 39 at the feet's mean height.
  const Terrain terrain(terrain_options, tracks, 0.15, 2.0, 0);
  const CrawlGait gait(robot, options, Eigen::Vector3d(-0.004, 0.0, 0.01), &terrain);
  int failures = 0;
  Eigen::VectorXd q = robot.NominalStanceJoints();
  for (double t = 0.0; t <= gait.duration_s(); t += 0.01) q = gait.JointTargetsAt(t, q, &failures);
  EXPECT_EQ(failures, 0);
}

TEST(SimCrawlGait, RejectsBadOptions) {
  CrawlGaitOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.shift_fraction = 0.7;
  EXPECT_FALSE(options.IsValid(&error));
  options = CrawlGaitOptions();
  options.leg_order = {"fl", "xx"};
  EXPECT_THROW(CrawlGait(RobotModel::LittleDog(), options, Eigen::Vector3d::Zero()), std::invalid_argument);
}

}  // namespace
}  // namespace freedog
