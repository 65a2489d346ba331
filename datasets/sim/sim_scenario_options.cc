#include "datasets/sim/sim_scenario_options.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>

namespace freedog {
namespace {

std::string Format(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.10g", v);
  return buffer;
}

// "key=value" of every field, doubles with 10 significant digits: the line dataset.yaml's
// notes carry (kept as it was so that datasets stay byte-identical).
class DescribeVisitor {
 public:
  explicit DescribeVisitor(std::ostringstream* out) : out_(*out) {}
  template <typename T, typename... Hook>
  void Field(const char* key, T& value, const char* /*help*/, Hook&&...) {
    out_ << " " << key << "=" << Text(value);
  }

 private:
  static std::string Text(double v) { return Format(v); }
  static std::string Text(int v) { return std::to_string(v); }
  static std::string Text(bool v) { return v ? "true" : "false"; }
  static std::string Text(const std::string& v) { return v; }
  std::ostringstream& out_;
};

// True if rate divides the physics rate 1 / timestep into a whole number of steps.
bool DividesPhysicsRate(double rate_hz, double timestep_s) {
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) return false;
  const double steps = 1.0 / (rate_hz * timestep_s);
  return steps >= 1.0 - 1e-9 && std::abs(steps - std::round(steps)) < 1e-9;
}

}  // namespace

