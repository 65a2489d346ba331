// Inverse kinematics of one leg: joint angles that put the foot centre at a point in B.
//
// For the LittleDog's roll-pitch-pitch legs (axes x, y, y in body-aligned joint frames) the
// solution is analytic: the hip roll follows from the y-z geometry (the lateral offset of
// the leg plane must equal the sum of the y offsets along the chain), the knee from the law
// of cosines in the leg plane and the hip pitch from the angle between two vectors in that
// plane. Every branch (2 roll x 2 knee, and the 2 pi copies that the wide hip-pitch range
// admits) is enumerated; those inside the limits are kept and the one nearest the seed wins;
// a Newton step polishes it. Other chain structures use damped Newton from the seed,
// projected onto the limits. Every answer is checked by forward kinematics: kOk is returned
// only if the foot lands within `max_error_m` of the target.
#ifndef FREEDOG_KINEMATICS_LEG_IK_H_
#define FREEDOG_KINEMATICS_LEG_IK_H_

#include <string>

#include <Eigen/Core>

#include "kinematics/robot_model.h"

namespace freedog {

struct LegIkOptions {
  // Newton polishing stops when the foot position error falls below this (m).
  double tolerance = 1e-12;
  // Newton iterations: polishing the analytic answer needs 1-2; the numerical fallback for
  // non roll-pitch-pitch legs may need tens from a poor seed.
  int max_iterations = 50;
  // Keep the answer inside [lower, upper] of every joint. Off: any branch may be returned
  // (useful to diagnose why a target fails, kJointLimits is then never reported).
  bool respect_limits = true;
  // A solution is accepted (kOk) only if FK of it is within this distance of the target (m).
  double max_error_m = 1e-9;
  // Slack on the joint limits (rad), so that a target computed from a configuration exactly
  // on a limit is not rejected for round-off.
  double limit_slack = 1e-9;
  // Use the closed-form solution when the leg has the roll-pitch-pitch structure. Off forces
  // the Newton fallback (for testing it).
  bool use_analytic = true;

  bool IsValid(std::string* error) const;
};

enum class LegIkStatus {
  kOk,           // q puts the foot on the target within max_error_m, inside the limits
  kOutOfReach,   // no joint angles reach the target (too far, or inside the hip)
  kJointLimits,  // reachable only with some joint outside its limits
};

const char* LegIkStatusName(LegIkStatus status);

struct LegIkResult {
  LegIkStatus status = LegIkStatus::kOutOfReach;
  // kOk: the solution. Otherwise the best effort (nearest branch ignoring limits for
  // kJointLimits, the seed or the last Newton iterate for kOutOfReach); do not command it.
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  double error_m = 0.0;  // |FK(q) - target|
  std::string message;   // empty for kOk; otherwise what failed, with numbers
};

// True if the leg's joint axes are x, y, y (up to sign) in joint frames aligned with the body,
// the structure SolveLegIk solves in closed form.
bool IsRollPitchPitchLeg(const LegModel& leg);

// Joint angles that put the foot centre of `leg` at p_b_f (in B). Throws
// std::invalid_argument if the options are invalid.
LegIkResult SolveLegIk(const LegModel& leg, const Eigen::Vector3d& p_b_f, const Eigen::Vector3d& q_seed,
                       const LegIkOptions& options = {});

}  // namespace freedog

#endif  // FREEDOG_KINEMATICS_LEG_IK_H_
