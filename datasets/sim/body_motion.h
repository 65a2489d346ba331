#ifndef FREEDOG_DATASETS_SIM_BODY_MOTION_H_
#define FREEDOG_DATASETS_SIM_BODY_MOTION_H_

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kinematics/robot_model.h"

namespace freedog {

// The planned state of the robot at one instant, in W: what a host program wants the body
// and the feet to do. Joint targets follow from it by leg IK (JointTargetsForPlan).
struct MotionPlan {
  Eigen::Vector3d p_w_b = Eigen::Vector3d::Zero();            // planned body position
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();  // planned body orientation
  std::vector<Eigen::Vector3d> p_w_f;                         // foot centres, legs() order
  int swing_leg = -1;  // leg in the air (the trot: the first of the swinging pair), -1 if none
  int step = -1;       // index of the current step, -1 before the first (or for no steps)
};

// A scripted, open-loop motion of the robot: the crawl gait, or a standing body motion.
class BodyMotion {
 public:
  virtual ~BodyMotion() = default;
  // Total duration [s].
  virtual double duration_s() const = 0;
  // Body position at t = 0, feet on the ground.
  virtual Eigen::Vector3d initial_body_position() const = 0;
  // The plan at time t (clamped to [0, duration]).
  virtual MotionPlan PlanAt(double t_s) const = 0;
  // Steps finished by time t (0 for motions without steps).
  virtual int StepsCompletedAt(double t_s) const { return 0; }
  // Steps the motion makes in total.
  virtual int steps_planned() const { return 0; }
  // Horizontal distance the body is planned to travel [m]: by default start to end.
  virtual double planned_distance_m() const {
    return (PlanAt(duration_s()).p_w_b - initial_body_position()).head<2>().norm();
  }
  // Steering input (the scalar of the thesis' line following, §3.3): from time t_s on, the
  // body turns at this rate [rad/s], positive to the left. Motions that cannot steer ignore
  // it; calls come in time order.
  virtual void SetTurnRate(double t_s, double turn_rate_rad_s) {}
  // Foothold feedback: the foot centres in W (legs() order) as the host measures them at
  // time t_s (mocap body pose and joint encoders). Motions that plan open loop ignore it;
  // calls come in time order.
  virtual void SetMeasuredFeet(double t_s, const std::vector<Eigen::Vector3d>& feet_w) {}
};

// Joint targets that put the planned feet where the plan says relative to the planned body:
// p_b_f = R_w_b^T (p_w_f - p_w_b), solved leg by leg with SolveLegIk seeded with q_seed (the
// previous targets). A foot the IK cannot reach keeps its seed angles (logged); `ik_failures`
// counts them when given.
Eigen::VectorXd JointTargetsForPlan(const RobotModel& robot, const MotionPlan& plan,
                                    const Eigen::VectorXd& q_seed, int* ik_failures = nullptr);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_BODY_MOTION_H_