// The keys of --set and freedog-sim --list, in the order they are listed and described.
template <typename Visitor>
void SimScenarioOptions::VisitFields(Visitor& v) {
  // Short aliases for the figures most often varied.
  v.Field("friction", physics.friction, "foot-ground friction coefficient");
  v.Field("steps", gait.steps, "number of single-foot crawl steps");
  v.Field("step_length", gait.step_length_m, "forward step of each foot [m]");
  v.Field("step_height", gait.step_height_m, "foot lift [m]");
  v.Field("step_duration", gait.step_duration_s, "duration of one step [s]");
  v.Field("backlash", encoders.backlash_rad, "total gear backlash per joint [rad]");
  // Physics.
  v.Field("physics.kp", physics.kp, "joint servo stiffness [N m/rad]");
  v.Field("physics.foot_radius", physics.foot_radius_m, "foot sphere radius [m], 0: the robot description's");
  v.Field("physics.damping", physics.damping, "joint damping [N m s/rad]");
  v.Field("physics.armature", physics.armature, "reflected rotor inertia [kg m^2]");
  v.Field("physics.torque_limit", physics.torque_limit_nm, "actuator torque limit [N m]");
  v.Field("physics.impratio", physics.impratio, "frictional/normal contact impedance ratio");
  v.Field("physics.elliptic_cone", physics.elliptic_cone, "elliptic friction cone (false: MuJoCo's pyramid)");
  v.Field("physics.solver", physics.solver, "MuJoCo constraint solver: Newton, CG or PGS");
  v.Field("physics.solver_tolerance", physics.solver_tolerance, "constraint solver tolerance");
  v.Field("physics.solver_iterations", physics.solver_iterations, "constraint solver iterations");
  v.Field("physics.noslip_iterations", physics.noslip_iterations, "noslip post-processing iterations");
  v.Field("physics.integrator", physics.integrator, "MuJoCo integrator: Euler, implicit or RK4");
  v.Field("physics.contact_time_constant", physics.contact_time_constant_s,
          "contact solref time constant [s]");
  // The robot as built (robot_variation.h): uniform draws of +- each spread times the scale.
  v.Field("physics.variation", variation.scale,
          "scale on every robot-variation spread below (0: the nominal robot, 1: as stated)");
  v.Field("variation.link_offset", variation.link_offset_m,
          "leg joint origins, knee-foot vectors, per coordinate [m]");
  v.Field("variation.foot_radius", variation.foot_radius_m, "foot radius, per foot [m]");
  v.Field("variation.mass", variation.mass_fraction, "link mass and inertia, per link (fraction)");
  v.Field("variation.payload_offset", variation.payload_offset_m,
          "camera boom and camera centre of mass, per axis [m]");
  v.Field("variation.encoder_zero_offset", variation.encoder_zero_offset_rad,
          "encoder zero, per joint [rad]");
  v.Field("variation.backlash_min", variation.backlash_min_rad,
          "smallest per-joint backlash at scale 1 (for backlash 0.035) [rad]");
  v.Field("variation.backlash_max", variation.backlash_max_rad,
          "largest per-joint backlash at scale 1 (for backlash 0.035) [rad]");
  v.Field("variation.friction", variation.friction_fraction,
          "the run's ground friction (fraction of friction)");
  v.Field("variation.foot_friction", variation.foot_friction_fraction,
          "each foot's friction (fraction of the run's)");
  v.Field("variation.initial_position", variation.initial_position_m, "start position, x and y [m]");
  v.Field("variation.initial_yaw", variation.initial_yaw_rad, "start heading [rad]");
  // Terrain.
  v.Field("terrain", terrain.kind, "ground: flat, slippery (low-friction mats) or rough (height field)");
  v.Field("terrain.slippery_friction", terrain.slippery_friction, "friction of the slippery mats");
  v.Field("terrain.slippery_min_length", terrain.slippery_min_length_m, "shortest mat along the walk [m]");
  v.Field("terrain.slippery_max_length", terrain.slippery_max_length_m, "longest mat along the walk [m]");
  v.Field("terrain.slippery_min_gap", terrain.slippery_min_gap_m, "shortest grippy stretch between mats [m]");
  v.Field("terrain.slippery_max_gap", terrain.slippery_max_gap_m, "longest grippy stretch between mats [m]");
  v.Field("terrain.rough_amplitude", terrain.rough_amplitude_m, "height of the bumps, +- [m]");
  v.Field("terrain.rough_wavelength", terrain.rough_wavelength_m, "wavelength of the bumps [m]");
  v.Field("terrain.rough_cell", terrain.rough_cell_m, "height-field sample spacing [m]");
  // Gait.
  v.Field("gait.shift_fraction", gait.shift_fraction, "fraction of a step shifting the body");
  v.Field("gait.swing_fraction", gait.swing_fraction, "fraction of a step swinging the foot");
  v.Field("gait.swing_lift_fraction", gait.swing_lift_fraction,
          "share of the swing spent only lifting (and lowering) the foot");
  v.Field("gait.stability_margin", gait.stability_margin_m, "centre of mass to support-edge margin [m]");
  v.Field("gait.settle", gait.settle_s, "standing time before and after walking [s]");
  v.Field("gait.foot_depth", gait.foot_depth_m, "foot centres below the body origin [m]");
  v.Field("gait.measured_feet", gait.measured_feet,
          "replan each crawl step from the feet measured by mocap and encoders");
  // Standing body oscillation (sway, wiggle, stand).
  v.Field("motion", motion, "crawl, trot or oscillation");
  v.Field("prelude", prelude, "none, or oscillation before the trot");
  v.Field("oscillation.duration", oscillation.duration_s, "oscillation time [s]");
  v.Field("oscillation.settle", oscillation.settle_s, "standing time before and after [s]");
  v.Field("oscillation.ramp", oscillation.ramp_s, "amplitude fade in/out time [s]");
  v.Field("oscillation.amplitude_x", oscillation.amplitude_m[0], "[m]");
  v.Field("oscillation.amplitude_y", oscillation.amplitude_m[1], "[m]");
  v.Field("oscillation.amplitude_z", oscillation.amplitude_m[2], "[m]");
  v.Field("oscillation.period_x", oscillation.period_s[0], "[s]");
  v.Field("oscillation.period_y", oscillation.period_s[1], "[s]");
  v.Field("oscillation.period_z", oscillation.period_s[2], "[s]");
  v.Field("oscillation.amplitude_roll", oscillation.amplitude_rad[0], "[rad]");
  v.Field("oscillation.amplitude_pitch", oscillation.amplitude_rad[1], "[rad]");
  v.Field("oscillation.amplitude_yaw", oscillation.amplitude_rad[2], "[rad]");
  v.Field("oscillation.period_roll", oscillation.angular_period_s[0], "[s]");
  v.Field("oscillation.period_pitch", oscillation.angular_period_s[1], "[s]");
  v.Field("oscillation.period_yaw", oscillation.angular_period_s[2], "[s]");
  // Encoders.
  v.Field("encoders.backlash_spread", encoders.backlash_spread, "per-joint backlash variation (fraction)");
  v.Field("encoders.backlash_switch_torque", encoders.backlash_switch_torque_nm,
          "torque that flips the backlash side [N m]");
  v.Field("encoders.report_torque", encoders.report_torque,
          "write the actuator torques as joints.csv tau_ columns");
  v.Field("encoders.torque_sigma", encoders.torque_sigma_nm, "noise of the reported actuator torques [N m]");
  v.Field("encoders.resolution", encoders.resolution_rad, "encoder resolution at the joint [rad]");
  v.Field("encoders.missed_count_rate", encoders.missed_count_rate_hz, "missed-count events per joint [1/s]");
  v.Field("encoders.missed_count_max", encoders.missed_count_max, "largest missed-count jump [counts]");
  // IMU.
  v.Field("imu.rate", imu.rate_hz, "IMU rate [Hz]");
  v.Field("imu.gyro_noise_density", imu.gyro_noise_density, "[rad/s/sqrt(Hz)]");
  v.Field("imu.gyro_bias_random_walk", imu.gyro_bias_random_walk, "[rad/s^2/sqrt(Hz)]");
  v.Field("imu.gyro_bias_sigma", imu.gyro_bias_sigma, "initial gyro bias sigma [rad/s]");
  v.Field("imu.accel_noise_density", imu.accel_noise_density, "[m/s^2/sqrt(Hz)]");
  v.Field("imu.accel_bias_random_walk", imu.accel_bias_random_walk, "[m/s^3/sqrt(Hz)]");
  v.Field("imu.accel_bias_sigma", imu.accel_bias_sigma, "initial accelerometer bias sigma [m/s^2]");
  v.Field("imu.orientation", imu.orientation, "write the onboard orientation estimate");
  v.Field("imu.orientation_yaw_random_walk", imu.orientation_yaw_random_walk, "yaw drift [rad/sqrt(s)]");
  v.Field("imu.orientation_tilt_sigma", imu.orientation_tilt_sigma, "roll/pitch error sigma [rad]");
  v.Field("imu.orientation_tilt_time_constant", imu.orientation_tilt_time_constant_s,
          "roll/pitch error correlation time [s]");
  // Foot force.
  v.Field("feet.noise", foot_force.noise_sigma_n, "foot force white noise [N]");
  v.Field("feet.offset_sigma", foot_force.offset_sigma_n, "initial offset sigma [N]");
  v.Field("feet.drift_random_walk", foot_force.drift_random_walk, "offset drift [N/sqrt(s)]");
  v.Field("feet.gain_sigma", foot_force.gain_sigma, "per-foot gain error sigma");
  // Mocap.
  v.Field("mocap.rate", mocap.rate_hz, "mocap rate [Hz]");
  v.Field("mocap.position_sigma", mocap.position_sigma_m, "position noise [m]");
  v.Field("mocap.orientation_sigma", mocap.orientation_sigma_rad, "orientation noise [rad]");
  // Rates.
  v.Field("command_rate", command_rate_hz, "joint targets and joints.csv rate [Hz]");
  v.Field("truth_rate", truth_rate_hz, "truth/ rate [Hz]");
  // Trot.
  v.Field("trot.cycles", trot.cycles, "trot cycles (two diagonal swings each)");
  v.Field("trot.cycle_duration", trot.cycle_duration_s, "duration of one trot cycle [s]");
  v.Field("trot.step_length", trot.step_length_m, "body advance per cycle [m]");
  v.Field("trot.step_height", trot.step_height_m, "foot lift [m]");
  v.Field("trot.swing_fraction", trot.swing_fraction, "share of a half cycle in the air");
  v.Field("trot.ramp_cycles", trot.ramp_cycles, "speed ramp at start and end [cycles]");
  v.Field("trot.turn_rate", trot.turn_rate_rad_s, "constant turn rate at full speed [rad/s]");
  v.Field("trot.max_turn_rate", trot.max_turn_rate_rad_s, "steering clamp [rad/s]");
  v.Field("trot.settle", trot.settle_s, "standing time before and after [s]");
  // Steering.
  v.Field(
      "steering", steering,
      "heading (hold the x axis on the mocap pose), none, or line (trot: pure pursuit of the painted line)");
  v.Field("heading.lookahead", heading.lookahead_m,
          "distance at which the heading aims back at the line [m]");
  v.Field("heading.yaw_gain", heading.yaw_gain, "turn rate per heading error [1/s]");
  v.Field("heading.integral_gain", heading.integral_gain, "integral gain [1/s^2]");
  v.Field("heading.max_turn_rate", heading.max_turn_rate_rad_s, "turn rate limit [rad/s]");
  v.Field("heading.latency", heading.latency_s, "latency of the mocap pose at the host [s]");
  v.Field("steering.lookahead", pursuit.lookahead_m, "pure-pursuit look-ahead [m]");
  v.Field("steering.gain", pursuit.gain, "pure-pursuit gain");
  // Camera.
  v.Field("camera", camera, "camera preset: none, usb (15 fps, td -60 ms) or firewire (30 fps, td +30 ms)",
          [this] { return SetCameraPreset(this, camera, nullptr); });
  v.Field("camera.rate", camera_options.rate_hz, "frames per second");
  v.Field("camera.width", camera_options.image_width, "image width [px]");
  v.Field("camera.height", camera_options.image_height, "image height [px]");
  v.Field("camera.supersampling", camera_options.supersampling, "renderer subsamples per pixel axis");
  v.Field("camera.td", camera_options.td_s, "true time offset, t_true = t_stamp + td [s]");
  v.Field("camera.jitter", camera_options.stamp_jitter_sigma_s, "stamp jitter sigma [s]");
  v.Field("camera.delivery_delay", camera_options.delivery_delay_s,
          "host reception after exposure/stamp [s]");
  v.Field("camera.stale_rate", camera_options.stale_rate_hz,
          "re-deliveries of old frames [1/s] (5.2.3 driver fault)");
  v.Field("camera.stale_min_age", camera_options.stale_min_age_s, "youngest re-delivered frame [s]");
  v.Field("camera.stale_max_age", camera_options.stale_max_age_s, "oldest re-delivered frame [s]");
  v.Field("camera.late_rate", camera_options.late_rate_hz,
          "fresh frames delivered late, after later ones [1/s] (a bus stall)");
  v.Field("camera.late_delay", camera_options.late_delay_s, "how late a late frame arrives [s]");
  v.Field("camera.noise", camera_options.noise_sigma, "image noise [grey levels]");
  v.Field("camera.gamma", camera_options.gamma, "display gamma");
  v.Field("camera.nominal_focal_error", camera_options.nominal_focal_error,
          "calibration.yaml fx, fy error bound (relative)");
  v.Field("camera.nominal_principal_point_error", camera_options.nominal_principal_point_error_px,
          "cx, cy error bound [px]");
  v.Field("camera.nominal_distortion_error", camera_options.nominal_distortion_error,
          "distortion error bound (relative)");
  v.Field("camera.mount_translation_error", camera_options.mount_translation_error_m,
          "true T_b_c: per-seed translation draw bound per B axis [m]");
  v.Field("camera.mount_rotation_error", camera_options.mount_rotation_error_rad,
          "true T_b_c: per-seed rotation draw bound per camera axis [rad]");
  v.Field("camera.mount_dx", camera_options.mount_offset_m.x(), "true T_b_c: translation offset, B x [m]");
  v.Field("camera.mount_dy", camera_options.mount_offset_m.y(), "true T_b_c: translation offset, B y [m]");
  v.Field("camera.mount_dz", camera_options.mount_offset_m.z(), "true T_b_c: translation offset, B z [m]");
  v.Field("camera.mount_rx", camera_options.mount_offset_rad.x(),
          "true T_b_c: rotation about camera x [rad]");
  v.Field("camera.mount_ry", camera_options.mount_offset_rad.y(),
          "true T_b_c: rotation about camera y [rad]");
  v.Field("camera.mount_rz", camera_options.mount_offset_rad.z(),
          "true T_b_c: rotation about camera z [rad]");
  v.Field("camera.nominal_td_error", camera_options.nominal_td_error_s, "td error bound [s]");
  // Scene.
  v.Field("scene", scene.kind, "what the camera sees: ground, chessboard, obstacles, line, markers");
  v.Field("scene.board_distance", scene.board_distance_m, "chessboard distance along the optical axis [m]");
  v.Field("scene.board_square", scene.board_square_m, "chessboard square [m]");
  v.Field("scene.patches", scene.num_patches, "number of no-step patches");
  v.Field("scene.patch_start", scene.patch_start_m, "patch field start ahead of the robot [m]");
  v.Field("scene.patch_field_length", scene.patch_field_length_m, "patch field length [m]");
  v.Field("scene.line_straight", scene.line_straight_m, "line: straight part before the turn [m]");
  v.Field("scene.line_turn_radius", scene.line_turn_radius_m, "line: turn radius [m]");
  v.Field("scene.line_turn_angle", scene.line_turn_angle_rad, "line: turn angle, + left [rad]");
  v.Field("scene.line_exit", scene.line_exit_m, "line: straight part after the turn [m]");
  v.Field("scene.course_straight", scene.course_straight_m,
          "scene=markers: length of each of the course's two straights [m] (default 1.0)");
  v.Field("scene.course_radius", scene.course_radius_m,
          "scene=markers: radius of the course's two half-circle bends [m] (default 0.4)");
  v.Field("scene.marker_boxes", scene.marker_boxes,
          "scene=markers: boxes with markers, 1..3 (default 3: 5 markers)");
  v.Field("scene.marker_clearance", scene.marker_clearance_m,
          "scene=markers: box footprint to course centre line, >= 0.25 [m] (default 0.3)");
  v.Field("scene.marker_band_width", scene.marker_band_width_m,
          "scene=markers: band width, also the gap [m] (default 0.03)");
  v.Field("scene.marker_band_height", scene.marker_band_height_m,
          "scene=markers: band height [m] (default 0.09)");
  v.Field("scene.marker_distractors", scene.marker_distractors,
          "scene=markers: saturated ground patches where no marker is in view (default 4)");
  v.Field("scene.marker_kind", scene.marker_kind,
          "scene=markers: color_band, tag36h11 or tagStandard41h12 (default color_band)");
  v.Field("scene.marker_tag_size", scene.marker_tag_size_m,
          "scene=markers: AprilTag detection-square side [m] (default 0.09)");
  v.Field("markers.duplicate", scene.marker_duplicate,
          "scene=markers: a second print of marker 0 on its own box, in no map (default false)");
  v.Field("mocap_chessboard", mocap_chessboard, "track the chessboard with mocap (object chessboard)");
  // Chessboard stills (motion stills).
  v.Field("stills.num_views", stills.num_views, "chessboard stills to render");
  // Marker boxes (motion markers).
  v.Field("markers.num_frames", markers.num_frames, "marker_boxes frames to render");
  v.Field("markers.boxes", markers.num_boxes, "boxes with markers (1..3)");
  v.Field("markers.distractors", markers.num_distractors, "coloured ground patches (distractors)");
}

