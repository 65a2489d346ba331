#ifndef FREEDOG_DATASETS_SIM_MJCF_BUILDER_H_
#define FREEDOG_DATASETS_SIM_MJCF_BUILDER_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinematics/robot_model.h"

namespace freedog {

class Terrain;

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
  // Friction model: MuJoCo's elliptic cone with a high impratio (frictional/normal impedance
  // ratio), Newton's solver with a small tolerance and one noslip iteration, as MuJoCo's
  // "Preventing slip" advice orders the remedies (docs/littledog.md, "MuJoCo contact facts").
  // Chosen by the contact tests of tests/sim/contact_physics_test.cc (a foot sphere under a
  // quarter of the robot's weight, MuJoCo 2.2.2, 1 ms):
  //   cone / impratio / noslip     push at 50 % of muN, 10 s   roll against a 1 kN/m spring
  //   pyramidal / 1 / 0            17 mm                        centre moves 0.36 r theta
  //   elliptic / 10 / 0            1.0 mm                       0.94 r theta
  //   elliptic / 100 / 0           0.10 mm                      0.993 r theta
  //   elliptic / 100 / 1           0.000 mm                     0.999 r theta
  // With the pyramid a loaded foot creeps inside its friction limit and a pitching foot skids
  // instead of rolling; with elliptic / 100 it holds and rolls as a rubber foot does.
  // impratio: 1 is MuJoCo's default; > 1 is meant for elliptic cones only.
  double impratio = 100.0;
  // Elliptic friction cone (true) or MuJoCo's default pyramid (false).
  bool elliptic_cone = true;
  // Constraint solver: "Newton" (MuJoCo's default, exact for small problems), "CG" or "PGS".
  std::string solver = "Newton";
  // Solver tolerance: MuJoCo's default is 1e-8; a smaller one leaves less residual creep.
  double solver_tolerance = 1e-10;
  // Solver iterations (MuJoCo's default 100).
  int solver_iterations = 100;
  // Noslip post-processing iterations (MuJoCo's default 0): removes the remaining creep of
  // a sticking contact (0.10 mm in 10 s above) at about 10 % more physics time.
  int noslip_iterations = 1;
  // Integrator: "Euler" (semi-implicit, with joint damping implicit; MuJoCo's default) or
  // "implicit" (also the actuators' velocity terms), "RK4".
  std::string integrator = "Euler";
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
// `terrain` (optional, not owned) adds its slippery mats or height field (terrain.h); the
// height field's samples are filled in after compilation (MujocoRobot does).
std::string BuildMjcf(const RobotModel& robot, const MjcfOptions& options = {},
                      const Terrain* terrain = nullptr);

// The <option .../> element of options (timestep, gravity, integrator, cone, impratio,
// solver, tolerance, iterations, noslip), shared by BuildMjcf and the contact tests.
std::string MjcfOptionElement(const MjcfOptions& options);
// The contact attributes of a foot or ground geom of friction `friction` under options
// (condim, friction, solref), shared by BuildMjcf and the contact tests.
std::string MjcfContactAttributes(const MjcfOptions& options, double friction);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_MJCF_BUILDER_H_
