#include "datasets/sim/sim_scenario_options.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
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

bool ParseDouble(const std::string& text, double* value) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

bool ParseInt(const std::string& text, int* value) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || end != text.c_str() + text.size() || v < -1000000 || v > 1000000) return false;
  *value = static_cast<int>(v);
  return true;
}

bool ParseBool(const std::string& text, bool* value) {
  if (text == "true" || text == "1" || text == "yes" || text == "on") {
    *value = true;
    return true;
  }
  if (text == "false" || text == "0" || text == "no" || text == "off") {
    *value = false;
    return true;
  }
  return false;
}

// One entry of the key table: how to show and how to set a field of `options`.
struct Field {
  std::string key;
  std::string help;
  std::function<std::string(const SimScenarioOptions&)> get;
  std::function<bool(SimScenarioOptions*, const std::string&)> set;
};

template <typename Group>
Field DoubleField(const std::string& key, Group SimScenarioOptions::*group, double Group::*member,
                  const std::string& help) {
  return {key, help, [group, member](const SimScenarioOptions& o) { return Format(o.*group.*member); },
          [group, member](SimScenarioOptions* o, const std::string& text) {
            double v;
            if (!ParseDouble(text, &v)) return false;
            (o->*group).*member = v;
            return true;
          }};
}

template <typename Group>
Field IntField(const std::string& key, Group SimScenarioOptions::*group, int Group::*member,
               const std::string& help) {
  return {key, help, [group, member](const SimScenarioOptions& o) { return std::to_string(o.*group.*member); },
          [group, member](SimScenarioOptions* o, const std::string& text) {
            int v;
            if (!ParseInt(text, &v)) return false;
            (o->*group).*member = v;
            return true;
          }};
}

template <typename Group>
Field BoolField(const std::string& key, Group SimScenarioOptions::*group, bool Group::*member,
                const std::string& help) {
  return {key, help,
          [group, member](const SimScenarioOptions& o) { return std::string(o.*group.*member ? "true" : "false"); },
          [group, member](SimScenarioOptions* o, const std::string& text) {
            bool v;
            if (!ParseBool(text, &v)) return false;
            (o->*group).*member = v;
            return true;
          }};
}

template <typename Group>
Field StringField(const std::string& key, Group SimScenarioOptions::*group, std::string Group::*member,
                  const std::string& help) {
  return {key, help, [group, member](const SimScenarioOptions& o) { return o.*group.*member; },
          [group, member](SimScenarioOptions* o, const std::string& text) {
            if (text.empty()) return false;
            (o->*group).*member = text;
            return true;
          }};
}

Field TopBool(const std::string& key, bool SimScenarioOptions::*member, const std::string& help) {
  return {key, help, [member](const SimScenarioOptions& o) { return std::string(o.*member ? "true" : "false"); },
          [member](SimScenarioOptions* o, const std::string& text) {
            bool v;
            if (!ParseBool(text, &v)) return false;
            o->*member = v;
            return true;
          }};
}

Field VectorComponentField(const std::string& key,
                           Eigen::Vector3d BodyOscillationOptions::*member, int index,
                           const std::string& help) {
  return {key, help,
          [member, index](const SimScenarioOptions& o) { return Format((o.oscillation.*member)[index]); },
          [member, index](SimScenarioOptions* o, const std::string& text) {
            double v;
            if (!ParseDouble(text, &v)) return false;
            (o->oscillation.*member)[index] = v;
            return true;
          }};
}

Field TopString(const std::string& key, std::string SimScenarioOptions::*member,
                const std::string& help) {
  return {key, help, [member](const SimScenarioOptions& o) { return o.*member; },
          [member](SimScenarioOptions* o, const std::string& text) {
            if (text.empty()) return false;
            o->*member = text;
            return true;
          }};
}

Field TopDouble(const std::string& key, double SimScenarioOptions::*member, const std::string& help) {
  return {key, help, [member](const SimScenarioOptions& o) { return Format(o.*member); },
          [member](SimScenarioOptions* o, const std::string& text) {
            double v;
            if (!ParseDouble(text, &v)) return false;
            o->*member = v;
            return true;
          }};
}

