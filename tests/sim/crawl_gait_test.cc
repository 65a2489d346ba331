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
    const Eigen::Vector2d com = plan.p_w_b.head<2>() + com_offset.head<2>();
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
    for (int l = 0; l < 4; ++l) EXPECT_LT((feet_b[l] - (plan.p_w_f[l] - plan.p_w_b)).norm(), 1e-8);
  }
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
