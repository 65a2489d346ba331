#ifndef FREEDOG_DATASETS_SIM_BODY_OSCILLATION_H_
#define FREEDOG_DATASETS_SIM_BODY_OSCILLATION_H_

#include <string>

#include <Eigen/Core>

#include "datasets/sim/body_motion.h"
#include "kinematics/robot_model.h"

namespace freedog {

// The robot stands on all four feet (centres fixed at the nominal stance) and moves its body
// along sinusoids, one per axis: x(t) = A_x sin(2 pi t / T_x) and likewise for y, z and the
// roll, pitch, yaw angles. The amplitudes fade in and out over `ramp_s` so that the motion
// starts and ends at rest. Presets use it for the thesis's calibration motions: the sway in
// front of a chessboard of the latency calibration (§5.2.3), a six-axis wiggle that excites
// the IMU and the camera extrinsic, and standing still.
struct BodyOscillationOptions {
  // Duration of the oscillation [s], ramps included; the settle time comes on top.
  double duration_s = 20.0;
  // Standing still before and after [s].
  double settle_s = 0.5;
  // Time over which the amplitudes rise from 0 and fall back to 0 [s].
  double ramp_s = 1.0;
  // Translation amplitudes x, y, z [m] and periods [s].
  Eigen::Vector3d amplitude_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d period_s = Eigen::Vector3d(2.0, 2.0, 2.0);
  // Rotation amplitudes roll, pitch, yaw [rad] and periods [s].
  Eigen::Vector3d amplitude_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_period_s = Eigen::Vector3d(2.0, 2.0, 2.0);
  // Depth of the foot centres below the body origin at rest [m].
  double foot_depth_m = RobotModel::kNominalFootDepth;
  // Horizontal offset of the body origin at rest from the centre of the stance [m]: zero
  // alone; before a trot (a prelude, motion_sequence.h) the trot's start, which puts the
  // centre of mass rather than the body origin over the stance.
  Eigen::Vector2d rest_offset_m = Eigen::Vector2d::Zero();

  bool IsValid(std::string* error) const;
};

class BodyOscillation : public BodyMotion {
 public:
  // Throws std::invalid_argument for invalid options.
  BodyOscillation(const RobotModel& robot, const BodyOscillationOptions& options);

  double duration_s() const override;
  Eigen::Vector3d initial_body_position() const override;
  MotionPlan PlanAt(double t_s) const override;

 private:
  BodyOscillationOptions options_;
  double body_height_ = 0.0;
  std::vector<Eigen::Vector3d> feet_w_;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_BODY_OSCILLATION_H_
