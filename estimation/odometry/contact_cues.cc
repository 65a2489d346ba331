#include "estimation/odometry/contact_cues.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "estimation/odometry/leg_odometry.h"

namespace freedog {

ContactEvidence TickContactEvidence(const RobotModel& robot, const ContactEstimate& current,
                                    const TickCueInput& in) {
  ContactEvidence evidence;
  if (in.q.allFinite() && in.q_prev.size() == in.q.size() && in.q_prev.allFinite() && in.dt > 0.0) {
    FootFlags reference;
    for (int k = 0; k < kOdometryLegs; ++k) reference[k] = current.contact[k];
    evidence = RelativeContactEvidence(robot, in.q_w_b_prev, in.q_prev, in.q_w_b, in.q, in.dt, reference);
  }
  const int64_t max_age_ns = static_cast<int64_t>(in.max_force_age_s * 1e9);
  if (in.force && std::llabs(in.t_ns - in.force->t_ns) <= max_age_ns) {
    // Leg order (RequireRobotOrder); NaN is a foot without a sensor or a missing reading.
    for (int k = 0; k < kOdometryLegs && k < in.force->force.size(); ++k) {
      if (std::isfinite(in.force->force[k])) evidence[k].force_n = in.force->force[k];
    }
  }
  return evidence;
}

Eigen::VectorXd RobotJoints(const RobotModel& robot, const JointSample& joints) {
  if (joints.q.size() == robot.num_joints()) return joints.q;
  return Eigen::VectorXd::Constant(robot.num_joints(), std::nan(""));
}

void RequireRobotOrder(const RobotModel& robot, const std::vector<std::string>& joint_names,
                       const std::vector<std::string>& foot_names) {
  if (joint_names != robot.joint_names()) {
    throw std::invalid_argument(
        "the measurements' joint columns are not robot " + robot.name() +
        "'s joint order (map the dataset with MapToRobotOrder, datasets/robot_order.h)");
  }
  if (!foot_names.empty() && foot_names != robot.foot_names()) {
    throw std::invalid_argument("the measurements' foot columns are not robot " + robot.name() +
                                "'s feet (map the dataset with MapToRobotOrder, datasets/robot_order.h)");
  }
}

}  // namespace freedog
