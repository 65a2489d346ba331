#include "datasets/sim/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <glog/logging.h>

#include "datasets/sim/body_oscillation.h"
#include "datasets/sim/contact_truth.h"
#include "datasets/sim/crawl_gait.h"
#include "datasets/sim/foot_force_model.h"
#include "datasets/sim/heading_controller.h"
#include "datasets/sim/imu_increments.h"
#include "datasets/sim/imu_model.h"
#include "datasets/sim/joint_encoder_model.h"
#include "datasets/sim/marker_course.h"
#include "datasets/sim/marker_scenario.h"
#include "datasets/sim/mocap_model.h"
#include "datasets/sim/motion_sequence.h"
#include "datasets/sim/mujoco_robot.h"
#include "datasets/sim/pure_pursuit_steering.h"
#include "datasets/sim/robot_variation.h"
#include "datasets/sim/sim_camera.h"
#include "datasets/sim/sim_scene.h"
#include "datasets/sim/trot_gait.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/urdf_writer.h"

namespace freedog {
namespace {

int StepsPer(double rate_hz, double timestep_s) {
  return static_cast<int>(std::lround(1.0 / (rate_hz * timestep_s)));
}

StoredTransform Stored(const Rigid3d& T) {
  StoredTransform s;
  s.translation = T.t;
  s.rotation = T.q.normalized();
  return s;
}

// The noise figures of the sensor models, under the names estimators look for.
std::map<std::string, double> NominalNoise(const SimScenarioOptions& o) {
  return {
      {"gyro_noise_density", o.imu.gyro_noise_density},
      {"gyro_bias_random_walk", o.imu.gyro_bias_random_walk},
      {"accel_noise_density", o.imu.accel_noise_density},
      {"accel_bias_random_walk", o.imu.accel_bias_random_walk},
      {"imu_orientation_yaw_random_walk", o.imu.orientation_yaw_random_walk},
      {"imu_orientation_tilt_sigma", o.imu.orientation_tilt_sigma},
      {"encoder_resolution", o.encoders.resolution_rad},
      {"encoder_backlash", o.encoders.backlash_rad},
      {"joint_torque_sigma", o.encoders.torque_sigma_nm},
      {"foot_force_noise_sigma", o.foot_force.noise_sigma_n},
      {"mocap_position_sigma", o.mocap.position_sigma_m},
      {"mocap_orientation_sigma", o.mocap.orientation_sigma_rad},
  };
}

// dataset.yaml, calibration.yaml and the names: everything but the streams.
void FillDatasetHeader(const RobotModel& robot, const SimScenarioOptions& options, uint64_t seed, double dt,
                       Dataset* ds) {
  ds->info.robot = robot.name();
  ds->info.scenario = options.scenario;
  ds->info.seed = seed;
  ds->info.rates_hz = {{"joints", options.command_rate_hz}, {"imu", options.imu.rate_hz},
                       {"feet", options.command_rate_hz},   {"mocap", options.mocap.rate_hz},
                       {"truth", options.truth_rate_hz},    {"physics", 1.0 / dt}};
  // The effective options travel with the data.
  ds->info.notes =
      "freedog-sim (MuJoCo " + std::string(mj_versionString()) + "); " + DescribeScenarioOptions(options);
  ds->calibration.T_b_i = Stored(robot.T_b_i());
  ds->calibration.noise = NominalNoise(options);
  ds->joint_names = robot.joint_names();
  ds->foot_names = robot.foot_names();
}

// truth/calibration.yaml: the nominal calibration plus the parameters the sensor models
// actually drew (per-joint backlash, initial IMU biases, foot-sensor gains and offsets).
Calibration TrueSensorParameters(const RobotModel& robot, const Calibration& nominal,
                                 const JointEncoderModel& encoders, const ImuModel& imu,
                                 const FootForceModel& foot_force) {
  Calibration truth = nominal;
  for (int j = 0; j < robot.num_joints(); ++j)
    truth.noise["backlash_" + robot.joint_names()[j]] = encoders.backlash_rad()[j];
  const char* axis[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    truth.noise[std::string("gyro_bias_initial_") + axis[k]] = imu.gyro_bias()[k];
    truth.noise[std::string("accel_bias_initial_") + axis[k]] = imu.accel_bias()[k];
  }
  for (int f = 0; f < robot.num_legs(); ++f) {
    truth.noise["foot_force_gain_" + robot.foot_names()[f]] = foot_force.gain()[f];
    truth.noise["foot_force_offset_initial_" + robot.foot_names()[f]] = foot_force.offset_n()[f];
  }
  return truth;
}

// The comment of truth/robot.urdf; the description's file name only, so that the dataset
// does not depend on where the source tree is.
std::string VariedRobotComment(const RobotModel& robot, const SimScenarioOptions& options, uint64_t seed) {
  char scale[32];
  std::snprintf(scale, sizeof(scale), "%g", options.variation.scale);
  return "  The robot freedog-sim simulated for seed " + std::to_string(seed) + ": " +
         std::filesystem::path(robot.source()).filename().string() +
         " with the numbers datasets/sim/robot_variation.h drew at scale " + scale +
         " (physics.variation).\n  Load it with RobotModel::FromUrdfFile to run an estimator on the true "
         "robot.";
}

double Tilt(const Eigen::Quaterniond& q_w_b) {
  // Angle between the body's z axis and the vertical: covers roll and pitch alike.
  const double c = std::clamp((q_w_b * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0);
  return std::acos(c);
}

}  // namespace

std::string SimSummary::BriefReport() const {
  std::ostringstream out;
  char line[384];
  std::snprintf(line, sizeof(line),
                "steps %d/%d, %.1f s simulated in %.2f s (%.0fx real time), distance %.3f m, "
                "lateral drift %.3f m, max height deviation %.4f m, max tilt %.3f rad, ",
                steps_completed, steps_planned, sim_time_s, wall_time_s, real_time_factor, distance_m,
                lateral_drift_m, max_height_deviation_m, max_tilt_rad);
  out << line;
  std::snprintf(line, sizeof(line),
                "%d stances sliding %.2f mm and rolling %.2f mm mean, %d slip events (> 2 mm), "
                "stance foot motion %.4f m mean %.4f m max, %s, %d IK failures",
                stances, 1e3 * mean_stance_slide_m, 1e3 * mean_stance_roll_m, slip_events,
                mean_stance_foot_motion_m, max_stance_foot_motion_m,
                body_touched_ground ? "FELL (body touched the ground)" : "no fall", ik_failures);
  out << line;
  if (mat_coverage > 0.0) {
    std::snprintf(line, sizeof(line), ", %.0f %% of touchdowns on slippery mats", 100.0 * mat_coverage);
    out << line;
  }
  if (camera_frames > 0) {
    std::snprintf(line, sizeof(line), ", camera %d frames (%d re-delivered), %.1f ms per rendered frame",
                  camera_frames, stale_frames, render_ms_per_frame);
    out << line;
  }
  return out.str();
}

namespace {

// motion "stills": the chessboard intrinsics stills, no physics.
SimResult RunStills(const SimScenarioOptions& options, uint64_t seed) {
  const auto wall_start = std::chrono::steady_clock::now();
  ChessboardScenarioOptions stills = options.stills;
  stills.seed = seed;
  SimResult result;
  result.dataset = MakeChessboardIntrinsicsDataset(stills);
  result.dataset.info.notes += " freedog-sim; " + DescribeScenarioOptions(options);
  SimSummary& summary = result.summary;
  summary.camera_frames = static_cast<int>(result.dataset.frames.size());
  summary.sim_time_s = result.dataset.frames.empty() ? 0.0 : result.dataset.frames.back().t_ns * 1e-9;
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  summary.slip_m = Eigen::VectorXd::Zero(4);
  return result;
}

// motion "markers": the marker_boxes frames, no physics.
SimResult RunMarkers(const SimScenarioOptions& options, uint64_t seed, const SimOutputOptions& output) {
  const auto wall_start = std::chrono::steady_clock::now();
  MarkerBoxesOptions markers = options.markers;
  markers.seed = seed;
  SimResult result;
  result.dataset = MarkerBoxesScenario(markers).MakeDataset(output.frame_dir);
  result.dataset.info.notes += " freedog-sim; " + DescribeScenarioOptions(options);
  SimSummary& summary = result.summary;
  summary.camera_frames = static_cast<int>(result.dataset.frames.size());
  summary.sim_time_s = result.dataset.frames.empty() ? 0.0 : result.dataset.frames.back().t_ns * 1e-9;
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  summary.slip_m = Eigen::VectorXd::Zero(4);
  return result;
}

}  // namespace

SimResult RunSimulation(const RobotModel& robot, const SimScenarioOptions& options, uint64_t seed,
                        const SimProgressCallback& progress, const SimOutputOptions& output) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (options.motion == "stills") return RunStills(options, seed);
  if (options.motion == "markers") return RunMarkers(options, seed, output);
  const auto wall_start = std::chrono::steady_clock::now();

