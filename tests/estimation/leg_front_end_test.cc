#include "estimation/leg_front_end.h"

#include <cmath>

#include <gtest/gtest.h>

#include "estimation/prior_factors.h"

namespace freedog {
namespace {

constexpr int64_t kMs = 1000000;

SlidingWindowOptions Converging() {
  // Enough iterations and time to converge however loaded the machine is.
  SlidingWindowOptions options;
  options.max_iterations = 20;
  options.max_solver_time_s = 1.0;
  return options;
}

class LegFrontEndTest : public ::testing::Test {
 protected:
  void SetUp() override {
    setup_.robot = &robot_;
    setup_.joint_names = robot_.joint_names();
    setup_.foot_names = robot_.foot_names();
    legs_.Initialize(setup_, &health_);
    NodeState start;
    smoother_.Initialize(start, Matrix6d::Identity() / 1e-3, Matrix9d::Identity());
    q_ = robot_.NominalStanceJoints();
  }

  // A node at t_ns, at the start pose unless moved by `shift` (then pinned there by a tight
  // prior), observed by the legs with the given stance.
  void Node(int64_t t_ns, const FootFlags& stance, const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
    NodeState guess;
    guess.t_ns = t_ns;
    smoother_.AddNode(guess, nullptr);
    if (shift.norm() > 0.0) {
      const Rigid3d T_w_b(Eigen::Quaterniond::Identity(), shift);
      smoother_.AddFactor(MakePosePriorFactor(T_w_b, Matrix6d::Identity() / 1e-4), nullptr,
                          {smoother_.newest_pose_block()});
    }
    LegFrontEnd::Tick tick;
    tick.t_ns = t_ns;
    tick.q = q_;
    tick.stance = stance;
    tick.usable.fill(true);
    legs_.ObserveNode(tick, guess.T_w_b, std::nullopt, &smoother_);
    ASSERT_TRUE(smoother_.Solve().usable);
    legs_.ReleaseSlips(t_ns, &smoother_);
  }

  // A joint tick at t_ms through ReadJoints (so the torques are seen), every joint's torque
  // `tau` (NaN: none reported).
  LegFrontEnd::Tick Tick(int64_t t_ms, const Eigen::VectorXd& q, double tau = std::nan("")) {
    JointSample sample;
    sample.t_ns = t_ms * kMs;
    sample.q = q;
    if (std::isfinite(tau)) sample.tau = Eigen::VectorXd::Constant(q.size(), tau);
    return legs_.Update(sample.t_ns, legs_.ReadJoints(sample), Eigen::Quaterniond::Identity(), &smoother_);
  }

