// Input validation shared by the odometry models (see leg_odometry.h for the policy).
#ifndef FREEDOG_ESTIMATION_ODOMETRY_LEG_ODOMETRY_INPUT_CHECK_H_
#define FREEDOG_ESTIMATION_ODOMETRY_LEG_ODOMETRY_INPUT_CHECK_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimation/odometry/leg_odometry.h"
#include "kinematics/rigid_transform.h"

namespace freedog {

// kOk or kBadJoints, with a message naming the first bad entry.
LegOdometryStatus CheckJoints(const Eigen::VectorXd& q, int num_joints, std::string* message);

// kOk, or kBadTimestamp when t_ns <= previous_t_ns.
LegOdometryStatus CheckTimestamp(int64_t t_ns, int64_t previous_t_ns, std::string* message);

// Records a rejected tick in `state` (status and reason); the pose is left as it was.
LegOdometryStatus RecordFailure(LegOdometryState* state, LegOdometryStatus status, std::string message);

// The common start of every model's Initialize: checks q, then resets `state` to the known
// pose T_w_b (normalised) at t_ns. Returns kOk, or kBadJoints recorded in `state` (which is
// otherwise left untouched).
LegOdometryStatus ResetToKnownPose(LegOdometryState* state, int64_t t_ns, const Rigid3d& T_w_b,
                                   const Eigen::VectorXd& q, int num_joints);

// The ground normal at Initialize (§4.2.1): `given_normal_w` (normalised) when use_given,
// else the plane fitted to the stance foot centres, pointing towards the body (q_w_b's z).
// Returns kOk, or kTooFewStanceFeet (fewer than 3) / kDegenerate recorded in `state`.
LegOdometryStatus InitialGroundNormal(bool use_given, const Eigen::Vector3d& given_normal_w,
                                      const std::vector<Eigen::Vector3d>& stance_centres_w,
                                      const Eigen::Quaterniond& q_w_b, LegOdometryState* state,
                                      Eigen::Vector3d* n_w);

// The common checks at the start of every model's Update: initialised, a stamp after the last
// tick, valid joint angles. Returns kOk, or the failure recorded in `state` (pose held).
LegOdometryStatus CheckUpdateInput(bool initialized, const LegOdometryInput& input, int num_joints,
                                   LegOdometryState* state);

// The common end of an accepted tick: the input's stance flags and stamp, the tick counters,
// and the tick's status and message.
LegOdometryStatus FinishTick(LegOdometryState* state, const LegOdometryInput& input, LegOdometryStatus status,
                             std::string message);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_LEG_ODOMETRY_INPUT_CHECK_H_