  // The terrain's mats lie along the walk's foot tracks, from just ahead of the initial
  // stance's front feet.
  const std::vector<Eigen::Vector3d> stance = robot.NominalStanceFeet();
  std::vector<double> tracks_y;
  double front_x = 0.0;
  for (const Eigen::Vector3d& f : stance) {
    tracks_y.push_back(f.y());
    front_x = std::max(front_x, f.x());
  }
  const Terrain terrain(options.terrain, tracks_y, front_x + 0.03, front_x + 2.0, seed);
  // The robot as built differs from `robot`, its description (robot_variation.h); the
  // controller below (stance, balance, gait, IK) knows only the description, as on the real
  // robot.
  const RobotVariation variation = DrawRobotVariation(robot, options.physics, options.variation, seed);
  MujocoRobot sim(variation.robot, variation.physics, &terrain);
  const double dt = sim.timestep_s();
  const int64_t step_ns = std::llround(dt * 1e9);
  const double radius = robot.leg(0).foot_radius;
  const bool crawl = options.motion == "crawl";
  const bool trot = options.motion == "trot";
  const double foot_depth = crawl  ? options.gait.foot_depth_m
                            : trot ? options.trot.foot_depth_m
                                   : options.oscillation.foot_depth_m;
  const Eigen::VectorXd q0 = robot.NominalStanceJoints(foot_depth);
  const Eigen::Vector3d p0(0.0, 0.0, foot_depth + radius);

