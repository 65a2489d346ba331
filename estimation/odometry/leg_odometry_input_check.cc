#include "estimation/odometry/leg_odometry_input_check.h"

#include <cmath>
#include <utility>

#include "kinematics/ground_plane.h"

namespace freedog {

LegOdometryStatus CheckJoints(const Eigen::VectorXd& q, int num_joints, std::string* message) {
  if (q.size() != num_joints) {
    *message = "expected " + std::to_string(num_joints) + " joint angles, got " + std::to_string(q.size());
    return LegOdometryStatus::kBadJoints;
  }
  for (int i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q(i))) {
      *message = "joint angle " + std::to_string(i) + " is not finite";
      return LegOdometryStatus::kBadJoints;
    }
  }
  return LegOdometryStatus::kOk;
}

LegOdometryStatus CheckTimestamp(int64_t t_ns, int64_t previous_t_ns, std::string* message) {
  if (t_ns <= previous_t_ns) {
    *message = "timestamp " + std::to_string(t_ns) + " ns is not after the previous tick " +
               std::to_string(previous_t_ns) + " ns";
    return LegOdometryStatus::kBadTimestamp;
  }
  return LegOdometryStatus::kOk;
}

LegOdometryStatus RecordFailure(LegOdometryState* state, LegOdometryStatus status, std::string message) {
  state->status = status;
  state->message = std::move(message);
  return status;
}

LegOdometryStatus ResetToKnownPose(LegOdometryState* state, int64_t t_ns, const Rigid3d& T_w_b,
                                   const Eigen::VectorXd& q, int num_joints) {
  std::string message;
  if (CheckJoints(q, num_joints, &message) != LegOdometryStatus::kOk) {
    return RecordFailure(state, LegOdometryStatus::kBadJoints, std::move(message));
  }
  *state = LegOdometryState();
  state->t_ns = t_ns;
  state->T_w_b = T_w_b;
  state->T_w_b.Normalize();
  return LegOdometryStatus::kOk;
}

LegOdometryStatus CheckUpdateInput(bool initialized, const LegOdometryInput& input, int num_joints,
                                   LegOdometryState* state) {
  if (!initialized)
    return RecordFailure(state, LegOdometryStatus::kNotInitialized, "Update before Initialize");
  std::string message;
  if (CheckTimestamp(input.t_ns, state->t_ns, &message) != LegOdometryStatus::kOk) {
    return RecordFailure(state, LegOdometryStatus::kBadTimestamp, std::move(message));
  }
  if (CheckJoints(input.q, num_joints, &message) != LegOdometryStatus::kOk) {
    return RecordFailure(state, LegOdometryStatus::kBadJoints, std::move(message));
  }
  return LegOdometryStatus::kOk;
}

LegOdometryStatus FinishTick(LegOdometryState* state, const LegOdometryInput& input, LegOdometryStatus status,
                             std::string message) {
  state->stance = input.stance;
  state->t_ns = input.t_ns;
  ++state->ticks;
  if (status != LegOdometryStatus::kOk) ++state->held_ticks;
  state->status = status;
  state->message = std::move(message);
  return status;
}

LegOdometryStatus InitialGroundNormal(bool use_given, const Eigen::Vector3d& given_normal_w,
                                      const std::vector<Eigen::Vector3d>& stance_centres_w,
                                      const Eigen::Quaterniond& q_w_b, LegOdometryState* state,
                                      Eigen::Vector3d* n_w) {
  if (use_given) {
    *n_w = given_normal_w.normalized();
    return LegOdometryStatus::kOk;
  }
  if (stance_centres_w.size() < 3) {
    return RecordFailure(state, LegOdometryStatus::kTooFewStanceFeet,
                         std::to_string(stance_centres_w.size()) +
                             " stance feet at initialisation; the ground-plane fit needs 3");
  }
  // The normal points away from the ground, i.e. towards the body.
  const GroundPlaneFitResult fit = FitGroundPlane(stance_centres_w, q_w_b * Eigen::Vector3d::UnitZ());
  if (!fit.ok)
    return RecordFailure(state, LegOdometryStatus::kDegenerate, "ground-plane fit failed: " + fit.message);
  *n_w = fit.plane.normal;
  return LegOdometryStatus::kOk;
}

}  // namespace freedog
