#include "estimation/odometry/kinodynamic_odometry.h"

#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "estimation/odometry/leg_odometry_input_check.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/rotation.h"

namespace freedog {

bool KinodynamicOdometryOptions::IsValid(std::string* error) const {
  if (ground_normal == GroundNormal::kGiven &&
      !(ground_normal_w.allFinite() && ground_normal_w.norm() > 1e-9)) {
    if (error) *error = "ground_normal_w must be a finite non-zero vector";
    return false;
  }
  if (!(max_interval_s > 0.0) || !std::isfinite(max_interval_s)) {
    if (error) *error = "max_interval_s must be finite and > 0";
    return false;
  }
  return chains.IsValid(error) && joint_velocity.IsValid(error) && flank_steps.IsValid(error);
}

KinodynamicOdometry::KinodynamicOdometry(const RobotModel& robot, const KinodynamicOdometryOptions& options)
    : robot_(robot),
      options_(options),
      solver_(robot, options.chains),
      joint_velocity_(robot.num_joints(), options.joint_velocity),
      flank_steps_(robot.num_joints(), options.flank_steps) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("KinodynamicOdometry: " + error);
  if (robot_.num_legs() != kOdometryLegs)
    throw std::invalid_argument("KinodynamicOdometry: the robot must have 4 legs");
}

LegOdometryStatus KinodynamicOdometry::Fail(LegOdometryStatus status, std::string message) {
  return RecordFailure(&state_, status, std::move(message));
}

LegOdometryStatus KinodynamicOdometry::Initialize(int64_t t_ns, const Rigid3d& T_w_b,
                                                  const Eigen::VectorXd& q, const FootFlags& stance) {
  initialized_ = false;
  if (ResetToKnownPose(&state_, t_ns, T_w_b, q, robot_.num_joints()) != LegOdometryStatus::kOk) {
    return state_.status;
  }
  std::vector<Eigen::Vector3d> stance_centres;
  const std::vector<Eigen::Vector3d> p_b_f = FootPositions<double>(robot_, q);
  for (int i = 0; i < kOdometryLegs; ++i) {
    state_.p_w_f[i] = state_.T_w_b * p_b_f[i];
    if (stance[i]) stance_centres.push_back(state_.p_w_f[i]);
  }
  if (InitialGroundNormal(options_.ground_normal == KinodynamicOdometryOptions::GroundNormal::kGiven,
                          options_.ground_normal_w, stance_centres, state_.T_w_b.q, &state_,
                          &n_w_) != LegOdometryStatus::kOk) {
    return state_.status;
  }
  joint_velocity_.Reset();
  joint_velocity_.Add(t_ns, q);
  flank_steps_.Reset(q);
  q_prev_ = q;
  state_.stance = stance;
  state_.status = LegOdometryStatus::kOk;
  last_velocities_ = KinodynamicVelocities();
  initialized_ = true;
  return state_.status;
}

LegOdometryStatus KinodynamicOdometry::Update(const LegOdometryInput& input) {
  if (CheckUpdateInput(initialized_, input, robot_.num_joints(), &state_) != LegOdometryStatus::kOk) {
    return state_.status;
  }
  std::string message;
  const double dt = 1e-9 * static_cast<double>(input.t_ns - state_.t_ns);
  const FootFlags support = SupportFeet(state_.stance, input.stance, options_.support_rule);
  // The support legs' joints lose their flank steps; q is what both integrators see
  // (input.q was checked above, so Add accepts it).
  std::vector<bool> tracked(robot_.num_joints(), false);
  for (int i = 0; i < kOdometryLegs; ++i) {
    if (!support[i]) continue;
    for (int k = 0; k < 3; ++k) tracked[robot_.leg(i).first_joint_index + k] = true;
  }
  flank_steps_.Add(input.q, tracked);
  const Eigen::VectorXd q = flank_steps_.corrected();
  joint_velocity_.Add(input.t_ns, q);
  const Eigen::VectorXd& qdot = joint_velocity_.velocity();

  LegOdometryStatus status = LegOdometryStatus::kOk;
  message.clear();
  int num_support = 0;
  for (bool s : support) num_support += s ? 1 : 0;
  const Eigen::Matrix3d R0 = state_.T_w_b.Rotation();
  Eigen::Matrix3d R1 = R0;
  Eigen::Vector3d p_b1 = state_.T_w_b.t;
  FootPositionsW p_fc1 = state_.p_w_f;
  if (dt > options_.max_interval_s) {
    status = LegOdometryStatus::kBadTimestamp;
    message = "interval of " + std::to_string(dt) + " s exceeds max_interval_s: pose held";
  } else if (num_support < 3) {
    status = LegOdometryStatus::kTooFewStanceFeet;
    message = std::to_string(num_support) + " support feet; the closed-chain model needs 3: pose held";
  } else {
    // Model evaluation point: interval start (Euler) or midpoint (orientation advanced half a
    // step with the start twist, joint angles interpolated).
    KinodynamicVelocities vel = solver_.Solve(q_prev_, qdot, support, R0.transpose() * n_w_);
    Eigen::Matrix3d R_eval = R0;
    if (vel.ok && options_.integrator == KinodynamicOdometryOptions::Integrator::kMidpoint) {
      R_eval = R0 * ExpSO3<double>(Eigen::Vector3d(vel.w_b * (0.5 * dt)));
      const Eigen::VectorXd q_mid = 0.5 * (q_prev_ + q);
      vel = solver_.Solve(q_mid, qdot, support, R_eval.transpose() * n_w_);
    }
    if (!vel.ok) {
      status = LegOdometryStatus::kDegenerate;
      message = vel.message + ": pose held";
    } else {
      last_velocities_ = vel;
      R1 = R0 * ExpSO3<double>(Eigen::Vector3d(vel.w_b * dt));
      p_b1 += dt * (R_eval * vel.v_b);
      for (int i = 0; i < kOdometryLegs; ++i) {
        if (support[i]) p_fc1[i] += dt * (R_eval * vel.v_fc_b[i]);
      }
    }
  }

  const std::vector<Eigen::Vector3d> p_b_f = FootPositions<double>(robot_, q);
  if (status == LegOdometryStatus::kOk) {
    if (options_.body_position == KinodynamicOdometryOptions::BodyPosition::kFromFootCentres) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int i = 0; i < kOdometryLegs; ++i) {
        if (support[i]) sum += p_fc1[i] - R1 * p_b_f[i];
      }
      p_b1 = sum / static_cast<double>(num_support);
    }
    state_.T_w_b = Rigid3d(Eigen::Quaterniond(R1).normalized(), p_b1);
    state_.p_w_f = p_fc1;
  }
  for (int i = 0; i < kOdometryLegs; ++i) {
    if (input.stance[i] && state_.stance[i]) continue;
    state_.p_w_f[i] = state_.T_w_b * p_b_f[i];
  }
  q_prev_ = q;
  return FinishTick(&state_, input, status, std::move(message));
}

}  // namespace freedog