bool SimScenarioOptions::IsValid(std::string* error) const {
  if (scenario.empty()) {
    if (error) *error = "SimScenarioOptions: scenario must be named";
    return false;
  }
  auto fail = [error](const std::string& what) {
    if (error) *error = "SimScenarioOptions: " + what;
    return false;
  };
  if (motion != "crawl" && motion != "trot" && motion != "oscillation" && motion != "stills" &&
      motion != "markers")
    return fail("motion must be 'crawl', 'trot', 'oscillation', 'stills' or 'markers', not '" + motion + "'");
  if (motion == "stills") return stills.IsValid(error);
  if (motion == "markers") return markers.IsValid(error);
  if (prelude != "none" && prelude != "oscillation")
    return fail("prelude must be 'none' or 'oscillation', not '" + prelude + "'");
  if (prelude == "oscillation" && motion != "trot") return fail("prelude=oscillation needs motion=trot");
  if (!trot.IsValid(error) || !scene.IsValid(error) || !pursuit.IsValid(error)) return false;
  if (steering != "none" && steering != "line" && steering != "heading")
    return fail("steering must be 'heading', 'none' or 'line', not '" + steering + "'");
  if (!heading.IsValid(error)) return false;
  if (steering == "line" && (motion != "trot" || (scene.kind != "line" && scene.kind != "markers")))
    return fail("steering=line needs motion=trot and scene=line or markers");
  if (mocap_chessboard && scene.kind != "chessboard") return fail("mocap_chessboard needs scene=chessboard");
  if (!terrain.IsValid(error)) return false;
  if (terrain.kind == "rough" && motion != "crawl") return fail("terrain=rough needs motion=crawl");
  if (!physics.IsValid(error) || !variation.IsValid(error) || !gait.IsValid(error) ||
      !oscillation.IsValid(error) || !encoders.IsValid(error) || !imu.IsValid(error) ||
      !foot_force.IsValid(error) || !mocap.IsValid(error)) {
    return false;
  }
  if (!DividesPhysicsRate(command_rate_hz, physics.timestep_s)) {
    if (error) *error = "SimScenarioOptions: command_rate must divide the physics rate (1 / timestep)";
    return false;
  }
  if (!DividesPhysicsRate(truth_rate_hz, physics.timestep_s)) {
    if (error) *error = "SimScenarioOptions: truth_rate must divide the physics rate (1 / timestep)";
    return false;
  }
  if (!DividesPhysicsRate(imu.rate_hz, physics.timestep_s)) {
    if (error) *error = "SimScenarioOptions: imu.rate must divide the physics rate (1 / timestep)";
    return false;
  }
  bool known_camera = false;
  for (const std::string& name : CameraPresetNames()) known_camera = known_camera || name == camera;
  if (!known_camera) return fail("camera '" + camera + "' is unknown (none, usb or firewire)");
  if (camera != "none" && !camera_options.IsValid(error)) return false;
  return true;
}

