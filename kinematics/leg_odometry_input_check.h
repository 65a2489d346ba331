// Input validation shared by the odometry models (see leg_odometry.h for the policy).
#ifndef FREEDOG_KINEMATICS_LEG_ODOMETRY_INPUT_CHECK_H_
#define FREEDOG_KINEMATICS_LEG_ODOMETRY_INPUT_CHECK_H_

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "kinematics/leg_odometry.h"

namespace freedog {

// kOk or kBadJoints, with a message naming the first bad entry.
LegOdometryStatus CheckJoints(const Eigen::VectorXd& q, int num_joints, std::string* message);

// kOk, or kBadTimestamp when t_ns <= previous_t_ns.
LegOdometryStatus CheckTimestamp(int64_t t_ns, int64_t previous_t_ns, std::string* message);

}  // namespace freedog

#endif  // FREEDOG_KINEMATICS_LEG_ODOMETRY_INPUT_CHECK_H_