const std::vector<Field>& Fields() {
  using O = SimScenarioOptions;
  static const std::vector<Field> fields = {
      // Short aliases for the figures most often varied.
      DoubleField("friction", &O::physics, &MjcfOptions::friction, "foot-ground friction coefficient"),
      IntField("steps", &O::gait, &CrawlGaitOptions::steps, "number of single-foot crawl steps"),
      DoubleField("step_length", &O::gait, &CrawlGaitOptions::step_length_m, "forward step of each foot [m]"),
      DoubleField("step_height", &O::gait, &CrawlGaitOptions::step_height_m, "foot lift [m]"),
      DoubleField("step_duration", &O::gait, &CrawlGaitOptions::step_duration_s, "duration of one step [s]"),
      DoubleField("backlash", &O::encoders, &JointEncoderOptions::backlash_rad, "total gear backlash per joint [rad]"),
      // Physics.
      DoubleField("physics.kp", &O::physics, &MjcfOptions::kp, "joint servo stiffness [N m/rad]"),
      DoubleField("physics.foot_radius", &O::physics, &MjcfOptions::foot_radius_m, "foot sphere radius [m], 0: the robot description's"),
      DoubleField("physics.damping", &O::physics, &MjcfOptions::damping, "joint damping [N m s/rad]"),
      DoubleField("physics.armature", &O::physics, &MjcfOptions::armature, "reflected rotor inertia [kg m^2]"),
      DoubleField("physics.torque_limit", &O::physics, &MjcfOptions::torque_limit_nm, "actuator torque limit [N m]"),
      DoubleField("physics.impratio", &O::physics, &MjcfOptions::impratio, "frictional/normal contact impedance ratio"),
      BoolField("physics.elliptic_cone", &O::physics, &MjcfOptions::elliptic_cone, "elliptic friction cone instead of MuJoCo's default pyramid"),
      DoubleField("physics.contact_time_constant", &O::physics, &MjcfOptions::contact_time_constant_s, "contact solref time constant [s]"),
      // Gait.
      DoubleField("gait.shift_fraction", &O::gait, &CrawlGaitOptions::shift_fraction, "fraction of a step shifting the body"),
      DoubleField("gait.swing_fraction", &O::gait, &CrawlGaitOptions::swing_fraction, "fraction of a step swinging the foot"),
      DoubleField("gait.stability_margin", &O::gait, &CrawlGaitOptions::stability_margin_m, "centre of mass to support-edge margin [m]"),
      DoubleField("gait.settle", &O::gait, &CrawlGaitOptions::settle_s, "standing time before and after walking [s]"),
      DoubleField("gait.foot_depth", &O::gait, &CrawlGaitOptions::foot_depth_m, "foot centres below the body origin [m]"),
      // Standing body oscillation (sway, wiggle, stand).
      TopString("motion", &O::motion, "crawl or oscillation"),
      DoubleField("oscillation.duration", &O::oscillation, &BodyOscillationOptions::duration_s, "oscillation time [s]"),
      DoubleField("oscillation.settle", &O::oscillation, &BodyOscillationOptions::settle_s, "standing time before and after [s]"),
      DoubleField("oscillation.ramp", &O::oscillation, &BodyOscillationOptions::ramp_s, "amplitude fade in/out time [s]"),
      VectorComponentField("oscillation.amplitude_x", &BodyOscillationOptions::amplitude_m, 0, "[m]"),
      VectorComponentField("oscillation.amplitude_y", &BodyOscillationOptions::amplitude_m, 1, "[m]"),
      VectorComponentField("oscillation.amplitude_z", &BodyOscillationOptions::amplitude_m, 2, "[m]"),
      VectorComponentField("oscillation.period_x", &BodyOscillationOptions::period_s, 0, "[s]"),
      VectorComponentField("oscillation.period_y", &BodyOscillationOptions::period_s, 1, "[s]"),
      VectorComponentField("oscillation.period_z", &BodyOscillationOptions::period_s, 2, "[s]"),
      VectorComponentField("oscillation.amplitude_roll", &BodyOscillationOptions::amplitude_rad, 0, "[rad]"),
      VectorComponentField("oscillation.amplitude_pitch", &BodyOscillationOptions::amplitude_rad, 1, "[rad]"),
      VectorComponentField("oscillation.amplitude_yaw", &BodyOscillationOptions::amplitude_rad, 2, "[rad]"),
      VectorComponentField("oscillation.period_roll", &BodyOscillationOptions::angular_period_s, 0, "[s]"),
      VectorComponentField("oscillation.period_pitch", &BodyOscillationOptions::angular_period_s, 1, "[s]"),
      VectorComponentField("oscillation.period_yaw", &BodyOscillationOptions::angular_period_s, 2, "[s]"),
      // Encoders.
      DoubleField("encoders.backlash_spread", &O::encoders, &JointEncoderOptions::backlash_spread, "per-joint backlash variation (fraction)"),
      DoubleField("encoders.backlash_switch_torque", &O::encoders, &JointEncoderOptions::backlash_switch_torque_nm, "torque that flips the backlash side [N m]"),
      BoolField("encoders.report_torque", &O::encoders, &JointEncoderOptions::report_torque, "write the actuator torques as joints.csv tau_ columns"),
      DoubleField("encoders.torque_sigma", &O::encoders, &JointEncoderOptions::torque_sigma_nm, "noise of the reported actuator torques [N m]"),
      DoubleField("encoders.resolution", &O::encoders, &JointEncoderOptions::resolution_rad, "encoder resolution at the joint [rad]"),
      DoubleField("encoders.missed_count_rate", &O::encoders, &JointEncoderOptions::missed_count_rate_hz, "missed-count events per joint [1/s]"),
      IntField("encoders.missed_count_max", &O::encoders, &JointEncoderOptions::missed_count_max, "largest missed-count jump [counts]"),
      // IMU.
      DoubleField("imu.rate", &O::imu, &ImuOptions::rate_hz, "IMU rate [Hz]"),
      DoubleField("imu.gyro_noise_density", &O::imu, &ImuOptions::gyro_noise_density, "[rad/s/sqrt(Hz)]"),
      DoubleField("imu.gyro_bias_random_walk", &O::imu, &ImuOptions::gyro_bias_random_walk, "[rad/s^2/sqrt(Hz)]"),
      DoubleField("imu.gyro_bias_sigma", &O::imu, &ImuOptions::gyro_bias_sigma, "initial gyro bias sigma [rad/s]"),
      DoubleField("imu.accel_noise_density", &O::imu, &ImuOptions::accel_noise_density, "[m/s^2/sqrt(Hz)]"),
      DoubleField("imu.accel_bias_random_walk", &O::imu, &ImuOptions::accel_bias_random_walk, "[m/s^3/sqrt(Hz)]"),
      DoubleField("imu.accel_bias_sigma", &O::imu, &ImuOptions::accel_bias_sigma, "initial accelerometer bias sigma [m/s^2]"),
      BoolField("imu.orientation", &O::imu, &ImuOptions::orientation, "write the onboard orientation estimate"),
      DoubleField("imu.orientation_yaw_random_walk", &O::imu, &ImuOptions::orientation_yaw_random_walk, "yaw drift [rad/sqrt(s)]"),
      DoubleField("imu.orientation_tilt_sigma", &O::imu, &ImuOptions::orientation_tilt_sigma, "roll/pitch error sigma [rad]"),
      DoubleField("imu.orientation_tilt_time_constant", &O::imu, &ImuOptions::orientation_tilt_time_constant_s, "roll/pitch error correlation time [s]"),
      // Foot force.
      DoubleField("feet.noise", &O::foot_force, &FootForceOptions::noise_sigma_n, "foot force white noise [N]"),
      DoubleField("feet.offset_sigma", &O::foot_force, &FootForceOptions::offset_sigma_n, "initial offset sigma [N]"),
      DoubleField("feet.drift_random_walk", &O::foot_force, &FootForceOptions::drift_random_walk, "offset drift [N/sqrt(s)]"),
      DoubleField("feet.gain_sigma", &O::foot_force, &FootForceOptions::gain_sigma, "per-foot gain error sigma"),
      // Mocap.
      DoubleField("mocap.rate", &O::mocap, &MocapOptions::rate_hz, "mocap rate [Hz]"),
      DoubleField("mocap.position_sigma", &O::mocap, &MocapOptions::position_sigma_m, "position noise [m]"),
      DoubleField("mocap.orientation_sigma", &O::mocap, &MocapOptions::orientation_sigma_rad, "orientation noise [rad]"),
      // Rates.
      TopDouble("command_rate", &O::command_rate_hz, "joint targets and joints.csv rate [Hz]"),
      TopDouble("truth_rate", &O::truth_rate_hz, "truth/ rate [Hz]"),
      // Trot.
      IntField("trot.cycles", &O::trot, &TrotGaitOptions::cycles, "trot cycles (two diagonal swings each)"),
      DoubleField("trot.cycle_duration", &O::trot, &TrotGaitOptions::cycle_duration_s, "duration of one trot cycle [s]"),
      DoubleField("trot.step_length", &O::trot, &TrotGaitOptions::step_length_m, "body advance per cycle [m]"),
      DoubleField("trot.step_height", &O::trot, &TrotGaitOptions::step_height_m, "foot lift [m]"),
      DoubleField("trot.swing_fraction", &O::trot, &TrotGaitOptions::swing_fraction, "share of a half cycle in the air"),
      DoubleField("trot.ramp_cycles", &O::trot, &TrotGaitOptions::ramp_cycles, "speed ramp at start and end [cycles]"),
      DoubleField("trot.turn_rate", &O::trot, &TrotGaitOptions::turn_rate_rad_s, "constant turn rate at full speed [rad/s]"),
      DoubleField("trot.max_turn_rate", &O::trot, &TrotGaitOptions::max_turn_rate_rad_s, "steering clamp [rad/s]"),
      DoubleField("trot.settle", &O::trot, &TrotGaitOptions::settle_s, "standing time before and after [s]"),
      // Steering.
      TopString("steering", &O::steering, "trot steering: none or line (pure pursuit of the painted line)"),
      DoubleField("steering.lookahead", &O::pursuit, &PurePursuitOptions::lookahead_m, "pure-pursuit look-ahead [m]"),
      DoubleField("steering.gain", &O::pursuit, &PurePursuitOptions::gain, "pure-pursuit gain"),
      // Camera.
      {"camera", "camera preset: none, usb (15 fps, td -60 ms) or firewire (30 fps, td +30 ms)",
       [](const SimScenarioOptions& o) { return o.camera; },
       [](SimScenarioOptions* o, const std::string& text) { return SetCameraPreset(o, text, nullptr); }},
      DoubleField("camera.rate", &O::camera_options, &SimCameraOptions::rate_hz, "frames per second"),
      IntField("camera.width", &O::camera_options, &SimCameraOptions::image_width, "image width [px]"),
      IntField("camera.height", &O::camera_options, &SimCameraOptions::image_height, "image height [px]"),
      IntField("camera.supersampling", &O::camera_options, &SimCameraOptions::supersampling, "renderer subsamples per pixel axis"),
      DoubleField("camera.td", &O::camera_options, &SimCameraOptions::td_s, "true time offset, t_true = t_stamp + td [s]"),
      DoubleField("camera.jitter", &O::camera_options, &SimCameraOptions::stamp_jitter_sigma_s, "stamp jitter sigma [s]"),
      DoubleField("camera.delivery_delay", &O::camera_options, &SimCameraOptions::delivery_delay_s, "host reception after exposure/stamp [s]"),
      DoubleField("camera.stale_rate", &O::camera_options, &SimCameraOptions::stale_rate_hz, "re-deliveries of old frames [1/s] (5.2.3 driver fault)"),
      DoubleField("camera.stale_min_age", &O::camera_options, &SimCameraOptions::stale_min_age_s, "youngest re-delivered frame [s]"),
      DoubleField("camera.stale_max_age", &O::camera_options, &SimCameraOptions::stale_max_age_s, "oldest re-delivered frame [s]"),
      DoubleField("camera.noise", &O::camera_options, &SimCameraOptions::noise_sigma, "image noise [grey levels]"),
      DoubleField("camera.gamma", &O::camera_options, &SimCameraOptions::gamma, "display gamma"),
      DoubleField("camera.nominal_focal_error", &O::camera_options, &SimCameraOptions::nominal_focal_error, "calibration.yaml fx, fy error bound (relative)"),
      DoubleField("camera.nominal_principal_point_error", &O::camera_options, &SimCameraOptions::nominal_principal_point_error_px, "cx, cy error bound [px]"),
      DoubleField("camera.nominal_distortion_error", &O::camera_options, &SimCameraOptions::nominal_distortion_error, "distortion error bound (relative)"),
      DoubleField("camera.nominal_translation_error", &O::camera_options, &SimCameraOptions::nominal_translation_error_m, "T_b_c translation error bound [m]"),
      DoubleField("camera.nominal_rotation_error", &O::camera_options, &SimCameraOptions::nominal_rotation_error_rad, "T_b_c rotation error bound [rad]"),
      DoubleField("camera.nominal_td_error", &O::camera_options, &SimCameraOptions::nominal_td_error_s, "td error bound [s]"),
      // Scene.
      StringField("scene", &O::scene, &SimSceneOptions::kind, "what the camera sees: ground, chessboard, obstacles, line"),
      DoubleField("scene.board_distance", &O::scene, &SimSceneOptions::board_distance_m, "chessboard distance along the optical axis [m]"),
      DoubleField("scene.board_square", &O::scene, &SimSceneOptions::board_square_m, "chessboard square [m]"),
      IntField("scene.patches", &O::scene, &SimSceneOptions::num_patches, "number of no-step patches"),
      DoubleField("scene.patch_start", &O::scene, &SimSceneOptions::patch_start_m, "patch field start ahead of the robot [m]"),
      DoubleField("scene.patch_field_length", &O::scene, &SimSceneOptions::patch_field_length_m, "patch field length [m]"),
      DoubleField("scene.line_straight", &O::scene, &SimSceneOptions::line_straight_m, "line: straight part before the turn [m]"),
      DoubleField("scene.line_turn_radius", &O::scene, &SimSceneOptions::line_turn_radius_m, "line: turn radius [m]"),
      DoubleField("scene.line_turn_angle", &O::scene, &SimSceneOptions::line_turn_angle_rad, "line: turn angle, + left [rad]"),
      DoubleField("scene.line_exit", &O::scene, &SimSceneOptions::line_exit_m, "line: straight part after the turn [m]"),
      TopBool("mocap_chessboard", &O::mocap_chessboard, "track the chessboard with mocap (object chessboard)"),
      // Chessboard stills (motion stills).
      IntField("stills.num_views", &O::stills, &ChessboardScenarioOptions::num_views, "chessboard stills to render"),
      // Marker boxes (motion markers).
      IntField("markers.num_frames", &O::markers, &MarkerBoxesOptions::num_frames, "marker_boxes frames to render"),
      IntField("markers.boxes", &O::markers, &MarkerBoxesOptions::num_boxes, "boxes with markers (1..3)"),
      IntField("markers.distractors", &O::markers, &MarkerBoxesOptions::num_distractors, "coloured ground patches (distractors)"),
  };
  return fields;
}

