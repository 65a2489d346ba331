#ifndef FREEDOG_DATASETS_SIM_SIMULATION_H_
#define FREEDOG_DATASETS_SIM_SIMULATION_H_

#include <cstdint>
#include <functional>
#include <string>

#include "datasets/dataset.h"
#include "datasets/sim/sim_scenario_options.h"
#include "kinematics/robot_model.h"

namespace freedog {

// Figures of one simulated run, for the user and for tests.
struct SimSummary {
  int steps_planned = 0;
  int steps_completed = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;        // sim_time / wall_time
  double distance_m = 0.0;              // horizontal displacement of the body, start to end
  double planned_distance_m = 0.0;      // what the motion planned (BodyMotion::planned_distance_m)
  double lateral_drift_m = 0.0;         // final body y (the walk is planned along x)
  double nominal_height_m = 0.0;        // planned body height
  double max_height_deviation_m = 0.0;  // max |z - nominal| over the run
  double max_tilt_rad = 0.0;            // max roll or pitch of the body
  bool body_touched_ground = false;     // a fall
  Eigen::VectorXd slip_m;               // cumulative sliding distance per foot (contact_truth.h)
  double mean_slip_per_step_m = 0.0;    // total sliding / steps completed
  // Per stance phase (truth/stances.csv): mean sliding and rolled distance of the contact
  // point, and the number of slip events (stances sliding more than 2 mm).
  double mean_stance_slide_m = 0.0;
  double mean_stance_roll_m = 0.0;
  int stances = 0;
  int slip_events = 0;
  // Share of the touchdowns that landed on a slippery mat (terrain "slippery").
  double mat_coverage = 0.0;
  // Horizontal displacement of each stance foot centre from touchdown to lift-off (or to the
  // end of the run), rolling and slip together, averaged over stance phases.
  double mean_stance_foot_motion_m = 0.0;
  double max_stance_foot_motion_m = 0.0;
  int ik_failures = 0;
  // Camera (0 without one): rows of cam0/frames.csv, how many of them are re-delivered
  // stale frames (§5.2.3 fault), and the wall time spent rendering images and encoding
  // them to PNG files (SimOutputOptions::frame_dir).
  int camera_frames = 0;
  int stale_frames = 0;
  double render_time_s = 0.0;
  double render_ms_per_frame = 0.0;  // per rendered (fresh) frame
  double image_write_time_s = 0.0;

  // One paragraph with the figures above.
  std::string BriefReport() const;
};

struct SimResult {
  Dataset dataset;
  SimSummary summary;
};

// Where the rendered images go.
struct SimOutputOptions {
  // Empty: images stay in memory (FrameImage::pixels), fine for short runs. Otherwise each
  // image is written as a PNG to this existing folder when rendered (FrameImage::source_png
  // then points there), which keeps memory flat on long runs at 30 fps; WriteDataset
  // copies the files.
  std::string frame_dir;
};

// Called now and then with the simulated time and the total (for progress output).
using SimProgressCallback = std::function<void(double sim_time_s, double total_s)>;

// Runs the scenario described by `options` with random seed `seed` on `robot`:
// MuJoCo physics at options.physics.timestep_s with the joint PD in the loop, joint targets
// from the crawl gait at command_rate_hz, and the sensor models sampling the state.
// Returns the dataset (joints.csv at the command rate from the encoder model; imu.csv,
// feet.csv, mocap.csv; truth/ with the body state and contacts at truth_rate_hz and the true
// sensor parameters in truth/calibration.yaml's noise map) and the run's summary. Throws
// std::invalid_argument for invalid options. Deterministic: the same robot, options and seed
// give the same dataset bit for bit.
//
// With a camera (options.camera != "none"): frames exposed at camera_options.rate_hz, each
// rendered (CameraRenderer, MakeSimScene) from the camera pose T_w_b(t_exposure) * T_b_c
// (body pose interpolated between physics steps, T_b_c of the robot model), stamped
// t_exposure - td + jitter, received at t_arrival_ns, with the §5.2.3 re-deliveries
// (ScheduleCameraFrames); calibration.yaml holds the nominal (perturbed) intrinsics, T_b_c
// and td, truth/calibration.yaml the true ones. motion "stills" returns
// MakeChessboardIntrinsicsDataset instead, motion "markers" MarkerBoxesScenario::MakeDataset
// (both seeded by `seed`).
SimResult RunSimulation(const RobotModel& robot, const SimScenarioOptions& options, uint64_t seed,
                        const SimProgressCallback& progress = {}, const SimOutputOptions& output = {});

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_SIMULATION_H_