  // The centre of mass at the nominal stance, relative to the body, for the gait's balance:
  // the description's, all the controller knows.
  MujocoRobot described(robot, options.physics);
  described.SetState(p0, Eigen::Quaterniond::Identity(), q0);
  const Eigen::Vector3d com_offset_b = described.CentreOfMass() - described.BodyPosition();
  std::unique_ptr<BodyMotion> motion;
  if (crawl) {
    motion = std::make_unique<CrawlGait>(robot, options.gait, com_offset_b, &terrain);
  } else if (trot) {
    motion = std::make_unique<TrotGait>(robot, options.trot, com_offset_b);
    if (options.prelude == "oscillation") {
      // Stand where the trot sets off: its stance, its body position.
      BodyOscillationOptions wiggle = options.oscillation;
      wiggle.foot_depth_m = options.trot.foot_depth_m;
      wiggle.rest_offset_m = motion->initial_body_position().head<2>();
      motion = std::make_unique<MotionSequence>(std::make_unique<BodyOscillation>(robot, wiggle),
                                                std::move(motion));
    }
  } else {
    motion = std::make_unique<BodyOscillation>(robot, options.oscillation);
  }
  // Start 1 mm above the ground so that the feet settle onto it rather than out of it, where
  // the robot was put down (the planned pose give or take the variation's jitter). On uneven
  // ground the legs start where the plan puts the feet.
  const Eigen::VectorXd q_start = terrain.flat() ? q0 : JointTargetsForPlan(robot, motion->PlanAt(0.0), q0);
  sim.SetState(motion->initial_body_position() + Eigen::Vector3d(0, 0, 0.001) + variation.initial_offset_m,
               Eigen::Quaterniond(Eigen::AngleAxisd(variation.initial_yaw_rad, Eigen::Vector3d::UnitZ())),
               q_start);

  const int num_joints = robot.num_joints();
  const int num_feet = robot.num_legs();
  JointEncoderModel encoders(options.encoders, num_joints, seed);
  encoders.SetJointErrors(variation.VariedBacklash(encoders.backlash_rad(), options.encoders.backlash_rad),
                          variation.encoder_zero_offset_rad);
  ImuModel imu(options.imu, seed);
  FootForceModel foot_force(options.foot_force, num_feet, seed);
  MocapModel mocap(options.mocap, seed);
  ContactTruthOptions truth_options;
  truth_options.min_load_n = 0.25 * variation.robot.total_mass() * sim.Gravity().norm() / num_feet;
  ContactTruth contact_truth(robot.foot_names(), truth_options);

