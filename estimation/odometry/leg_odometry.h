// Common shape of the three leg-odometry models of §4.1-4.3: per 100 Hz tick the joint
// angles, which feet are in stance (from a contact detector or the gait schedule) and, for
// the models that use it, a body orientation; out comes the body pose T_w_b and the foot
// centre positions in W. All three assume a known initial pose (§4.1.1, §4.2.1, §4.3.3).
//
// Support rule shared by all models (SupportRule): the feet taken to have held the ground
// over the interval between two ticks ("support feet") have their world position at the new
// tick predicted by the contact model (fixed, rolled or integrated) and used for the body
// estimate; afterwards feet no longer in stance are released (flight: forward kinematics from
// the new body pose) and feet that touched down are anchored at the new body pose + forward
// kinematics (§4.1.1: "once this foot returns to the ground, its position may be recorded").
// By default a support foot must be in stance at both ticks: a foot flagged as lifted at the
// new tick has usually left the ground some time before it, and §4.1.1 drops it. A gait whose
// support sets swap exactly at one tick (an ideal trot) has no foot in stance at both ticks of
// that interval; kStanceAtPreviousTick keeps it tracked by trusting the lifting feet for
// that one interval.
//
// Bad input (wrong size or non-finite joint angles, a non-increasing timestamp, a missing
// orientation where one is needed, too few support feet) never throws: Update returns a
// status other than kOk, state() says why in `message`, and the pose is held.
#ifndef FREEDOG_ESTIMATION_ODOMETRY_LEG_ODOMETRY_H_
#define FREEDOG_ESTIMATION_ODOMETRY_LEG_ODOMETRY_H_

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kinematics/rigid_transform.h"

namespace freedog {

// The LittleDog has four legs (RobotModel requires fl, fr, hl, hr).
constexpr int kOdometryLegs = 4;
using FootFlags = std::array<bool, kOdometryLegs>;
using FootPositionsW = std::array<Eigen::Vector3d, kOdometryLegs>;

enum class LegOdometryStatus {
  kOk,                // pose updated from the model
  kNotInitialized,    // Update before Initialize
  kBadJoints,         // q has the wrong size or a non-finite entry: state held
  kBadTimestamp,      // t_ns not after the previous tick: tick ignored, state held; or
                      // (kinodynamic) an interval too long to integrate: pose held, time advanced
  kBadOrientation,    // orientation required but missing/non-finite: state held
  kTooFewStanceFeet,  // not enough support feet for this model: pose held, feet re-anchored
  kDegenerate,        // the support geometry or linear system is degenerate: pose held
};

const char* LegOdometryStatusName(LegOdometryStatus status);

enum class SupportRule {
  kStanceAtBothTicks,     // support = stance at the previous and at the new tick
  kStanceAtPreviousTick,  // support = stance at the previous tick (lifting feet included)
};

inline FootFlags SupportFeet(const FootFlags& previous, const FootFlags& current, SupportRule rule) {
  FootFlags support = previous;
  if (rule == SupportRule::kStanceAtBothTicks) {
    for (int i = 0; i < kOdometryLegs; ++i) support[i] = previous[i] && current[i];
  }
  return support;
}

// One tick of input.
struct LegOdometryInput {
  int64_t t_ns = 0;
  Eigen::VectorXd q;   // joint angles (rad), RobotModel::joint_names() order
  FootFlags stance{};  // true = foot in contact at t_ns
  // Body orientation R_w_b (IMU onboard estimate or mocap); only rolling contact (§4.2) uses
  // it. Leave has_orientation false when none is available.
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  bool has_orientation = false;
};

// Estimate after a tick.
struct LegOdometryState {
  int64_t t_ns = 0;
  Rigid3d T_w_b;
  FootPositionsW p_w_f;  // foot sphere centres in W (stance: model; flight: FK)
  FootFlags stance{};    // flags of the last accepted tick
  LegOdometryStatus status = LegOdometryStatus::kNotInitialized;
  std::string message;     // empty for kOk
  int64_t ticks = 0;       // accepted ticks since Initialize
  int64_t held_ticks = 0;  // of those, ticks where the pose was held (status != kOk)
};

// Interface the bench and the estimators use to run any of the models.
class LegOdometry {
 public:
  virtual ~LegOdometry() = default;
  virtual const char* name() const = 0;
  // Known initial pose, joint angles and contacts at t_ns. Returns kBadJoints for bad q
  // (then the model stays uninitialised); stance feet are anchored by forward kinematics.
  virtual LegOdometryStatus Initialize(int64_t t_ns, const Rigid3d& T_w_b, const Eigen::VectorXd& q,
                                       const FootFlags& stance) = 0;
  virtual LegOdometryStatus Update(const LegOdometryInput& input) = 0;
  virtual const LegOdometryState& state() const = 0;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_LEG_ODOMETRY_H_