  RobotModel robot_ = RobotModel::LittleDog();
  EstimatorSetup setup_;
  EstimatorHealth health_;
  LegFrontEnd legs_;
  SlidingWindowSmoother smoother_{Converging()};
  Eigen::VectorXd q_;
};

TEST_F(LegFrontEndTest, FootholdOpensAtTouchdownAndClosesAtLiftoff) {
  // §4.4: the start stands on four feet, four footholds.
  legs_.Start(0, q_, Rigid3d(), &smoother_);
  EXPECT_EQ(smoother_.num_open_landmarks(), 4u);
  // Foot 0 lifts off: its foothold is closed but stays in the window (its observers do).
  Node(100 * kMs, {false, true, true, true});
  EXPECT_EQ(smoother_.num_open_landmarks(), 3u);
  EXPECT_EQ(smoother_.num_landmarks(), 4u);
  EXPECT_FALSE(smoother_.IsLandmarkOpen(0));
  // It touches down again: a new foothold; the other feet keep theirs.
  Node(200 * kMs, {true, true, true, true});
  EXPECT_EQ(smoother_.num_open_landmarks(), 4u);
  EXPECT_EQ(smoother_.num_landmarks(), 5u);
  for (int64_t id : {1, 2, 3, 4}) EXPECT_TRUE(smoother_.IsLandmarkOpen(id)) << id;
  // Consistent observations: nothing slipped.
  EXPECT_EQ(legs_.health().slips_released, 0u);
}

TEST_F(LegFrontEndTest, FootholdsTheNodeCannotReconcileAreReleased) {
  // The node is pinned 10 cm from where the footholds put it: every stance foot's residual
  // (a few mm of sigma) is far beyond slip_release_sigma = 8, so all four are released.
  legs_.Start(0, q_, Rigid3d(), &smoother_);
  Node(100 * kMs, {true, true, true, true});
  EXPECT_EQ(legs_.health().slips_released, 0u);
  Node(200 * kMs, {true, true, true, true}, Eigen::Vector3d(0.1, 0.0, 0.0));
  EXPECT_EQ(legs_.health().slips_released, 4u);
  EXPECT_EQ(smoother_.num_open_landmarks(), 0u);
  // The next node opens new footholds for the released feet.
  Node(300 * kMs, {true, true, true, true}, Eigen::Vector3d(0.1, 0.0, 0.0));
  EXPECT_EQ(smoother_.num_open_landmarks(), 4u);
}

TEST_F(LegFrontEndTest, EncoderJumpIsSubtractedFromThenOn) {
  // A 0.1 rad step on one joint between quiet ticks, its torque holding the gear on one flank
  // throughout (0.3 N m), is a missed-count jump: the leg sits out the suspect tick, the jump
  // is confirmed on the next and subtracted from every later reading (to round-off, 1e-12 rad).
  legs_.Start(0, q_, Rigid3d(), &smoother_);
  const int joint = robot_.leg(0).first_joint_index + 1;
  Eigen::VectorXd jumped = q_;
  jumped[joint] += 0.1;
  EXPECT_TRUE(Tick(10, q_, 0.3).usable[0]);
  const LegFrontEnd::Tick suspect = Tick(20, jumped, 0.3);
  EXPECT_FALSE(suspect.usable[0]);
  EXPECT_TRUE(suspect.usable[1]);
  EXPECT_EQ(legs_.health().encoder_jumps, 0u);
  const LegFrontEnd::Tick confirmed = Tick(30, jumped, 0.3);
  EXPECT_EQ(legs_.health().encoder_jumps, 1u);
  EXPECT_NEAR(confirmed.q[joint], q_[joint], 1e-12);
  JointSample later;
  later.t_ns = 40 * kMs;
  later.q = jumped;
  EXPECT_NEAR(legs_.ReadJoints(later)[joint], q_[joint], 1e-12);
}

TEST_F(LegFrontEndTest, GearFlankSwitchIsNotAnEncoderJump) {
  // The same joint steps by 0.075 rad (a 0.06 rad backlash, above the nominal 0.035, plus
  // 0.015 rad of motion) as its torque turns from -0.3 to +0.3 N m: a flank switch, as a
  // stance knee's before liftoff. It must not be subtracted (before the torque test, every
  // gait cycle's switch added 0.07 rad to that joint's offset). With the torque held at
  // +0.3 N m throughout the same step is a jump (the discrimination is the torque, not the
  // size).
  legs_.Start(0, q_, Rigid3d(), &smoother_);
  const int joint = robot_.leg(0).first_joint_index + 2;
  Eigen::VectorXd switched = q_;
  switched[joint] += 0.075;
  Tick(10, q_, -0.3);
  EXPECT_FALSE(Tick(20, switched, 0.3).usable[0]);  // suspect until the torque says otherwise
  const LegFrontEnd::Tick after = Tick(30, switched, 0.3);
  EXPECT_EQ(legs_.health().encoder_jumps, 0u);
  EXPECT_EQ(after.q[joint], switched[joint]);

  Eigen::VectorXd jumped = switched;
  jumped[joint] += 0.075;
  Tick(40, switched, 0.3);
  Tick(50, jumped, 0.3);
  Tick(60, jumped, 0.3);
  EXPECT_EQ(legs_.health().encoder_jumps, 1u);
}

TEST_F(LegFrontEndTest, WithoutTorquesOnlyStepsBeyondTheWidestFlankSwitchAreJumps) {
  // No torque columns: the flank is unknown, so a step counts as a jump only beyond
  // max_joint_step_rad + (1 + backlash_spread) b = 0.07 + 1.3 x 0.035 = 0.1155 rad.
  legs_.Start(0, q_, Rigid3d(), &smoother_);
  const int joint = robot_.leg(1).first_joint_index + 2;
  Eigen::VectorXd stepped = q_;
  stepped[joint] += 0.1;
  Tick(10, q_);
  Tick(20, stepped);
  Tick(30, stepped);
  EXPECT_EQ(legs_.health().encoder_jumps, 0u);
  Eigen::VectorXd jumped = stepped;
  jumped[joint] += 0.3;
  Tick(40, jumped);
  Tick(50, jumped);
  EXPECT_EQ(legs_.health().encoder_jumps, 1u);
}

TEST_F(LegFrontEndTest, RepeatedJointStampsAreRejected) {
  int ticks = 0;
  const LegFrontEnd::TickHandler count = [&](const JointSample&) { ++ticks; };
  JointSample j;
  j.t_ns = 10 * kMs;
  j.q = q_;
  legs_.AddJoints(j, count);
  legs_.AddJoints(j, count);
  EXPECT_EQ(ticks, 1);
  EXPECT_EQ(legs_.health().joint_rejected, 1u);
  EXPECT_EQ(health_.rejected, 1u);
}

}  // namespace
}  // namespace freedog
