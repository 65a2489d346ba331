// Which gear flank each joint rests on, and how wide each joint's backlash really is,
// tracked from the motor-side readings and the actuator torques (thesis §4.1.2 2b, §4.5).
//
// A loaded gear rests on the flank its torque pushes and stays there until the load
// reverses: the deadband is a hysteresis. Deciding the flank from each tick's torque alone
// (CompensateBacklash) leaves every joint whose torque sits near zero uncompensated, and on
// the trot that is the hip-roll joints most of the time: their readings are off by b/2, and
// the gear usually switches just after a touchdown, so the reading steps by the whole width
// inside a foothold's observations (3-8 mm at the foot on trot_straight seed 0, every stance
// the same way, a steady lateral drift of the fused estimate of 0.8 cm/s).
//
// The tracker sets a joint's flank from a confident torque (|tau| above
// confident_torque_nm) or from the switch itself: a one-tick step of the reading of about
// the width, beyond the joint's motion, toward the flank the gear is not on, which the torque
// does not forbid. It holds the flank in between. The size of a switch step made while the
// joint's leg is in stance (the link held by the ground) is the joint's own width b_j, and
// it counts once the reading moves on at its earlier rate at the next tick (a switch, not a
// change of motion; without that check repeating gait accelerations gave widths up to 41 mrad
// off). The median of at least min_width_samples such steps replaces the nominal width for
// that joint: the simulated robots' widths spread over 0.02-0.06 rad around the nominal
// 0.035.
#ifndef FREEDOG_ESTIMATION_ODOMETRY_BACKLASH_FLANK_TRACKER_H_
#define FREEDOG_ESTIMATION_ODOMETRY_BACKLASH_FLANK_TRACKER_H_

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "estimation/odometry/backlash_compensation.h"

namespace freedog {

struct BacklashFlankTrackerOptions {
  // Nominal width b, its joint-to-joint spread and the encoder quantisation
  // (torque_sigma_nm is not used: the flank is held, not weighed).
  BacklashModel gears;
  // Torque whose sign is trusted outright [N m] (3 sigma of the simulator's 0.02 N m noise).
  double confident_torque_nm = 0.06;
  // Learn each joint's width from its switch steps in stance.
  bool learn_widths = true;
  int min_width_samples = 3;
  // 1 sigma of a learned width [rad] (trot_straight seeds 0-9: median error 0.31 mrad,
  // largest 1.85).
  double learned_width_sigma_rad = 0.002;
};

class BacklashFlankTracker {
 public:
  BacklashFlankTracker() = default;
  BacklashFlankTracker(int joints, const BacklashFlankTrackerOptions& options);
  // One tick: motor-side readings (NaN: unknown), actuator torques (same order; empty or NaN
  // entries: unknown) and whether each joint's leg is in stance.
  void Update(const Eigen::VectorXd& q_motor, const Eigen::VectorXd& tau, const std::vector<bool>& in_stance);
  // Link-side angles of the readings of joints [first, first + 3) and their variances
  // [rad^2]: the held flank's half width taken out; a joint whose flank is not known yet
  // keeps its reading with the whole deadband as variance.
  void Compensate(const Eigen::Vector3d& q_motor, int first, Eigen::Vector3d* q_link,
                  Eigen::Vector3d* variance) const;

  // +1 / -1: the flank held; 0: not known yet.
  double flank(int joint) const { return flank_[joint]; }
  // The width used for a joint: learned once it has min_width_samples, else the nominal.
  double width(int joint) const;
  bool width_learned(int joint) const;
  size_t switches() const { return switches_; }

 private:
  BacklashFlankTrackerOptions options_;
  Eigen::VectorXd flank_;
  Eigen::VectorXd q_prev_;
  Eigen::VectorXd step_prev_;  // each joint's last motion step (a switch is not motion)
  Eigen::VectorXd candidate_;  // switch size awaiting the next tick's confirmation (0: none)
  Eigen::VectorXd motion_;     // the motion step before that switch
  std::vector<std::vector<double>> widths_;
  size_t switches_ = 0;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_BACKLASH_FLANK_TRACKER_H_
