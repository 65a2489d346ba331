#include "estimation/odometry/rolling_contact_odometry.h"

#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "estimation/odometry/leg_odometry_input_check.h"
#include "kinematics/foot_contact.h"
#include "kinematics/leg_kinematics.h"

namespace freedog {

bool RollingContactOdometryOptions::IsValid(std::string* error) const {
  if (ground_normal == GroundNormal::kGiven &&
      !(ground_normal_w.allFinite() && ground_normal_w.norm() > 1e-9)) {
    if (error) *error = "ground_normal_w must be a finite non-zero vector";
    return false;
  }
  if (!(min_roll_angle >= 0.0) || !std::isfinite(min_roll_angle)) {
    if (error) *error = "min_roll_angle must be finite and >= 0";
    return false;
  }
  return true;
}

RollingContactOdometry::RollingContactOdometry(const RobotModel& robot,
                                               const RollingContactOdometryOptions& options)
    : robot_(robot), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("RollingContactOdometry: " + error);
  if (robot_.num_legs() != kOdometryLegs) {
    throw std::invalid_argument("RollingContactOdometry: the robot must have 4 legs");
  }
}

LegOdometryStatus RollingContactOdometry::Fail(LegOdometryStatus status, std::string message) {
  return RecordFailure(&state_, status, std::move(message));
}

LegOdometryStatus RollingContactOdometry::Initialize(int64_t t_ns, const Rigid3d& T_w_b,
                                                     const Eigen::VectorXd& q, const FootFlags& stance) {
  initialized_ = false;
  if (ResetToKnownPose(&state_, t_ns, T_w_b, q, robot_.num_joints()) != LegOdometryStatus::kOk) {
    return state_.status;
  }
  std::vector<Eigen::Vector3d> stance_centres;
  for (int i = 0; i < kOdometryLegs; ++i) {
    const Rigid3d T_w_f = state_.T_w_b * FootPose<double>(robot_.leg(i), LegJoints<double>(robot_, i, q));
    state_.p_w_f[i] = T_w_f.t;
    R_w_f_[i] = T_w_f.Rotation();
    if (stance[i]) stance_centres.push_back(T_w_f.t);
  }
  if (InitialGroundNormal(options_.ground_normal == RollingContactOdometryOptions::GroundNormal::kGiven,
                          options_.ground_normal_w, stance_centres, state_.T_w_b.q, &state_,
                          &n_w_) != LegOdometryStatus::kOk) {
    return state_.status;
  }
  state_.stance = stance;
  state_.status = LegOdometryStatus::kOk;
  initialized_ = true;
  return state_.status;
}

Eigen::Vector3d RollingContactOdometry::RollDisplacement(const Eigen::Matrix3d& R_w_f0,
                                                         const Eigen::Matrix3d& R_w_f1, double radius) const {
  if (options_.roll_update == RollingContactOdometryOptions::RollUpdate::kIncrementalRotation) {
    const Eigen::Vector3d dphi = LogSO3<double>(Eigen::Matrix3d(R_w_f1 * R_w_f0.transpose()));
    return RollingCentreDisplacement<double>(dphi, n_w_, radius);
  }
  // Contact points (unit directions) in the foot frame before and after.
  const Eigen::Vector3d c0 = -(R_w_f0.transpose() * n_w_);
  const Eigen::Vector3d c1 = -(R_w_f1.transpose() * n_w_);
  const Eigen::Vector3d m_f = c0.cross(c1);
  const double theta = std::atan2(m_f.norm(), c0.dot(c1));
  if (theta < options_.min_roll_angle) return Eigen::Vector3d::Zero();
  // Great-circle plane normal in W (at the new orientation); the ground line it cuts is
  // n x m_w, oriented so that the centre moves the way the foot rolls (the old contact point
  // ends up behind, on the side the foot rolled away from).
  const Eigen::Vector3d m_w = R_w_f1 * m_f;
  const Eigen::Vector3d v_roll = n_w_.cross(m_w);
  const double norm = v_roll.norm();
  if (norm < 1e-300) return Eigen::Vector3d::Zero();
  return (radius * theta / norm) * v_roll;
}

LegOdometryStatus RollingContactOdometry::Update(const LegOdometryInput& input) {
  if (CheckUpdateInput(initialized_, input, robot_.num_joints(), &state_) != LegOdometryStatus::kOk) {
    return state_.status;
  }
  std::string message;
  if (!input.has_orientation || !input.q_w_b.coeffs().allFinite() || input.q_w_b.norm() < 0.5) {
    return Fail(LegOdometryStatus::kBadOrientation,
                "rolling contact needs a finite body orientation every tick (none given): state held");
  }
  const Eigen::Quaterniond q_w_b = input.q_w_b.normalized();
  const Eigen::Matrix3d R_w_b = q_w_b.toRotationMatrix();

  std::array<Rigid3d, kOdometryLegs> T_b_f;
  for (int i = 0; i < kOdometryLegs; ++i)
    T_b_f[i] = FootPose<double>(robot_.leg(i), LegJoints<double>(robot_, i, input.q));

  // Roll each support foot (§4.2.1), then p_w_b = mean_i (p_w_f_i - R_w_b p_b_f_i).
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int support = 0;
  std::array<Eigen::Matrix3d, kOdometryLegs> R_w_f_new;
  const FootFlags support_feet = SupportFeet(state_.stance, input.stance, options_.support_rule);
  for (int i = 0; i < kOdometryLegs; ++i) {
    R_w_f_new[i] = R_w_b * T_b_f[i].Rotation();
    if (!support_feet[i]) continue;
    state_.p_w_f[i] += RollDisplacement(R_w_f_[i], R_w_f_new[i], robot_.leg(i).foot_radius);
    sum += state_.p_w_f[i] - R_w_b * T_b_f[i].t;
    ++support;
  }
  LegOdometryStatus status = LegOdometryStatus::kOk;
  message.clear();
  state_.T_w_b.q = q_w_b;
  if (support > 0) {
    state_.T_w_b.t = sum / static_cast<double>(support);
  } else {
    status = LegOdometryStatus::kTooFewStanceFeet;
    message = "no support foot: orientation from the input, position held";
  }
  for (int i = 0; i < kOdometryLegs; ++i) {
    R_w_f_[i] = R_w_f_new[i];
    if (input.stance[i] && state_.stance[i]) continue;
    state_.p_w_f[i] = state_.T_w_b * T_b_f[i].t;
  }
  return FinishTick(&state_, input, status, std::move(message));
}

}  // namespace freedog
