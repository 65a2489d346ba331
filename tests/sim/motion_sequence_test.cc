// The wiggle-then-trot sequence: the handover is continuous (the wiggle stands where the
// trot sets off), times and steps add up, steering reaches the trot only once it plays, and
// a sequence whose first motion ends elsewhere is refused.
#include "datasets/sim/motion_sequence.h"

#include <memory>
#include <stdexcept>

#include <gtest/gtest.h>

#include "datasets/sim/body_oscillation.h"
#include "datasets/sim/trot_gait.h"

namespace freedog {
namespace {

const Eigen::Vector3d kComOffset(-0.006, 0.002, 0.01);

BodyOscillationOptions Wiggle() {
  BodyOscillationOptions o;
  o.duration_s = 4.0;
  o.ramp_s = 1.0;
  o.amplitude_m = Eigen::Vector3d(0.01, 0.01, 0.015);
  o.amplitude_rad = Eigen::Vector3d(0.12, 0.12, 0.15);
  return o;
}

TEST(SimMotionSequence, TheTrotSetsOffWhereTheWiggleStandsAndTimesAddUp) {
  const RobotModel robot = RobotModel::LittleDog();
  TrotGaitOptions trot;
  trot.cycles = 4;
  trot.turn_rate_rad_s = 0.0;
  auto walk = std::make_unique<TrotGait>(robot, trot, kComOffset);
  const TrotGait reference(robot, trot, kComOffset);
  BodyOscillationOptions wiggle = Wiggle();
  wiggle.rest_offset_m = walk->initial_body_position().head<2>();
  const BodyOscillation stand(robot, wiggle);
  const double handover = stand.duration_s();
  MotionSequence sequence(std::make_unique<BodyOscillation>(robot, wiggle), std::move(walk));
  EXPECT_NEAR(sequence.duration_s(), handover + reference.duration_s(), 1e-12);
  EXPECT_EQ(sequence.steps_planned(), reference.steps_planned());
  EXPECT_EQ(sequence.initial_body_position(), stand.initial_body_position());
  // Before the handover the wiggle plays (it does move the body), after it the trot, shifted.
  EXPECT_GT((sequence.PlanAt(0.35 * handover).p_w_b - stand.initial_body_position()).norm(), 1e-3);
  EXPECT_EQ(sequence.PlanAt(0.35 * handover).p_w_b, stand.PlanAt(0.35 * handover).p_w_b);
  for (double t : {0.0, 0.3, 1.7}) {
    // (handover + t) - handover is t to round-off.
    EXPECT_LT((sequence.PlanAt(handover + t).p_w_b - reference.PlanAt(t).p_w_b).norm(), 1e-12) << t;
    EXPECT_EQ(sequence.StepsCompletedAt(handover + t), reference.StepsCompletedAt(t)) << t;
  }
  EXPECT_EQ(sequence.StepsCompletedAt(0.5 * handover), 0);
  // Continuous: the body and the feet just before and at the handover agree to 1 mm.
  const MotionPlan before = sequence.PlanAt(handover - 1e-9), after = sequence.PlanAt(handover);
  EXPECT_LT((before.p_w_b - after.p_w_b).norm(), 1e-3);
  for (size_t l = 0; l < after.p_w_f.size(); ++l) EXPECT_LT((before.p_w_f[l] - after.p_w_f[l]).norm(), 1e-3);
  // A turn commanded during the wiggle is ignored; once the trot plays it turns.
  sequence.SetTurnRate(0.5 * handover, 0.5);
  EXPECT_LT(sequence.PlanAt(handover + 1.0).q_w_b.angularDistance(reference.PlanAt(1.0).q_w_b), 1e-12);
  sequence.SetTurnRate(handover + 1.0, 0.5);
  EXPECT_GT(sequence.PlanAt(handover + 2.0).q_w_b.angularDistance(reference.PlanAt(2.0).q_w_b), 0.1);
}

TEST(SimMotionSequence, ADiscontinuousHandoverIsRefused) {
  const RobotModel robot = RobotModel::LittleDog();
  TrotGaitOptions trot;
  trot.cycles = 2;
  // The wiggle stands at the stance centre, the trot sets off with the body behind it by the
  // centre of mass offset (6 mm): refused, naming the body.
  try {
    MotionSequence(std::make_unique<BodyOscillation>(robot, Wiggle()),
                   std::make_unique<TrotGait>(robot, trot, kComOffset));
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the body ends at"), std::string::npos) << e.what();
  }
  EXPECT_THROW(MotionSequence(nullptr, std::make_unique<TrotGait>(robot, trot, kComOffset)),
               std::invalid_argument);
}

}  // namespace
}  // namespace freedog
