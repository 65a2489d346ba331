// The contact evidence of one joint tick, shared by every estimator that runs the contact
// detector on a dataset stream: kinematic cues (foot height and speed relative to the feet
// believed in stance, pose-independent but for the body's tilt) and, when a fresh sample is
// at hand, the foot-force reading.
#ifndef FREEDOG_ESTIMATION_ODOMETRY_CONTACT_CUES_H_
#define FREEDOG_ESTIMATION_ODOMETRY_CONTACT_CUES_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datasets/measurements.h"
#include "estimation/odometry/contact_detection.h"
#include "kinematics/robot_model.h"

namespace freedog {

struct TickCueInput {
  int64_t t_ns = 0;
  double dt = 0.0;            // since the previous tick [s]
  Eigen::VectorXd q_prev, q;  // joint angles at the previous and this tick (robot order)
  Eigen::Quaterniond q_w_b_prev = Eigen::Quaterniond::Identity();  // orientation used for the cues
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  const FootForceSample* force = nullptr;  // latest foot-force sample (leg order), if any
  double max_force_age_s = 0.02;           // older samples are not used
};

// Kinematic cues need finite joints and dt > 0; otherwise only the force is filled in.
ContactEvidence TickContactEvidence(const RobotModel& robot, const ContactEstimate& current,
                                    const TickCueInput& input);

// Throws std::invalid_argument unless the measurements' joint columns are the robot's
// joint order and the foot columns its feet (or none): what every estimator's Initialize
// requires of EstimatorSetup (datasets/robot_order.h maps a dataset once).
void RequireRobotOrder(const RobotModel& robot, const std::vector<std::string>& joint_names,
                       const std::vector<std::string>& foot_names);

// The joint angles of a sample in robot order; all NaN (an unusable reading, rejected as a
// NaN reading is) when the sample is not as wide as the robot has joints.
Eigen::VectorXd RobotJoints(const RobotModel& robot, const JointSample& joints);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_CONTACT_CUES_H_