  SimResult result;
  Dataset& ds = result.dataset;
  FillDatasetHeader(robot, options, seed, dt, &ds);
  ds.truth.calibration = TrueSensorParameters(robot, ds.calibration, encoders, imu, foot_force);
  variation.AddToTruth(&*ds.truth.calibration);
  ds.truth.robot_urdf = WriteUrdf(variation.robot, VariedRobotComment(robot, options, seed));

  // The camera and what it sees; the scene is laid out from the camera pose at the start.
  std::unique_ptr<SimCamera> camera;
  const Rigid3d T_w_b0(Eigen::Quaterniond::Identity(), motion->initial_body_position());
  const bool has_camera = options.camera != "none";
  // The scene is laid out from the described mount (the same scene whatever the draw); the
  // camera looks through the true one (SimCameraOptions::mount_*).
  const Rigid3d T_b_c_described = has_camera || options.mocap_chessboard ? robot.T_b_c() : Rigid3d();
  const Rigid3d T_b_c =
      has_camera ? TrueCameraMount(T_b_c_described, options.camera_options, seed) : T_b_c_described;
  RenderScene scene = MakeSimScene(options.scene, T_w_b0 * T_b_c_described, seed);
  for (const SlipperyMat& mat : terrain.mats()) {
    // The mats show as glossy grey-blue sheets on the ground.
    RenderGroundPatch patch;
    const Eigen::Vector2d c = mat.centre, h = mat.half_size;
    patch.polygon_xy = {c + Eigen::Vector2d(-h.x(), -h.y()), c + Eigen::Vector2d(h.x(), -h.y()), c + h,
                        c + Eigen::Vector2d(-h.x(), h.y())};
    patch.color_bgr = Eigen::Vector3d(190, 170, 150);
    scene.patches.push_back(patch);
  }
  if (has_camera) {
    const PinholeRadtand intrinsics =
        SimCamera::IntrinsicsFor(options.camera_options.image_width, options.camera_options.image_height);
    camera = std::make_unique<SimCamera>(options.camera_options, intrinsics, T_b_c, scene,
                                         motion->duration_s(), seed, output.frame_dir);
    ds.info.rates_hz["cam0"] = options.camera_options.rate_hz;
    ds.calibration =
        NominalCameraCalibration(options.camera_options, intrinsics, T_b_c_described, seed, ds.calibration);
    ds.truth.calibration =
        TrueCameraCalibration(options.camera_options, intrinsics, T_b_c, *ds.truth.calibration);
  }
  // The chessboard rig of §5.2.2, tracked by motion capture as object "chessboard".
  std::unique_ptr<MocapModel> rig_mocap;
  Rigid3d T_w_board;
  if (options.mocap_chessboard) {
    rig_mocap = std::make_unique<MocapModel>(options.mocap, seed, "chessboard");
    T_w_board = scene.chessboards.at(0).T_w_board;
  }
  // The marker map: the true poses for scoring, the surveyed ones for the estimators.
  if (options.scene.kind == "markers") {
    const MarkerCourse course = MakeMarkerCourse(options.scene);
    ds.truth.markers = TrueMarkerMap(course);
    ds.markers = SurveyedMarkerMap(course, seed);
  }
  const std::vector<Eigen::Vector2d> line_w =
      options.steering == "line" ? SteeringCoursePoints(options.scene) : std::vector<Eigen::Vector2d>();
  double line_progress_m = 0.0;  // where on the (possibly self-retracing) course the robot is
  const double full_speed = options.trot.step_length_m / options.trot.cycle_duration_s;
  const bool hold_heading = options.steering == "heading" && (crawl || trot);
  HeadingController heading(options.heading);

  const int command_every = StepsPer(options.command_rate_hz, dt);
  const int imu_every = StepsPer(options.imu.rate_hz, dt);
  const int truth_every = StepsPer(options.truth_rate_hz, dt);
  const int64_t total_steps = std::llround(motion->duration_s() / dt);
  const double total_s = total_steps * dt;

  SimSummary& summary = result.summary;
  summary.steps_planned = motion->steps_planned();
  summary.nominal_height_m = motion->initial_body_position().z();

