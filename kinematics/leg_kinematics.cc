#include "kinematics/leg_kinematics.h"

namespace freedog {

Eigen::MatrixXd RobotFootJacobian(const RobotModel& robot, const Eigen::VectorXd& q_robot) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3 * robot.num_legs(), robot.num_joints());
  for (int l = 0; l < robot.num_legs(); ++l) {
    const LegModel& leg = robot.leg(l);
    const Eigen::Vector3d q = q_robot.segment<3>(leg.first_joint_index);
    J.block<3, 3>(3 * l, leg.first_joint_index) = FootJacobian<double>(leg, q);
  }
  return J;
}

}  // namespace freedog
