// The contact evidence of one joint tick, shared by every estimator that runs the contact
// detector on a dataset stream: kinematic cues (foot height and speed relative to the feet
// believed in stance, pose-independent but for the body's tilt) and, when a fresh sample is
// at hand, the foot-force reading.
#ifndef FREEDOG_ESTIMATION_ODOMETRY_CONTACT_CUES_H_
#define FREEDOG_ESTIMATION_ODOMETRY_CONTACT_CUES_H_

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datasets/measurements.h"
#include "estimation/odometry/contact_detection.h"
#include "kinematics/robot_model.h"

namespace freedog {

struct TickCueInput {
  int64_t t_ns = 0;
  double dt = 0.0;                 // since the previous tick [s]
  Eigen::VectorXd q_prev, q;       // joint angles at the previous and this tick (robot order)
  Eigen::Quaterniond q_w_b_prev = Eigen::Quaterniond::Identity();  // orientation used for the cues
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  const FootForceSample* force = nullptr;  // latest foot-force sample, if any
  double max_force_age_s = 0.02;           // older samples are not used
  const std::vector<int>* foot_column = nullptr;  // robot leg -> force column (-1 none)
};

// Kinematic cues need finite joints and dt > 0; otherwise only the force is filled in.
ContactEvidence TickContactEvidence(const RobotModel& robot, const ContactEstimate& current,
                                    const TickCueInput& input);

// Robot leg k -> column of `names` holding its foot's force, -1 when the dataset has none.
std::vector<int> FootColumns(const RobotModel& robot, const std::vector<std::string>& names);

// Robot joint i -> column of `names`; throws std::invalid_argument naming a missing joint.
std::vector<int> JointColumns(const RobotModel& robot, const std::vector<std::string>& names);

// The robot-ordered joint angles / torques of a sample (NaN where the column is missing).
Eigen::VectorXd RobotJoints(const JointSample& joints, const std::vector<int>& joint_column);
Eigen::VectorXd RobotTorques(const JointSample& joints, const std::vector<int>& joint_column);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_CONTACT_CUES_H_
