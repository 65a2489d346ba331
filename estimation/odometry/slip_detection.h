// Slip heuristics of §4.5: "watching for rapid foot accelerations or velocities when none
// are expected or sudden tilt that might indicate that a foot has given way".
//
// Needs a body pose from a source independent of the stance assumption (mocap, or the fused
// estimate): with odometry I-III alone a stance foot cannot move by construction.
//  * Contact slip: for a foot in stance at two consecutive ticks, the foot-centre
//    displacement in W minus the displacement rolling explains (dphi x r n, dphi the foot's
//    incremental rotation, §4.2) is the motion of the contact point over the ground; its
//    speed above max_contact_speed_mps flags slip.
//  * Tilt: the body's rotation rate about horizontal axes (roll/pitch, the part of omega
//    perpendicular to the ground normal) above max_tilt_rate_radps flags a sudden tilt.
// Both need min_consecutive_ticks in a row, so a single noisy sample does not flag.
#ifndef FREEDOG_ESTIMATION_ODOMETRY_SLIP_DETECTION_H_
#define FREEDOG_ESTIMATION_ODOMETRY_SLIP_DETECTION_H_

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "estimation/odometry/leg_odometry.h"
#include "kinematics/rigid_transform.h"
#include "kinematics/robot_model.h"

namespace freedog {

struct SlipDetectorOptions {
  // Contact-point speed over the ground (m/s). Rolling without slip gives 0; the crawl's
  // swing feet move at ~0.1 m/s. 0.03 m/s is ~0.3 mm per 100 Hz tick.
  double max_contact_speed_mps = 0.03;
  // Roll/pitch rate (rad/s). A crawl sways at < 0.3 rad/s; a foot giving way tips the body
  // at several rad/s.
  double max_tilt_rate_radps = 1.0;
  // Consecutive ticks above threshold before a flag is raised.
  int min_consecutive_ticks = 2;
  // Ground normal in W (unit on use).
  Eigen::Vector3d ground_normal_w = Eigen::Vector3d::UnitZ();

  bool IsValid(std::string* error) const;
};

struct SlipFlags {
  bool valid = false;  // false until two good ticks have been seen
  FootFlags slip{};
  bool tilt = false;
  std::array<double, kOdometryLegs> contact_speed_mps{};  // 0 for feet not in stance
  double tilt_rate_radps = 0.0;
};

class SlipDetector {
 public:
  // Throws std::invalid_argument for invalid options or a robot without 4 legs.
  SlipDetector(const RobotModel& robot, const SlipDetectorOptions& options = {});
  void Reset();
  // Bad input (non-finite pose or joints, wrong size, non-increasing time) is ignored and
  // returns the previous flags with valid = false.
  const SlipFlags& Update(int64_t t_ns, const Rigid3d& T_w_b, const Eigen::VectorXd& q,
                          const FootFlags& stance);
  const SlipFlags& flags() const { return flags_; }

 private:
  RobotModel robot_;
  SlipDetectorOptions options_;
  Eigen::Vector3d n_w_;
  bool has_previous_ = false;
  int64_t t_prev_ns_ = 0;
  Rigid3d T_w_b_prev_;
  std::array<Rigid3d, kOdometryLegs> T_w_f_prev_;
  FootFlags stance_prev_{};
  std::array<int, kOdometryLegs> slip_count_{};
  int tilt_count_ = 0;
  SlipFlags flags_;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_SLIP_DETECTION_H_
