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
  if (in.force && in.foot_column && std::llabs(in.t_ns - in.force->t_ns) <= max_age_ns) {
    for (int k = 0; k < kOdometryLegs && k < static_cast<int>(in.foot_column->size()); ++k) {
      const int c = (*in.foot_column)[k];
      if (c >= 0 && c < in.force->force.size() && std::isfinite(in.force->force[c])) {
        evidence[k].force_n = in.force->force[c];
      }
    }
  }
  return evidence;
}

std::vector<int> FootColumns(const RobotModel& robot, const std::vector<std::string>& names) {
  std::vector<int> column(kOdometryLegs, -1);
  for (int k = 0; k < kOdometryLegs && k < robot.num_legs(); ++k) {
    for (size_t c = 0; c < names.size(); ++c) {
      if (names[c] == robot.leg(k).name) column[k] = static_cast<int>(c);
    }
  }
  return column;
}

std::vector<int> JointColumns(const RobotModel& robot, const std::vector<std::string>& names) {
  const std::vector<std::string>& joints = robot.joint_names();
  std::vector<int> column(joints.size(), -1);
  for (size_t i = 0; i < joints.size(); ++i) {
    for (size_t c = 0; c < names.size(); ++c) {
      if (names[c] == joints[i]) column[i] = static_cast<int>(c);
    }
    if (column[i] < 0) {
      throw std::invalid_argument("dataset has no joint '" + joints[i] + "' of robot " + robot.name());
    }
  }
  return column;
}

namespace {

Eigen::VectorXd ToRobotOrder(const Eigen::VectorXd& values, const std::vector<int>& joint_column) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(joint_column.size()));
  for (Eigen::Index i = 0; i < out.size(); ++i) {
    const int c = joint_column[i];
    out[i] = c >= 0 && c < values.size() ? values[c] : std::nan("");
  }
  return out;
}

}  // namespace

Eigen::VectorXd RobotJoints(const JointSample& joints, const std::vector<int>& joint_column) {
  return ToRobotOrder(joints.q, joint_column);
}

Eigen::VectorXd RobotTorques(const JointSample& joints, const std::vector<int>& joint_column) {
  return ToRobotOrder(joints.tau, joint_column);
}

}  // namespace freedog
