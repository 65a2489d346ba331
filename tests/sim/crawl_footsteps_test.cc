// The crawl walking a given list of footsteps (what a footstep planner hands over, §5.3.2).
#include <cmath>

#include <gtest/gtest.h>

#include "datasets/sim/crawl_gait.h"
#include "datasets/sim/simulation.h"

namespace freedog {
namespace {

// Three crawl cycles along a left arc: after cycle c the stance is the nominal one turned
// by 0.1 (c + 1) rad and moved forward 6 cm per cycle.
std::vector<Footstep> ArcFootsteps(const RobotModel& robot, double* final_yaw) {
  const std::vector<Eigen::Vector3d> stance = robot.NominalStanceFeet();
  std::vector<Footstep> steps;
  const char* order[4] = {"hr", "fr", "hl", "fl"};
  double yaw = 0.0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (int c = 0; c < 3; ++c) {
    yaw = 0.1 * (c + 1);
    centre += 0.06 * Eigen::Vector2d(std::cos(yaw - 0.05), std::sin(yaw - 0.05));
    const Eigen::Rotation2Dd R(yaw);
    for (const char* leg : order) {
      const int l = robot.leg_index(leg);
      steps.push_back({leg, centre + R * stance[l].head<2>()});
    }
  }
  *final_yaw = yaw;
  return steps;
}

double Yaw(const Eigen::Quaterniond& q) { return 2.0 * std::atan2(q.z(), q.w()); }

TEST(SimCrawlFootsteps, PlanPutsEveryFootOnItsTargetAndTurnsTheBody) {
  const RobotModel robot = RobotModel::LittleDog();
  CrawlGaitOptions options;
  double final_yaw = 0.0;
  options.footsteps = ArcFootsteps(robot, &final_yaw);
  const Eigen::Vector3d com_offset(-0.006, 0.0, 0.01);
  const CrawlGait gait(robot, options, com_offset);
  EXPECT_EQ(gait.steps_planned(), 12);
  const double radius = robot.leg(0).foot_radius;
  for (int i = 0; i < 12; ++i) {
    // At the end of step i its foot stands on its target.
    const double t_end = options.settle_s + (i + 1) * options.step_duration_s - 1e-6;
    const MotionPlan plan = gait.PlanAt(t_end);
    const int leg = robot.leg_index(options.footsteps[i].leg);
    EXPECT_LT((plan.p_w_f[leg].head<2>() - options.footsteps[i].p_w).norm(), 1e-9) << "step " << i;
    EXPECT_NEAR(plan.p_w_f[leg].z(), radius, 1e-12);
    // The centre of mass stays over the support triangle while a foot is in the air.
    const MotionPlan mid = gait.PlanAt(t_end - 0.4 * options.step_duration_s);
    ASSERT_EQ(mid.swing_leg, leg);
    std::vector<Eigen::Vector2d> support;
    for (int l = 0; l < 4; ++l)
      if (l != leg) support.push_back(mid.p_w_f[l].head<2>());
    const Eigen::Vector2d com = mid.p_w_b.head<2>() + (mid.q_w_b * com_offset).head<2>();
    EXPECT_GE(SupportMargin(com, support[0], support[1], support[2]), options.stability_margin_m - 1e-6);
  }
  EXPECT_NEAR(Yaw(gait.PlanAt(gait.duration_s()).q_w_b), final_yaw, 1e-9);
}

TEST(SimCrawlFootsteps, UnknownLegIsRejected) {
  CrawlGaitOptions options;
  options.footsteps = {{"tail", Eigen::Vector2d(0.1, 0.0)}};
  EXPECT_THROW(CrawlGait(RobotModel::LittleDog(), options, Eigen::Vector3d::Zero()), std::invalid_argument);
}

TEST(SimCrawlFootsteps, MujocoWalksTheArc) {
  const RobotModel robot = RobotModel::LittleDog();
  SimScenarioOptions options = ScenarioPreset("walk_straight");
  double final_yaw = 0.0;
  options.gait.footsteps = ArcFootsteps(robot, &final_yaw);
  const SimResult r = RunSimulation(robot, options, 0);
  std::cout << r.summary.BriefReport() << "\n";
  EXPECT_EQ(r.summary.steps_completed, 12);
  EXPECT_FALSE(r.summary.body_touched_ground);
  EXPECT_EQ(r.summary.ik_failures, 0);
  const BodyStateSample& end = r.dataset.truth.body.back();
  EXPECT_NEAR(Yaw(end.q_w_b), final_yaw, 0.05);
  // The plan's final body position, within the drift of an open-loop crawl.
  const Eigen::Vector3d com_offset_guess(-0.006, 0.0, 0.0);
  CrawlGaitOptions gait = options.gait;
  const MotionPlan planned = CrawlGait(robot, gait, com_offset_guess).PlanAt(1e9);
  EXPECT_LT((end.p_w_b - planned.p_w_b).head<2>().norm(), 0.03);
}

}  // namespace
}  // namespace freedog
