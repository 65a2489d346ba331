// Forward kinematics and Jacobians of one leg and of the whole robot, in the body frame B.
//
// Templated on the scalar so that residuals differentiate through them with ceres::Jet
// (the leg-kinematics factors of §4.1-4.3 depend on the joint angles, and the encoder
// offsets may be estimated). The analytic Jacobian is the standard geometric one: for a
// revolute joint with unit axis a_i (in B) through the point o_i (in B),
//   d p_b_f / d q_i = a_i x (p_b_f - o_i).
#ifndef FREEDOG_KINEMATICS_LEG_KINEMATICS_H_
#define FREEDOG_KINEMATICS_LEG_KINEMATICS_H_

#include <array>
#include <vector>

#include <Eigen/Core>

#include "kinematics/rigid_transform.h"
#include "kinematics/robot_model.h"
#include "kinematics/rotation.h"

namespace freedog {

// Frames of a leg at joint angles q, all in B: the joint frames after rotation (= the child
// link frames: hip, upper leg, lower leg) and the foot centre frame.
template <typename T>
struct LegFrames {
  std::array<Rigid3<T>, 3> T_b_link;  // child link of hx, hy, k
  std::array<Vector3<T>, 3> axis_b;   // joint axes in B
  Rigid3<T> T_b_f;                    // foot centre
};

// Rotation of a revolute joint by angle q about a unit axis, as a quaternion.
template <typename T>
Eigen::Quaternion<T> JointRotation(const Eigen::Vector3d& axis, const T& q) {
  using std::cos;
  using std::sin;
  const T half = q * T(0.5);
  const T s = sin(half);
  return Eigen::Quaternion<T>(cos(half), s * T(axis(0)), s * T(axis(1)), s * T(axis(2)));
}

template <typename T>
LegFrames<T> ComputeLegFrames(const LegModel& leg, const Eigen::Matrix<T, 3, 1>& q) {
  LegFrames<T> frames;
  Rigid3<T> T_b_parent = Rigid3<T>::Identity();
  for (int i = 0; i < 3; ++i) {
    const JointModel& joint = leg.joints[i];
    const Rigid3<T> T_b_joint = T_b_parent * joint.T_parent_joint.template cast<T>();
    frames.axis_b[i] = T_b_joint.q * joint.axis.template cast<T>();
    T_b_parent = T_b_joint * Rigid3<T>(JointRotation<T>(joint.axis, q(i)), Vector3<T>::Zero());
    frames.T_b_link[i] = T_b_parent;
  }
  frames.T_b_f = T_b_parent * leg.T_lower_foot.template cast<T>();
  return frames;
}

// T_b_f: pose of the foot centre frame in the body frame.
template <typename T>
Rigid3<T> FootPose(const LegModel& leg, const Eigen::Matrix<T, 3, 1>& q) {
  return ComputeLegFrames<T>(leg, q).T_b_f;
}

// p_b_f: foot sphere centre in the body frame.
template <typename T>
Vector3<T> FootPosition(const LegModel& leg, const Eigen::Matrix<T, 3, 1>& q) {
  return ComputeLegFrames<T>(leg, q).T_b_f.t;
}

// J = d p_b_f / d q (3x3), analytic from the joint axes.
template <typename T>
Matrix3<T> FootJacobian(const LegModel& leg, const Eigen::Matrix<T, 3, 1>& q) {
  const LegFrames<T> frames = ComputeLegFrames<T>(leg, q);
  Matrix3<T> J;
  for (int i = 0; i < 3; ++i) {
    // The joint origin is the child link origin (rotation about the axis keeps it fixed).
    J.col(i) = frames.axis_b[i].cross(Vector3<T>(frames.T_b_f.t - frames.T_b_link[i].t));
  }
  return J;
}

// The three joint angles of leg `leg_index` taken from the robot's joint vector.
template <typename T>
Eigen::Matrix<T, 3, 1> LegJoints(const RobotModel& robot, int leg_index,
                                 const Eigen::Matrix<T, Eigen::Dynamic, 1>& q_robot) {
  return q_robot.template segment<3>(robot.leg(leg_index).first_joint_index);
}

// Foot centres of all legs in B (legs() order) for the robot's joint vector
// (num_joints() entries, joint_names() order).
template <typename T>
std::vector<Vector3<T>> FootPositions(const RobotModel& robot,
                                      const Eigen::Matrix<T, Eigen::Dynamic, 1>& q_robot) {
  std::vector<Vector3<T>> feet;
  feet.reserve(robot.num_legs());
  for (int l = 0; l < robot.num_legs(); ++l) {
    feet.push_back(FootPosition<T>(robot.leg(l), LegJoints<T>(robot, l, q_robot)));
  }
  return feet;
}

// Foot Jacobians of all legs (each 3x3, d p_b_f / d q_leg), legs() order.
template <typename T>
std::vector<Matrix3<T>> FootJacobians(const RobotModel& robot,
                                      const Eigen::Matrix<T, Eigen::Dynamic, 1>& q_robot) {
  std::vector<Matrix3<T>> jacobians;
  jacobians.reserve(robot.num_legs());
  for (int l = 0; l < robot.num_legs(); ++l) {
    jacobians.push_back(FootJacobian<T>(robot.leg(l), LegJoints<T>(robot, l, q_robot)));
  }
  return jacobians;
}

// Robot-level Jacobian: 3 num_legs x num_joints, block diagonal (each foot depends on its
// own leg's joints only). Double only; for the dense form used by the §4.3 chains.
Eigen::MatrixXd RobotFootJacobian(const RobotModel& robot, const Eigen::VectorXd& q_robot);

}  // namespace freedog

#endif  // FREEDOG_KINEMATICS_LEG_KINEMATICS_H_
