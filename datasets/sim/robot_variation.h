// The robot as built, not as described: every simulated run gets a physically different
// LittleDog, drawn from the seed, while the estimators (and the simulated controller) keep
// the nominal URDF. Otherwise the simulation would commit the "inverse crime" of testing
// estimators on exactly the model they assume.
//
// What differs, and how (each a uniform draw; every spread below is multiplied by `scale`;
// the figures and their reasons are in docs/littledog.md, "How one LittleDog differs from
// another"):
//  * link lengths: each coordinate of each leg's joint origins (hip roll in the body, hip
//    pitch in the hip, knee in the upper leg) and of its knee -> foot-centre vector,
//    +-link_offset_m (machining and assembly tolerances);
//  * foot radii: +-foot_radius_m per foot (rubber wear);
//  * masses: each link's mass times 1 +- mass_fraction, its inertia tensor scaled alike (the
//    same shape, a different density);
//  * payload: the centres of mass of the links fixed to the body that carry mass (the camera
//    boom and the camera, docs/littledog.md) moved by one common offset, +-payload_offset_m
//    per body axis (the payload mounted elsewhere on its saddle). Only the masses move: the
//    camera's optical frame keeps the description's pose here: its mount error is drawn with
//    the camera (SimCameraOptions::mount_*, TrueCameraMount);
//  * encoder zero offsets: +-encoder_zero_offset_rad per joint, a constant added to what the
//    encoder reports (the calibration pose not quite met);
//  * gear backlash: per joint in [backlash_min_rad, backlash_max_rad] ("a few degrees",
//    §4.5), see VariedBacklash;
//  * ground friction: the run's mu is physics.friction times 1 +- friction_fraction (0.8 gives
//    [0.6, 1.0]), each foot's mu the run's times 1 +- foot_friction_fraction;
//  * start pose: the planned start position moved by +-initial_position_m along x and y,
//    turned by +-initial_yaw_rad about z (the robot put down by hand).
// Deterministic: the draws come from the random stream "robot_variation" of the seed, always
// all of them in the order listed (scale 0 included), so the other sensors' noise and each
// draw's value do not depend on the spreads.
#ifndef FREEDOG_DATASETS_SIM_ROBOT_VARIATION_H_
#define FREEDOG_DATASETS_SIM_ROBOT_VARIATION_H_

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "datasets/calibration.h"
#include "datasets/sim/mjcf_builder.h"
#include "kinematics/robot_model.h"

namespace freedog {

struct RobotVariationOptions {
  // Scale on every spread below (key physics.variation): 1 the spreads as stated, 0 exactly
  // the nominal robot (the description's numbers, physics.friction on every foot, the
  // encoders' own backlash draw and no zero offsets, the start pose as planned), 2 twice as
  // wide. In [0, 3].
  double scale = 1.0;
  // Each coordinate of each leg joint origin and knee -> foot vector: uniform +-0.5 mm.
  double link_offset_m = 0.0005;
  // Each foot radius: uniform +-0.3 mm (on 10.3 mm).
  double foot_radius_m = 0.0003;
  // Each link mass (and its inertia): uniform factor 1 +-0.05.
  double mass_fraction = 0.05;
  // The payload's centre of mass: one offset, uniform +-1 cm per body axis.
  double payload_offset_m = 0.01;
  // Each joint encoder's zero: uniform +-0.005 rad.
  double encoder_zero_offset_rad = 0.005;
  // Each joint's backlash: uniform in [0.02, 0.06] rad (1.1 to 3.4 degrees, the thesis's
  // "a few degrees") at scale 1, for the default encoders.backlash of 0.035 rad; the range
  // scales with encoders.backlash (so backlash=0 still means none). See VariedBacklash.
  double backlash_min_rad = 0.02;
  double backlash_max_rad = 0.06;
  // The run's ground friction: uniform factor 1 +-0.25 on physics.friction.
  double friction_fraction = 0.25;
  // Each foot's friction: uniform factor 1 +-0.1 on the run's.
  double foot_friction_fraction = 0.1;
  // The start position: uniform +-3 mm along x and along y.
  double initial_position_m = 0.003;
  // The start heading: uniform +-0.0175 rad (1 degree) about z.
  double initial_yaw_rad = 0.0175;

  bool IsValid(std::string* error) const;
};

// One drawn robot.
struct RobotVariation {
  double scale = 0.0;
  // The robot as built: the nominal one with the drawn numbers (its source names the seed).
  RobotModel robot;
  // The physics options with the drawn friction: `friction` the run's (the floor's),
  // `foot_friction` each foot's.
  MjcfOptions physics;
  // Per joint (robot.joint_names() order) [rad].
  Eigen::VectorXd encoder_zero_offset_rad;
  // Per joint, the width drawn in [backlash_min_rad, backlash_max_rad] [rad] (before the
  // scaling to encoders.backlash and the blend of VariedBacklash).
  Eigen::VectorXd backlash_draw_rad;
  // Added to the planned start position [m] (z = 0), and the start heading [rad].
  Eigen::Vector3d initial_offset_m = Eigen::Vector3d::Zero();
  double initial_yaw_rad = 0.0;

  // The per-joint backlash of the varied robot from the widths the encoder model drew
  // (JointEncoderModel: nominal_rad (1 +- backlash_spread)):
  //   b_j = max(0, (1 - s) encoder_j + s draw_j nominal_rad / 0.035),
  // s = scale. At s = 0 the encoder model's widths unchanged, at s = 1 uniform in
  // [backlash_min_rad, backlash_max_rad] (for nominal_rad = 0.035), between them a blend.
  Eigen::VectorXd VariedBacklash(const Eigen::VectorXd& encoder_backlash_rad, double nominal_rad) const;

  // Writes what was drawn into the true calibration's noise map, beside the sensor models'
  // draws: encoder_zero_offset_<joint> [rad], foot_friction_<foot>, ground_friction.
  void AddToTruth(Calibration* truth) const;
};

// Draws the robot of `seed` from `nominal` (whose numbers are the means) and the physics
// options (whose friction is the mean). Throws std::invalid_argument for invalid options
// and RobotModelError if a drawn foot radius is not positive.
RobotVariation DrawRobotVariation(const RobotModel& nominal, const MjcfOptions& physics,
                                  const RobotVariationOptions& options, uint64_t seed);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_ROBOT_VARIATION_H_
