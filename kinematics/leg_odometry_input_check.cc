#include "kinematics/leg_odometry_input_check.h"

#include <cmath>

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

}  // namespace freedog
