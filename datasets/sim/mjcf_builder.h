#ifndef FREEDOG_DATASETS_SIM_MJCF_BUILDER_H_
#define FREEDOG_DATASETS_SIM_MJCF_BUILDER_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinematics/robot_model.h"

namespace freedog {

// Physics parameters of the generated MuJoCo model. Everything geometric and inertial comes
// from the RobotModel (and so from the URDF) instead: the simulator and the kinematics the
// estimators use cannot disagree.
struct MjcfOptions {
  // Physics timestep [s]. 1 ms: the onboard joint PD loops run at 1 kHz (docs/littledog.md,
  // "Control and sensing"), and the PD below is applied every physics step.
  double timestep_s = 0.001;
  // Sliding friction coefficient of the feet on the ground. 0.8 walked the crawl with a few
  // mm of slip per step; 0.3 slips more (docs/littledog.md, "MuJoCo 2.2.2 facts").
  double friction = 0.8;
  // Sliding friction of each foot, in the robot's foot order; empty: `friction` on every
  // foot. The feet have geom priority 1 (the floor 0), so a foot's value, not MuJoCo's
  // default of the larger of the two geoms', decides its contact; higher priorities are left
  // for ground patches that should decide instead. The floor keeps `friction`.
  std::vector<double> foot_friction;
  // Collision radius of the foot spheres [m]; 0 takes the robot description's (1.03 cm).
  // A small value (1 mm) makes near-point feet for the ablation of §4.5: the estimators still
  // use the robot model's radius, so it also measures what a wrong foot model costs.
  double foot_radius_m = 0.0;
  // Position-servo stiffness of every joint [N m/rad], about that of the robot's joint PD.
  double kp = 20.0;
  // Joint damping [N m s/rad], the D term of the joint PD. With the leg inertias of the URDF
  // (about 1e-4 kg m^2 about the hip including armature) 0.3 damps the servo well; MuJoCo
  // integrates joint damping implicitly, so this is stable at 1 ms.
  double damping = 0.3;
  // Rotor inertia reflected through the gearbox [kg m^2] added to every joint. Not in the
  // sources; a small geared motor has a few 1e-5, and it keeps the light lower legs from
  // ringing at 1 ms steps.
  double armature = 5e-5;
  // Actuator torque limit [N m] (the URDF's effort figure).
  double torque_limit_nm = 5.0;
  // Contact stiffness as MuJoCo's solref time constant [s]: 5 ms (>= 2 timesteps, as MuJoCo
  // requires) keeps the foot penetration under a millimetre at stance loads.
  double contact_time_constant_s = 0.005;
  // MuJoCo's impratio: ratio of frictional to normal contact impedance. MuJoCo's soft
  // contacts let a loaded foot creep by a few mm/s; raising this stiffens friction and
  // roughly halves that creep (10 -> about half the slip). 1 is MuJoCo's default.
  double impratio = 1.0;
  // MuJoCo's friction cone: pyramidal (MuJoCo's default) or elliptic. With the pyramid and
  // impratio 1 a loaded foot creeps inside its friction limit, and more so at higher friction
  // (a pyramid's softness grows with mu); elliptic cones with impratio 10-100 (as MuJoCo
  // Menagerie's quadrupeds use) hold the feet, but the crawl then drifts sideways (0.16 m
  // at 10, 0.2 m at 100 over 40 steps) until its gait is re-tuned. Kept at MuJoCo's default.
  bool elliptic_cone = false;
  // Half-extents of the body's collision box [m] (the URDF's 0.24 x 0.08 x 0.05 m box). It
  // exists only so that a fall shows up as a body-ground contact.
  Eigen::Vector3d body_box_half_size = Eigen::Vector3d(0.12, 0.04, 0.025);

  bool IsValid(std::string* error) const;
};

// The MJCF text of `robot` standing on a ground plane: a free-floating body, one hinge and
// one position actuator per revolute joint (named as the joints), a sphere geom named after
// each foot link at its foot centre, welded child bodies for the links fixed to the body
// (camera boom and camera: the payload the gait carries), a site "imu" with gyro and
// accelerometer sensors "imu_gyro" / "imu_accel". The robot starts at the origin with all
// joints at 0 (the caller sets the initial state). Throws std::invalid_argument for invalid
// options and RobotModelError if a link's mass cannot be placed on the tree (so that no
// mass is dropped silently).
std::string BuildMjcf(const RobotModel& robot, const MjcfOptions& options = {});

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_MJCF_BUILDER_H_