bool SetCameraPreset(SimScenarioOptions* options, const std::string& name, std::string* error) {
  if (name == "none") {
    options->camera = name;
    return true;
  }
  SimCameraOptions preset;
  if (!CameraPreset(name, &preset)) {
    if (error) *error = "unknown camera '" + name + "' (none, usb or firewire)";
    return false;
  }
  options->camera = name;
  options->camera_options = preset;
  return true;
}

std::vector<std::string> ScenarioNames() {
  return {"walk_straight", "walk_slippery",    "walk_rough",       "trot_straight", "sway",
          "sway_latency",  "wiggle",           "wiggle_extrinsic", "stand",         "chessboard_intrinsics",
          "marker_boxes",  "planar_obstacles", "line_course",      "marker_walk"};
}

SimScenarioOptions ScenarioPreset(const std::string& name) {
  SimScenarioOptions options;
  options.scenario = name;
  if (name == "walk_straight") {
    // Thesis §4.4 odometry trial: 40 crawl steps of 8 cm in a straight line, ~55 s.
    return options;
  }
  if (name == "walk_slippery") {
    // The 40-step walk over low-friction mats (mu 0.15) under about a third of its
    // footholds: slip events for the slip detector and the foothold release.
    options.terrain.kind = "slippery";
    return options;
  }
  if (name == "walk_rough") {
    // The 40-step walk over +-1.5 cm bumps of about 10 cm wavelength (the host knows the
    // terrain and plans footholds on it); higher swings clear the bumps, and each step is
    // replanned from the feet the host measures (open loop, the rolling feet's drift tilted
    // the body on the bumps until it fell, seeds 0-2).
    options.terrain.kind = "rough";
    options.gait.step_height_m = 0.05;
    options.gait.measured_feet = true;
    return options;
  }
  if (name == "sway") {
    // §5.2.3 latency calibration: the robot sways its body side to side while its feet
    // stay put, so that the image motion can be matched to the motion of the foot centroid.
    options.motion = "oscillation";
    options.oscillation.duration_s = 20.0;
    options.oscillation.amplitude_m = Eigen::Vector3d(0.0, 0.02, 0.0);
    options.oscillation.period_s = Eigen::Vector3d(2.0, 2.0, 2.0);
    return options;
  }
  if (name == "wiggle") {
    // Excites all six body axes (incommensurate periods) for IMU and camera-extrinsic
    // calibration; amplitudes well inside the legs' reach.
    options.motion = "oscillation";
    options.oscillation.duration_s = 30.0;
    options.oscillation.amplitude_m = Eigen::Vector3d(0.01, 0.01, 0.01);
    options.oscillation.period_s = Eigen::Vector3d(2.9, 3.7, 1.9);
    options.oscillation.amplitude_rad = Eigen::Vector3d(0.12, 0.12, 0.15);
    options.oscillation.angular_period_s = Eigen::Vector3d(2.3, 3.1, 4.1);
    return options;
  }
  if (name == "trot_straight") {
    // A trot of 17 cycles of 0.5 s and 5 cm: 0.8 m in 8.5 s of walking (one cycle of speed
    // ramp at each end), the gait of the thesis' line following (§3.3).
    options.motion = "trot";
    options.trot.cycles = 17;
    return options;
  }
  if (name == "sway_latency") {
    // §5.2.3 latency calibration: the sway of "sway" in front of a large chessboard on a
    // stand, seen by the USB camera (60 ms behind the state stream).
    options = ScenarioPreset("sway");
    options.scenario = name;
    SetCameraPreset(&options, "usb", nullptr);
    options.camera_options.supersampling = 2;  // anti-aliased corners for the LK tracker
    options.scene.kind = "chessboard";
    return options;
  }
  if (name == "wiggle_extrinsic") {
    // §5.2.2 extrinsic calibration: the robot wiggles in front of a chessboard rig tracked by
    // motion capture (mocap objects "body" and "chessboard"); a 30 s wiggle at 15 fps gives
    // far more than the thesis' ~30 frames to pick from. Smaller rotations than "wiggle" keep
    // the whole board in view.
    options = ScenarioPreset("wiggle");
    options.scenario = name;
    options.oscillation.amplitude_rad = Eigen::Vector3d(0.08, 0.08, 0.1);
    SetCameraPreset(&options, "usb", nullptr);
    options.camera_options.supersampling = 2;  // anti-aliased corners for the board pose
    options.scene.kind = "chessboard";
    options.mocap_chessboard = true;
    return options;
  }
  if (name == "chessboard_intrinsics") {
    // §5.2.2 intrinsic calibration: stills of a chessboard held in front of the camera
    // (chessboard_scenario.h); no physics.
    options.motion = "stills";
    options.camera = "none";
    return options;
  }
  if (name == "marker_boxes") {
    // §5.4.2 (Fig. 5.9): boxes carrying coloured-band markers, seen from varied poses under
    // varied lighting (marker_scenario.h); no physics.
    options.motion = "markers";
    options.camera = "none";
    return options;
  }
  if (name == "planar_obstacles") {
    // §5.3: a flat field of coloured no-step patches ahead; the robot crawls straight
    // forward into it with the USB camera looking at the ground ahead.
    options.gait.steps = 24;
    SetCameraPreset(&options, "usb", nullptr);
    options.scene.kind = "obstacles";
    return options;
  }
  if (name == "line_course") {
    // §3.3 (the Mobot race): a painted line, straight, a 46-degree left arc of 0.8 m radius,
    // straight again; the trot follows it, steered by a scalar turn rate.
    options.motion = "trot";
    options.trot.cycles = 34;
    options.steering = "line";
    SetCameraPreset(&options, "usb", nullptr);
    options.scene.kind = "line";
    return options;
  }
  if (name == "marker_walk") {
    // Legs, IMU and markers: the trot steered round the marker course (marker_course.h: a
    // 4.51 m stadium of 1 m straights and 0.4 m bends) past five coloured-band markers on three
    // boxes outside it, seen by the USB camera on its boom; markers.yaml holds the surveyed
    // map, truth/markers.yaml the true one. 54 s of trot, 5.5 m (1.2 laps, back past box 0 at the
    // end); seeds 0 and 1: a mapped marker fully in view for 34 s, the detector finding one in
    // 510 and 508 of 811 frames (63 %), none for 17 s on the far side; about 20 s to simulate.
    // First, 9 s standing in front of box 0 with the body wiggling about every axis (the
    // calibration motion of §5.2.2): the trot turns about the vertical only, which leaves the
    // camera's height in the body unobservable (hand-eye from rotation about one axis); roll
    // and pitch of 0.12 rad see it. Periods apart so that the axes decorrelate; amplitudes a
    // third of what the legs reach. prelude=none for the walk alone.
    options.motion = "trot";
    options.trot.cycles = 106;
    options.prelude = "oscillation";
    options.oscillation.duration_s = 8.0;
    options.oscillation.settle_s = 0.5;
    options.oscillation.ramp_s = 1.0;
    options.oscillation.amplitude_m = Eigen::Vector3d(0.01, 0.01, 0.015);
    options.oscillation.period_s = Eigen::Vector3d(2.3, 2.9, 1.7);
    options.oscillation.amplitude_rad = Eigen::Vector3d(0.12, 0.12, 0.15);
    options.oscillation.angular_period_s = Eigen::Vector3d(2.0, 2.6, 3.2);
    options.steering = "line";
    SetCameraPreset(&options, "usb", nullptr);
    options.scene.kind = "markers";
    return options;
  }
  if (name == "stand") {
    // Standing still: IMU biases and sensor noise with nothing else going on.
    options.motion = "oscillation";
    options.oscillation.duration_s = 10.0;
    options.oscillation.ramp_s = 0.0;
    return options;
  }
  std::string known;
  for (const std::string& n : ScenarioNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown scenario '" + name + "' (known: " + known + ")");
}

std::vector<ScenarioOptionKey> ScenarioOptionKeys(const SimScenarioOptions& options) {
  return OptionKeys(options);
}

void ApplyScenarioOptions(const OptionSettings& settings, SimScenarioOptions* options) {
  ApplyOptions(settings, options);
}

bool SetScenarioOption(SimScenarioOptions* options, const std::string& key, const std::string& value,
                       std::string* error) {
  try {
    ApplyOptions({{key, YAML::Node(value), "--set " + key + "=" + value}}, options);
  } catch (const OptionsError& e) {
    if (error) *error = e.what();
    return false;
  }
  return true;
}

std::string DescribeScenarioOptions(const SimScenarioOptions& options) {
  std::ostringstream out;
  out << "scenario=" << options.scenario;
  DescribeVisitor visitor(&out);
  SimScenarioOptions copy = options;
  copy.VisitFields(visitor);
  // Given footsteps (no --set key: they come through the API) as leg:x:y in W.
  if (!options.gait.footsteps.empty()) {
    out << " gait.footsteps=";
    for (size_t i = 0; i < options.gait.footsteps.size(); ++i) {
      const Footstep& f = options.gait.footsteps[i];
      out << (i ? ";" : "") << f.leg << ":" << Format(f.p_w.x()) << ":" << Format(f.p_w.y());
    }
  }
  return out.str();
}

}  // namespace freedog
