#ifndef FREEDOG_DATASETS_SIM_SIM_SCENARIO_OPTIONS_H_
#define FREEDOG_DATASETS_SIM_SIM_SCENARIO_OPTIONS_H_

#include <string>
#include <vector>

#include "datasets/options_io.h"
#include "datasets/sim/body_oscillation.h"
#include "datasets/sim/chessboard_scenario.h"
#include "datasets/sim/crawl_gait.h"
#include "datasets/sim/foot_force_model.h"
#include "datasets/sim/heading_controller.h"
#include "datasets/sim/imu_model.h"
#include "datasets/sim/joint_encoder_model.h"
#include "datasets/sim/marker_scenario.h"
#include "datasets/sim/mjcf_builder.h"
#include "datasets/sim/mocap_model.h"
#include "datasets/sim/pure_pursuit_steering.h"
#include "datasets/sim/robot_variation.h"
#include "datasets/sim/sim_camera_options.h"
#include "datasets/sim/sim_scene.h"
#include "datasets/sim/terrain.h"
#include "datasets/sim/trot_gait.h"

namespace freedog {

// Everything that defines a simulated dataset besides the seed. A named scenario is a
// preset of these options (ScenarioPreset); freedog-sim's --set key=value edits single
// fields by the keys listed by ScenarioOptionKeys.
struct SimScenarioOptions {
  // Scenario name written to dataset.yaml.
  std::string scenario = "walk_straight";
  MjcfOptions physics;
  // The ground besides the flat floor: slippery mats or a rough height field (terrain.h).
  TerrainOptions terrain;
  // How the simulated robot differs from the description (robot_variation.h): link lengths,
  // foot radii, masses, payload, encoder zeros, backlash, friction, start pose, drawn from
  // the seed. The controller and the estimators keep the description. Keys physics.variation
  // (the scale; 0 the nominal robot) and variation.*.
  RobotVariationOptions variation;
  // What the robot does: "crawl" (the crawl gait, options in `gait`), "trot" (the trot,
  // options in `trot`), "oscillation" (stands and moves its body, options in `oscillation`),
  // "stills" (no physics: the chessboard intrinsics stills of chessboard_scenario.h,
  // options in `stills`, seeded by the run's seed) or "markers" (no physics: the rendered
  // marker boxes of marker_scenario.h, options in `markers`, seeded by the run's seed).
  std::string motion = "crawl";
  // Before the trot: "none", or "oscillation" (standing, the body moves as `oscillation`
  // says, and the trot sets off from where it ends: the calibration wiggle of §5.2.2, which
  // rolls and pitches the body camera as walking does not).
  std::string prelude = "none";
  CrawlGaitOptions gait;
  TrotGaitOptions trot;
  BodyOscillationOptions oscillation;
  ChessboardScenarioOptions stills;
  MarkerBoxesOptions markers;
  // Steering of the crawl and the trot: "heading" (hold the straight line along W's x axis,
  // heading_controller.h, on the mocap pose the host receives), "none" (open loop: the
  // trot's turn_rate as planned) or "line" (the trot only, §3.3: pure pursuit of the scene's
  // painted line, or of the marker course, on the true body pose). At the command rate.
  // Motions without steps ignore it.
  std::string steering = "heading";
  PurePursuitOptions pursuit;
  HeadingControllerOptions heading;
  JointEncoderOptions encoders;
  ImuOptions imu;
  FootForceOptions foot_force;
  MocapOptions mocap;
  // Rate of the high-level commands (joint targets) and of joints.csv / feet.csv [Hz]: the
  // host talks to LittleDog at 100 Hz (docs/littledog.md). Must divide the physics rate.
  double command_rate_hz = 100.0;
  // Rate of truth/body.csv and truth/contacts.csv [Hz]; must divide the physics rate.
  // 1 kHz is the physics rate itself.
  double truth_rate_hz = 1000.0;
  // Camera in the loop: "none", or the preset whose values camera_options holds ("usb",
  // "firewire"; SetScenarioOption(options, "camera", name) loads a preset, and the
  // camera.* keys then edit single values).
  std::string camera = "none";
  SimCameraOptions camera_options;
  // What the camera sees.
  SimSceneOptions scene;
  // Track the scene's chessboard with motion capture too (object "chessboard", the board
  // frame of RenderChessboard), as the extrinsic calibration rig of §5.2.2.
  bool mocap_chessboard = false;

  // The option keys (--set, freedog-sim --list) over the fields above, for
  // datasets/options_io.h; defined in sim_scenario_options.cc, the only place that uses it.
  template <typename Visitor>
  void VisitFields(Visitor& v);

  bool IsValid(std::string* error) const;
};

// Loads camera preset `name` ("none", "usb", "firewire") into options->camera and
// camera_options. False with a message listing the presets for an unknown name.
bool SetCameraPreset(SimScenarioOptions* options, const std::string& name, std::string* error);

// Names of the scenarios ScenarioPreset knows.
std::vector<std::string> ScenarioNames();
// The options of a named scenario. Throws std::invalid_argument for an unknown name (the
// message lists the known ones).
SimScenarioOptions ScenarioPreset(const std::string& name);

// One settable option: its key (e.g. "friction", "imu.gyro_noise_density"), its current
// value as text and what it does.
using ScenarioOptionKey = OptionKey;
std::vector<ScenarioOptionKey> ScenarioOptionKeys(const SimScenarioOptions& options);

// Applies settings (from a YAML file or --set texts; later ones win); throws OptionsError
// naming the setting's source for an unknown key or a bad value, leaving *options unchanged.
// Range checks are IsValid's job.
void ApplyScenarioOptions(const OptionSettings& settings, SimScenarioOptions* options);
// Sets one option from text. Returns false with a message naming the key (unknown key,
// malformed number) and leaves `options` unchanged.
bool SetScenarioOption(SimScenarioOptions* options, const std::string& key, const std::string& value,
                       std::string* error);

// "key=value key=value ...": the effective options, for dataset.yaml's notes.
std::string DescribeScenarioOptions(const SimScenarioOptions& options);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_SIM_SCENARIO_OPTIONS_H_
