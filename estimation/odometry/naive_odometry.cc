#include "estimation/odometry/naive_odometry.h"

#include <stdexcept>
#include <utility>
#include <vector>

#include "estimation/odometry/leg_odometry_input_check.h"
#include "kinematics/leg_kinematics.h"

namespace freedog {

bool NaiveOdometryOptions::IsValid(std::string* error) const { return registration.IsValid(error); }

NaiveOdometry::NaiveOdometry(const RobotModel& robot, const NaiveOdometryOptions& options)
    : robot_(robot), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("NaiveOdometry: " + error);
  if (robot_.num_legs() != kOdometryLegs)
    throw std::invalid_argument("NaiveOdometry: the robot must have 4 legs");
}

LegOdometryStatus NaiveOdometry::Fail(LegOdometryStatus status, std::string message) {
  return RecordFailure(&state_, status, std::move(message));
}

LegOdometryStatus NaiveOdometry::Initialize(int64_t t_ns, const Rigid3d& T_w_b, const Eigen::VectorXd& q,
                                            const FootFlags& stance) {
  if (ResetToKnownPose(&state_, t_ns, T_w_b, q, robot_.num_joints()) != LegOdometryStatus::kOk) {
    initialized_ = false;
    return state_.status;
  }
  const std::vector<Eigen::Vector3d> p_b_f = FootPositions<double>(robot_, q);
  for (int i = 0; i < kOdometryLegs; ++i) state_.p_w_f[i] = state_.T_w_b * p_b_f[i];
  state_.stance = stance;
  state_.status = LegOdometryStatus::kOk;
  initialized_ = true;
  return state_.status;
}

LegOdometryStatus NaiveOdometry::Update(const LegOdometryInput& input) {
  if (CheckUpdateInput(initialized_, input, robot_.num_joints(), &state_) != LegOdometryStatus::kOk) {
    return state_.status;
  }
  std::string message;
  const std::vector<Eigen::Vector3d> p_b_f = FootPositions<double>(robot_, input.q);

  // §4.1.1: solve R_w_b p_b_f_i + p_w_b = p_w_f_i over the feet that held the ground.
  const FootFlags support = SupportFeet(state_.stance, input.stance, options_.support_rule);
  std::vector<Eigen::Vector3d> support_b, support_w;
  for (int i = 0; i < kOdometryLegs; ++i) {
    if (!support[i]) continue;
    support_b.push_back(p_b_f[i]);
    support_w.push_back(state_.p_w_f[i]);
  }
  LegOdometryStatus status = LegOdometryStatus::kOk;
  message.clear();
  if (support_b.size() < 3) {
    status = LegOdometryStatus::kTooFewStanceFeet;
    message = std::to_string(support_b.size()) + " support feet; the naive model needs 3: pose held";
  } else {
    const RigidRegistrationResult reg =
        (support_b.size() == 3 && options_.closed_form_for_three)
            ? RegisterThreePoints(support_b.data(), support_w.data(), options_.registration)
            : RegisterPointsLeastSquares(support_b, support_w, {}, options_.registration);
    if (reg.ok) {
      state_.T_w_b = reg.T_a_b;
    } else {
      status = LegOdometryStatus::kDegenerate;
      message = "registration failed (" + reg.message + "): pose held";
    }
  }

  // Handover: anchors stay for feet still in stance, touching-down feet are anchored, the
  // rest follow the body by forward kinematics.
  for (int i = 0; i < kOdometryLegs; ++i) {
    if (input.stance[i] && state_.stance[i]) continue;
    state_.p_w_f[i] = state_.T_w_b * p_b_f[i];
  }
  return FinishTick(&state_, input, status, std::move(message));
}

}  // namespace freedog