  Eigen::VectorXd q_target = q_start;
  ImuIncrements imu_increments;
  imu_increments.set_gravity(sim.Gravity());
  std::vector<Eigen::Vector3d> force_sum(num_feet, Eigen::Vector3d::Zero());
  int force_count = 0;
  int64_t mocap_index = 0;
  MocapSample body_mocap;  // the newest mocap sample of the robot's body
  Eigen::Vector3d p_prev = sim.BodyPosition();
  Eigen::Quaterniond q_prev = sim.BodyOrientation();
  double t_prev = 0.0;
  double next_progress_s = 0.0;

  for (int64_t n = 0; n <= total_steps; ++n) {
    const double t = n * dt;
    const int64_t t_ns = n * step_ns;
    sim.Step1();  // positions, velocities, contacts at t
    imu_increments.Add(t, sim.ImuOrientation(), sim.ImuVelocity());

    const Eigen::Vector3d p_w_b = sim.BodyPosition();
    const Eigen::Quaterniond q_w_b = sim.BodyOrientation();
    if (n > 0) contact_truth.Update(sim, t_ns, dt);
    summary.max_height_deviation_m =
        std::max(summary.max_height_deviation_m, std::abs(p_w_b.z() - summary.nominal_height_m));
    summary.max_tilt_rad = std::max(summary.max_tilt_rad, Tilt(q_w_b));
    summary.body_touched_ground = summary.body_touched_ground || sim.BodyTouchesGround();

    if (n % truth_every == 0) {
      BodyStateSample body;
      body.t_ns = t_ns;
      body.p_w_b = p_w_b;
      body.q_w_b = q_w_b.w() < 0.0 ? Eigen::Quaterniond(-q_w_b.coeffs()) : q_w_b;
      body.v_w_b = sim.BodyLinearVelocity();
      body.w_b = sim.BodyAngularVelocity();
      ds.truth.body.push_back(body);
      ContactSample contact;
      contact.t_ns = t_ns;
      contact.contact = contact_truth.contact();
      contact.slip_m = contact_truth.slip_m();
      contact.roll_m = contact_truth.roll_m();
      ds.truth.contacts.push_back(contact);
    }

    // Mocap frames fall between physics steps: interpolate the pose to the frame time.
    while (true) {
      const int64_t frame_ns = std::llround(mocap_index * 1e9 / options.mocap.rate_hz);
      if (frame_ns > t_ns) break;
      const double frame_t = frame_ns * 1e-9;
      const double s = t > t_prev ? std::clamp((frame_t - t_prev) / (t - t_prev), 0.0, 1.0) : 1.0;
      const Eigen::Vector3d p = p_prev + s * (p_w_b - p_prev);
      const Eigen::Quaterniond q = q_prev.slerp(s, q_w_b);
      ds.mocap.push_back(mocap.Measure(frame_ns, p, q));
      heading.AddMocap(ds.mocap.back());
      body_mocap = ds.mocap.back();
      if (rig_mocap) ds.mocap.push_back(rig_mocap->Measure(frame_ns, T_w_board.t, T_w_board.q));
      ++mocap_index;
    }
    if (camera) camera->Capture(std::llround(t_prev * 1e9), p_prev, q_prev, t_ns, p_w_b, q_w_b);
    p_prev = p_w_b;
    q_prev = q_w_b;
    t_prev = t;

    if (n % command_every == 0) {
      JointSample joints;
      joints.t_ns = t_ns;
      // The torques are those of the previous physics step (Step2 computes this step's):
      // the load that decides the backlash side, 1 ms old.
      joints.q = encoders.Measure(sim.JointAngles(), sim.ActuatorTorques(), command_every * dt);
      if (options.encoders.report_torque) joints.tau = encoders.MeasureTorque(sim.ActuatorTorques());
      ds.joints.push_back(joints);
      // Line following (§3.3): the steering scalar from the line ahead of the true pose.
      if (!line_w.empty()) {
        motion->SetTurnRate(
            t, PurePursuitTurnRate(line_w, p_w_b, q_w_b, full_speed, options.pursuit, &line_progress_m));
      }
      if (hold_heading) motion->SetTurnRate(t, heading.TurnRate(t_ns));
      if (crawl && options.gait.measured_feet && !ds.mocap.empty()) {
        // The host's view of its feet: the newest mocap pose of the body and the encoders.
        const Rigid3d T_w_b(body_mocap.q, body_mocap.p);
        std::vector<Eigen::Vector3d> feet_w;
        for (const Eigen::Vector3d& p_b_f : FootPositions<double>(robot, joints.q))
          feet_w.push_back(T_w_b * p_b_f);
        motion->SetMeasuredFeet(t, feet_w);
      }
      // The host's 100 Hz command: held by the servos until the next one.
      q_target = JointTargetsForPlan(robot, motion->PlanAt(t), q_target, &summary.ik_failures);
      sim.SetJointTargets(q_target);
    }

    sim.Step2();  // forces and accelerations at t; state advances to t + dt

    if (n % imu_every == 0) {
      // The sensor reports the mean over its sample interval (t - 1/rate, t] (its
      // anti-aliasing filter), which also keeps the 1 kHz contact impacts out of the 100 Hz
      // samples. The first sample, with no interval behind it, reads MuJoCo's sensors.
      const bool mean = imu_increments.has_interval();
      ds.imu.push_back(imu.Measure(t_ns, mean ? imu_increments.mean_rate() : sim.ImuAngularVelocity(),
                                   mean ? imu_increments.mean_specific_force() : sim.ImuSpecificForce(),
                                   sim.ImuOrientation()));
      imu_increments.Reset();
    }
    const std::vector<FootContactState> contacts = sim.FootContacts();
    for (int f = 0; f < num_feet; ++f) force_sum[f] += contacts[f].force_w;
    ++force_count;
    if (n % command_every == 0) {
      std::vector<Eigen::Vector3d> mean_force(num_feet);
      for (int f = 0; f < num_feet; ++f) mean_force[f] = force_sum[f] / force_count;
      FootForceSample feet;
      feet.t_ns = t_ns;
      feet.force = foot_force.Measure(mean_force, sim.LowerLegAxes(), command_every * dt);
      ds.feet.push_back(feet);
      for (Eigen::Vector3d& f : force_sum) f.setZero();
      force_count = 0;
    }

    if (progress && t >= next_progress_s) {
      progress(t, total_s);
      next_progress_s += 1.0;
    }
  }

