#ifndef FREEDOG_DATASETS_SIM_JOINT_ENCODER_MODEL_H_
#define FREEDOG_DATASETS_SIM_JOINT_ENCODER_MODEL_H_

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "datasets/random_stream.h"

namespace freedog {

// Joint encoders as on LittleDog: optical, on the motor side of the gearing (docs/littledog.md,
// "Control and sensing"; thesis §4.1.2 2b). Three error sources, applied in this order:
//
//  1. Backlash. The gear play is a deadband of width b_j between motor and link. Which
//     flank the teeth rest on depends on the direction of the load (thesis §4.5: "variable
//     angle offsets depending on the estimated direction and magnitude of force on the
//     leg"), so the motor-side angle is q_link + s_j b_j / 2 with s_j = +1 once the actuator
//     torque exceeds +tau_switch, -1 once it falls below -tau_switch, and unchanged in
//     between (hysteresis). The encoder cannot see this offset.
//  2. Missed counts. Rare untracked jumps of a few counts (thesis §4.1.2 2a: missed pulses or
//     mechanical slip, "mostly after falls"); they persist until recalibration.
//  3. Quantisation to the encoder resolution seen at the joint.
//
// The true per-joint backlash widths and the running offsets are exposed for truth/.
struct JointEncoderOptions {
  // Nominal total backlash b (deadband width) per joint [rad]. The thesis reports gear
  // backlash "of up to several degrees"; 0.035 rad is 2 degrees. 0 disables backlash.
  double backlash_rad = 0.035;
  // Per-joint variation: each joint's width is drawn uniformly in b (1 +- spread), since
  // backlash "differs between feet" (§4.5). 0 makes every joint exactly b.
  double backlash_spread = 0.3;
  // Actuator torque [N m] the load must exceed to push the gears onto the other flank.
  // Keeps the offset from chattering while a joint is nearly unloaded.
  double backlash_switch_torque_nm = 0.02;
  // Encoder resolution at the joint [rad]: a motor-side quadrature encoder seen through the
  // gearbox resolves far below a milliradian. 0 disables quantisation.
  double resolution_rad = 1e-4;
  // Rate of missed-count events per joint [1/s]. Off by default: on the real robot they
  // are rare and mostly follow falls, which the nominal scenarios do not contain.
  double missed_count_rate_hz = 0.0;
  // Largest jump of one event, in encoder counts (each event draws 1..max, random sign).
  int missed_count_max = 20;
  // The actuator torque as the joint controller knows it (motor current times the torque
  // constant), written as joints.csv tau_ columns: the true actuator torque plus white noise
  // of this sigma [N m]. Its sign is what tells an estimator which gear flank carries the load.
  bool report_torque = true;
  double torque_sigma_nm = 0.02;

  bool IsValid(std::string* error) const;
};

class JointEncoderModel {
 public:
  // num_joints encoders; the per-joint backlash widths are drawn here from the seed.
  JointEncoderModel(const JointEncoderOptions& options, int num_joints, uint64_t seed);

  // One reading. q_link: true link-side joint angles [rad]; tau: actuator torques [N m];
  // dt_s: time since the previous call (drives the missed-count process).
  Eigen::VectorXd Measure(const Eigen::VectorXd& q_link, const Eigen::VectorXd& tau, double dt_s);

  // The reported actuator torques for the true ones (report_torque), from a noise stream of
  // their own so that the angle readings do not change with this option.
  Eigen::VectorXd MeasureTorque(const Eigen::VectorXd& tau);

  // The physical robot's joints (datasets/sim/robot_variation.h): per-joint backlash widths
  // replacing those drawn from the options, and encoder zero offsets, a constant added to
  // every reading after quantisation (the software's zero, not a count, is off). Both one
  // per joint. Call before the first Measure.
  void SetJointErrors(const Eigen::VectorXd& backlash_rad, const Eigen::VectorXd& zero_offset_rad);

  // True per-joint backlash widths b_j [rad].
  const Eigen::VectorXd& backlash_rad() const { return backlash_rad_; }
  // True per-joint zero offsets [rad] (0 unless SetJointErrors set them).
  const Eigen::VectorXd& zero_offset_rad() const { return zero_offset_rad_; }
  // Current backlash offset s_j b_j / 2 of each joint [rad] (reading minus link angle,
  // before missed counts and quantisation).
  Eigen::VectorXd backlash_offset_rad() const;
  // Accumulated missed-count offsets [rad].
  const Eigen::VectorXd& missed_offset_rad() const { return missed_offset_rad_; }

 private:
  JointEncoderOptions options_;
  RandomStream rng_;
  RandomStream torque_rng_;
  Eigen::VectorXd backlash_rad_;
  Eigen::VectorXd side_;  // s_j in {-1, 0, +1}; 0 until the first load is seen
  Eigen::VectorXd missed_offset_rad_;
  Eigen::VectorXd zero_offset_rad_;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_JOINT_ENCODER_MODEL_H_