// True if rate divides the physics rate 1 / timestep into a whole number of steps.
bool DividesPhysicsRate(double rate_hz, double timestep_s) {
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) return false;
  const double steps = 1.0 / (rate_hz * timestep_s);
  return steps >= 1.0 - 1e-9 && std::abs(steps - std::round(steps)) < 1e-9;
}

}  // namespace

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
  if (!trot.IsValid(error) || !scene.IsValid(error) || !pursuit.IsValid(error)) return false;
  if (steering != "none" && steering != "line")
    return fail("steering must be 'none' or 'line', not '" + steering + "'");
  if (steering == "line" && (motion != "trot" || scene.kind != "line"))
    return fail("steering=line needs motion=trot and scene=line");
  if (mocap_chessboard && scene.kind != "chessboard")
    return fail("mocap_chessboard needs scene=chessboard");
  if (!physics.IsValid(error) || !gait.IsValid(error) || !oscillation.IsValid(error) ||
      !encoders.IsValid(error) ||
      !imu.IsValid(error) || !foot_force.IsValid(error) || !mocap.IsValid(error)) {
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
  return {"walk_straight", "trot_straight", "sway", "sway_latency", "wiggle", "wiggle_extrinsic",
          "stand", "chessboard_intrinsics", "marker_boxes", "planar_obstacles", "line_course"};
}

SimScenarioOptions ScenarioPreset(const std::string& name) {
  SimScenarioOptions options;
  options.scenario = name;
  if (name == "walk_straight") {
    // Thesis §4.4 odometry trial: 40 crawl steps of 8 cm in a straight line, ~55 s.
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
  std::vector<ScenarioOptionKey> keys;
  for (const Field& f : Fields()) keys.push_back({f.key, f.get(options), f.help});
  return keys;
}

bool SetScenarioOption(SimScenarioOptions* options, const std::string& key,
                       const std::string& value, std::string* error) {
  for (const Field& f : Fields()) {
    if (f.key != key) continue;
    SimScenarioOptions copy = *options;
    if (!f.set(&copy, value)) {
      if (error) *error = "option '" + key + "': cannot read '" + value + "' as its value";
      return false;
    }
    *options = copy;
    return true;
  }
  if (error) *error = "unknown option '" + key + "' (--list shows the keys)";
  return false;
}

std::string DescribeScenarioOptions(const SimScenarioOptions& options) {
  std::ostringstream out;
  out << "scenario=" << options.scenario;
  for (const Field& f : Fields()) out << " " << f.key << "=" << f.get(options);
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