  const Eigen::Vector3d p_end = ds.truth.body.back().p_w_b;
  const Eigen::Vector3d p_start = ds.truth.body.front().p_w_b;
  // A fall invalidates the run: no step counts as completed then.
  summary.steps_completed = summary.body_touched_ground ? 0 : motion->StepsCompletedAt(total_s);
  summary.sim_time_s = total_s;
  summary.distance_m = (p_end - p_start).head<2>().norm();
  summary.planned_distance_m = motion->planned_distance_m();
  if (camera) {
    camera->Finish(&ds);
    summary.camera_frames = static_cast<int>(ds.frames.size());
    summary.stale_frames = summary.camera_frames - camera->num_rendered();
    summary.render_time_s = camera->render_time_s();
    summary.image_write_time_s = camera->write_time_s();
    summary.render_ms_per_frame =
        camera->num_rendered() > 0 ? 1e3 * camera->render_time_s() / camera->num_rendered() : 0.0;
  }
  summary.lateral_drift_m = p_end.y() - p_start.y();
  contact_truth.Finish();
  // The stance phases (contact gaps bridged) decide the truth contact flags, so that a foot
  // chattering on the ground while it unloads stays one stance.
  for (ContactSample& c : ds.truth.contacts) {
    for (int f = 0; f < num_feet; ++f) c.contact[f] = contact_truth.InStance(f, c.t_ns);
  }
  ds.truth.stances = contact_truth.stances();
  summary.slip_m = contact_truth.slip_m();
  summary.mean_slip_per_step_m =
      summary.steps_completed > 0 ? summary.slip_m.sum() / summary.steps_completed : 0.0;
  summary.mean_stance_foot_motion_m = contact_truth.mean_stance_motion_m();
  summary.max_stance_foot_motion_m = contact_truth.max_stance_motion_m();
  summary.mean_stance_slide_m = contact_truth.mean_stance_slide_m();
  summary.mean_stance_roll_m = contact_truth.mean_stance_roll_m();
  summary.stances = static_cast<int>(contact_truth.stances().size());
  summary.slip_events = contact_truth.slip_events();
  summary.mat_coverage = terrain.MatCoverage(contact_truth.touchdowns());
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  summary.real_time_factor = summary.wall_time_s > 0.0 ? total_s / summary.wall_time_s : 0.0;
  if (progress) progress(total_s, total_s);
  LOG(INFO) << "RunSimulation " << options.scenario << " seed " << seed << ": " << summary.BriefReport();
  return result;
}

}  // namespace freedog
