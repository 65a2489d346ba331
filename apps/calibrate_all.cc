// freedog-calibrate all: the whole camera calibration of §5.2.2–5.2.3 in one run, from three
// recordings told apart by what they hold: chessboard stills (intrinsics), a wiggle in front
// of a mocap-tracked chessboard rig (extrinsics) and a sway over planted feet in front of a
// board on a stand (latency). Intrinsics first, the extrinsic joint refinement with them, then
// the latency refinement with both; one calibration.yaml with every value's 1σ (its `sigma`
// map), a Markdown report and two figures.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "apps/calibrate_cli.h"
#include "datasets/atomic_file.h"
#include "datasets/calibration.h"
#include "datasets/dataset.h"
#include "datasets/dataset_error.h"
#include "estimation/calibration/extrinsic_calibration.h"
#include "estimation/calibration/extrinsic_refinement.h"
#include "estimation/calibration/latency_calibration.h"
#include "estimation/evaluation/line_plot.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/robot_model.h"
#include "vision/camera_model.h"
#include "vision/intrinsic_calibration.h"

namespace freedog::calibrate_cli {
namespace {

namespace fs = std::filesystem;

constexpr char kAllHelp[] =
    R"(--dataset (three times, any order): the recordings, told apart by their content:
  a mocap "chessboard" object and a body turning (> 0.01 rad RMS) -> extrinsics (a wiggle,
                                                like wiggle_extrinsic)
  else the feet's centroid sways (>= 3 mm RMS)  -> latency (like sway_latency)
  else                                          -> intrinsics (chessboard stills, like
                                                chessboard_intrinsics)
1. intrinsics: the stills' board (--intrinsics-board, --intrinsics-square: 9x6, 25 mm) by
   cv::calibrateCamera, 1 sigma from its standard deviations;
2. extrinsics: the joint refinement over every corner (T_b_c, td, rig offset free) with those
   intrinsics, as `freedog-calibrate extrinsics --intrinsics` runs it;
3. latency: the thesis' phase offset, then the refinement with td free, with the intrinsics
   and the T_b_c of steps 1 and 2.
Writes into --out: calibration.yaml (the dataset schema: camera intrinsics, T_b_c, td_s from
the latency step, the IMU and noise figures of the extrinsics dataset's calibration.yaml, and
a sigma map with every calibrated value's 1 sigma), report.md, reprojection.png (per-frame
RMS of the extrinsic refinement), T_b_c_frames.png (the thesis' per-frame T_b_c about the
joint answer, RANSAC inliers apart) and latency.png (the thesis' Fig. 5.5). Nothing is
written when a step fails.
)";

enum class Role { kIntrinsics, kExtrinsics, kLatency };

const char* RoleName(Role role) {
  return role == Role::kIntrinsics ? "intrinsics" : role == Role::kExtrinsics ? "extrinsics" : "latency";
}

// RMS of the feet's centroid about its mean in the body frame [m]; 0 without the robot's
// joints.
double SwayRms(const Dataset& dataset, const RobotModel& robot) {
  try {
    return RmsAboutMean(FootCentroids(dataset, robot));
  } catch (const LatencyCalibrationError&) {
    return 0.0;
  }
}

// RMS angle of the body's mocap orientation about its mean [rad] (0 without body mocap).
double BodyTurnRms(const Dataset& dataset) {
  std::vector<Rigid3d> poses;
  for (const MocapSample& m : dataset.mocap) {
    if (m.object == kMocapBodyObject) poses.push_back(Rigid3d(m.q.normalized(), m.p));
  }
  return RotationSpread(poses).norm();
}

// A wiggle turns the body (wiggle_extrinsic: ~0.05 rad RMS) in front of a tracked board; a
// sway moves it over its feet without a tracked board; stills keep it still (the board, also
// tracked in freedog-sim's stills, moves instead).
Role Classify(const Dataset& dataset, const RobotModel& robot) {
  bool tracked_board = false;
  for (const MocapSample& m : dataset.mocap) tracked_board = tracked_board || m.object == "chessboard";
  if (tracked_board && BodyTurnRms(dataset) > 0.01) return Role::kExtrinsics;
  return SwayRms(dataset, robot) >= LatencyCurveOptions().min_sway_rms_m ? Role::kLatency : Role::kIntrinsics;
}

std::string PlusMinus(double value, double sigma, double scale, int digits) {
  return Fixed(value * scale, digits) + " ± " + Fixed(sigma * scale, digits);
}

}  // namespace

int RunAll(const AllArgs& args) {
  const auto t0 = std::chrono::steady_clock::now();
  const RobotModel robot = RobotModel::LittleDog();
  std::map<Role, std::string> paths;
  std::map<Role, Dataset> datasets;
  for (const std::string& path : args.datasets) {
    Dataset dataset = ReadDatasetForCalibration(path);
    const Role role = Classify(dataset, robot);
    if (paths.count(role)) {
      throw UserError{"datasets '" + paths[role] + "' and '" + path + "' are both " + RoleName(role) +
                      " recordings; give one of each (stills, a wiggle with a mocap-tracked board, a sway)"};
    }
    paths[role] = path;
    datasets[role] = std::move(dataset);
    if (!args.quiet) std::cerr << "all: " << path << " -> " << RoleName(role) << "\n";
  }
  for (Role role : {Role::kIntrinsics, Role::kExtrinsics, Role::kLatency}) {
    if (!paths.count(role)) {
      throw UserError{std::string("no ") + RoleName(role) + " recording among the datasets (" +
                      (role == Role::kIntrinsics ? "chessboard stills, like freedog-sim chessboard_intrinsics"
                       : role == Role::kExtrinsics
                           ? "a wiggle with a mocap 'chessboard' object, like wiggle_extrinsic"
                           : "a sway over planted feet, like sway_latency") +
                      ")"};
    }
  }

  // 1. Intrinsics.
  IntrinsicCalibrationOptions intrinsic_options;
  ParseBoard(args.intrinsics_board, &intrinsic_options.board.cols, &intrinsic_options.board.rows);
  intrinsic_options.board.square_size = args.intrinsics_square;
  std::vector<CalibrationImage> images;
  for (const FrameImage& frame : datasets[Role::kIntrinsics].frame_images) {
    CalibrationImage image;
    image.name = fs::path(frame.source_png).filename().string();
    image.image = frame.pixels.empty() ? cv::imread(frame.source_png, cv::IMREAD_COLOR) : frame.pixels;
    if (image.image.empty()) throw UserError{"cannot read image '" + frame.source_png + "'"};
    images.push_back(std::move(image));
  }
  IntrinsicCalibrationResult intrinsics;
  try {
    intrinsics = CalibrateIntrinsics(images, intrinsic_options);
  } catch (const CalibrationError& e) {
    throw UserError{"intrinsics (" + paths[Role::kIntrinsics] + "): " + e.what()};
  }
  if (!args.quiet) {
    std::cerr << "  intrinsics: " << intrinsics.NumGoodViews() << " views, RMS "
              << Fixed(intrinsics.rms_reprojection_error_px, 3) << " px, fx "
              << PlusMinus(intrinsics.camera.fx, intrinsics.camera_sigma.fx, 1.0, 2) << " px\n";
  }
  const CameraIntrinsics camera =
      ToIntrinsics(intrinsics.camera, intrinsics.image_width, intrinsics.image_height);

  // 2. Extrinsics (and a first td) with those intrinsics.
  Dataset& wiggle = datasets[Role::kExtrinsics];
  if (wiggle.calibration.camera && (wiggle.calibration.camera->image_width != camera.image_width ||
                                    wiggle.calibration.camera->image_height != camera.image_height)) {
    throw UserError{"the stills (" + std::to_string(camera.image_width) + "x" +
                    std::to_string(camera.image_height) + ") and the wiggle (" +
                    std::to_string(wiggle.calibration.camera->image_width) + "x" +
                    std::to_string(wiggle.calibration.camera->image_height) + ") are not of one camera"};
  }
  if (!wiggle.calibration.td_s)
    throw UserError{"extrinsics (" + paths[Role::kExtrinsics] +
                    "): calibration.yaml has no camera td_s to start from"};
  wiggle.calibration.camera = camera;
  ExtrinsicFrameOptions frame_options;
  if (!args.board.empty()) ParseBoard(args.board, &frame_options.board.cols, &frame_options.board.rows);
  frame_options.board.square_size = BoardSquare(args.square, wiggle);
  ExtrinsicRefinementResult extrinsic;
  std::vector<ExtrinsicFrame> frames;
  std::vector<int> ransac_inliers;
  try {
    frames = CollectExtrinsicFrames(wiggle, frame_options);
    ExtrinsicRefinementInput input = RefinementInputFromDataset(wiggle, frame_options);
    ransac_inliers = InitializeJointRefinement(frames, ExtrinsicRansacOptions(), &input);
    extrinsic =
        RefineExtrinsicJointly(frames, input, ExtrinsicRefinementOptions(), [&](const std::string& line) {
          if (!args.quiet) std::cerr << "  extrinsics " << line << "\n";
        });
  } catch (const ExtrinsicCalibrationError& e) {
    throw UserError{"extrinsics (" + paths[Role::kExtrinsics] + "): " + e.what()};
  }
  if (!extrinsic.covariance_ok)
    throw UserError{"extrinsics (" + paths[Role::kExtrinsics] +
                    "): T_b_c and td are not determined by this motion"};

  // 3. Latency with both.
  Dataset& sway = datasets[Role::kLatency];
  sway.calibration.camera = camera;
  sway.calibration.T_b_c = StoredTransform{extrinsic.T_b_c.t, extrinsic.T_b_c.q};
  LatencyCurveOptions curve_options;
  curve_options.board = frame_options.board;
  curve_options.board.square_size = BoardSquare(args.square, sway, frame_options.board.square_size);
  LatencyCurves curves;
  PhaseOffsetResult phase;
  ExtrinsicRefinementResult latency;
  try {
    curves = ComputeLatencyCurves(sway, robot, curve_options);
    phase = EstimatePhaseOffset(curves.image, curves.legs);
    ExtrinsicFrameOptions sway_frames = frame_options;
    sway_frames.board = curve_options.board;
    latency = RefineLatencyJointly(sway, phase.td_s, sway_frames, SwayRefinementOptions(),
                                   [&](const std::string& line) {
                                     if (!args.quiet) std::cerr << "  latency " << line << "\n";
                                   });
  } catch (const LatencyCalibrationError& e) {
    throw UserError{"latency (" + paths[Role::kLatency] + "): " + e.what()};
  } catch (const ExtrinsicCalibrationError& e) {
    throw UserError{"latency (" + paths[Role::kLatency] + "): " + e.what()};
  }
  if (!latency.covariance_ok || latency.td_sigma_s > args.max_td_sigma_s) {
    throw UserError{"latency (" + paths[Role::kLatency] + "): td is undetermined (1 sigma " +
                    Fixed(latency.td_sigma_s * 1e3, 2) + " ms)"};
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // calibration.yaml: the extrinsics dataset's, with the camera calibrated.
  Calibration out = wiggle.calibration;
  out.camera = camera;
  out.T_b_c = StoredTransform{extrinsic.T_b_c.t, extrinsic.T_b_c.q.normalized()};
  out.td_s = latency.td_s;
  out.sigma.clear();
  const PinholeRadtand& s = intrinsics.camera_sigma;
  for (const auto& [name, value] : std::vector<std::pair<std::string, double>>{{"fx", s.fx},
                                                                               {"fy", s.fy},
                                                                               {"cx", s.cx},
                                                                               {"cy", s.cy},
                                                                               {"k1", s.k1},
                                                                               {"k2", s.k2},
                                                                               {"p1", s.p1},
                                                                               {"p2", s.p2},
                                                                               {"k3", s.k3}}) {
    out.sigma[name] = value;
  }
  const char* axes[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    out.sigma[std::string("T_b_c_") + axes[i]] = extrinsic.T_b_c_sigma.translation[i];
    out.sigma[std::string("T_b_c_r") + axes[i]] = extrinsic.T_b_c_sigma.rotation[i];
  }
  out.sigma["td_s"] = latency.td_sigma_s;

  std::ostringstream report;
  report << "# freedog-calibrate all\n\n";
  report << "| step | dataset | result | 1σ |\n|---|---|---|---|\n";
  report << "| intrinsics | " << paths[Role::kIntrinsics] << " | fx " << Fixed(camera.fx, 2) << ", fy "
         << Fixed(camera.fy, 2) << ", cx " << Fixed(camera.cx, 2) << ", cy " << Fixed(camera.cy, 2) << " px ("
         << intrinsics.NumGoodViews() << " views, RMS " << Fixed(intrinsics.rms_reprojection_error_px, 3)
         << " px) | " << Fixed(s.fx, 2) << ", " << Fixed(s.fy, 2) << ", " << Fixed(s.cx, 2) << ", "
         << Fixed(s.cy, 2) << " px |\n";
  report << "| extrinsics | " << paths[Role::kExtrinsics] << " | T_b_c t = ["
         << Fixed(extrinsic.T_b_c.t.x(), 5) << ", " << Fixed(extrinsic.T_b_c.t.y(), 5) << ", "
         << Fixed(extrinsic.T_b_c.t.z(), 5) << "] m, td " << Fixed(extrinsic.td_s * 1e3, 3) << " ms ("
         << extrinsic.frames_used << " frames, RMS " << Fixed(extrinsic.rms_px, 3) << " px) | "
         << Fixed(extrinsic.T_b_c_sigma.translation.norm() * 1e3, 3) << " mm, "
         << Fixed(extrinsic.T_b_c_sigma.rotation.norm() * 180.0 / M_PI, 4) << "°, "
         << Fixed(extrinsic.td_sigma_s * 1e3, 3) << " ms |\n";
  report << "| latency | " << paths[Role::kLatency] << " | td " << Fixed(latency.td_s * 1e3, 3)
         << " ms (written; phase offset " << Fixed(phase.td_s * 1e3, 2) << " ms) | "
         << Fixed(latency.td_sigma_s * 1e3, 3) << " ms |\n";
  report << "\nWall time " << Fixed(seconds, 1) << " s.\n";
  // The truth, when the datasets are simulated (read for the report only).
  const std::optional<Calibration> truth = ReadTruthCalibration(paths[Role::kExtrinsics]);
  if (truth && truth->camera && truth->T_b_c && truth->td_s) {
    double dt = 0.0, dr = 0.0;
    TransformError(extrinsic.T_b_c, ToRigid(*truth->T_b_c), &dt, &dr);
    report << "\nAgainst the extrinsics dataset's truth: fx " << Fixed(camera.fx - truth->camera->fx, 3)
           << " px (z " << Fixed((camera.fx - truth->camera->fx) / s.fx, 2) << "), T_b_c "
           << Fixed(dt * 1e3, 3) << " mm / " << Fixed(dr * 180.0 / M_PI, 4) << "°, td "
           << Fixed((latency.td_s - *truth->td_s) * 1e3, 3) << " ms (z "
           << Fixed((latency.td_s - *truth->td_s) / latency.td_sigma_s, 2) << ").\n";
  }

  // Figures: per-frame RMS of the extrinsic refinement, and Fig. 5.5.
  PlotPanel rms;
  rms.y_label = "corner RMS (px)";
  PlotSeries used{"used frames", {}, {}}, rejected{"rejected frames", {}, {}};
  for (size_t i = 0; i < frames.size(); ++i) {
    if (std::isnan(extrinsic.frame_rms_px[i])) continue;
    PlotSeries& series = extrinsic.frame_used[i] ? used : rejected;
    series.x.push_back(1e-9 * static_cast<double>(frames[i].t_stamp_ns));
    series.y.push_back(extrinsic.frame_rms_px[i]);
  }
  rms.series = {used};
  if (!rejected.x.empty()) rms.series.push_back(rejected);
  LinePlotOptions rms_plot;
  rms_plot.title = "extrinsics: reprojection RMS per frame";
  // The thesis' per-frame T_b_c (§5.2.2) against the joint answer, RANSAC's inliers apart.
  std::vector<Rigid3d> per_frame;
  for (const ExtrinsicFrame& f : frames) per_frame.push_back(f.T_b_c());
  std::vector<bool> inlier(frames.size(), false);
  for (int i : ransac_inliers) inlier[i] = true;  // none without a consensus: all drawn as outliers
  std::vector<PlotPanel> scatter(3);
  for (int axis = 0; axis < 3; ++axis) {
    scatter[axis].y_label = std::string("T_b_c ") + axes[axis] + " - joint (mm)";
    PlotSeries in{"RANSAC inliers", {}, {}}, out_series{"outliers", {}, {}};
    in.markers = out_series.markers = true;
    for (size_t i = 0; i < frames.size(); ++i) {
      PlotSeries& series = inlier[i] ? in : out_series;
      series.x.push_back(1e-9 * static_cast<double>(frames[i].t_stamp_ns));
      series.y.push_back((per_frame[i].t[axis] - extrinsic.T_b_c.t[axis]) * 1e3);
    }
    scatter[axis].series = {in};
    if (!out_series.x.empty()) scatter[axis].series.push_back(out_series);
  }
  LinePlotOptions scatter_plot;
  scatter_plot.title = "extrinsics: per-frame T_b_c (PnP, thesis) about the joint answer";
  LinePlotOptions latency_plot;
  latency_plot.title = "latency: td = " + Fixed(latency.td_s * 1e3, 2) + " ms";

  // Written only now, all or nothing (a failure removes what was written).
  std::error_code mkdir_error;
  fs::create_directories(args.out, mkdir_error);
  if (mkdir_error) throw UserError{"cannot create '" + args.out + "': " + mkdir_error.message()};
  const fs::path dir(args.out);
  const std::vector<fs::path> outputs = {dir / "reprojection.png", dir / "T_b_c_frames.png",
                                         dir / "latency.png", dir / "report.md", dir / "calibration.yaml"};
  try {
    WriteLinePlotPng({rms}, rms_plot, outputs[0].string());
    WriteLinePlotPng(scatter, scatter_plot, outputs[1].string());
    WriteLinePlotPng(LatencyPlotPanels(curves, latency.td_s), latency_plot, outputs[2].string());
    WriteTextFileAtomically(report.str(), outputs[3].string());
    WriteCalibrationYaml(out, outputs[4].string());
  } catch (const std::exception& e) {
    std::error_code ignored;
    for (const fs::path& p : outputs) fs::remove(p, ignored);
    throw UserError{e.what()};
  }
  std::cout << report.str() << "wrote " << outputs[4].string()
            << ", report.md, reprojection.png, T_b_c_frames.png and latency.png\n";
  return 0;
}

void AddAllCommand(CLI::App* app, AllArgs* args, CLI::App** command) {
  CLI::App* cmd = app->add_subcommand(
      "all", "intrinsics, extrinsics and latency from three recordings, one calibration.yaml");
  cmd->add_option("--dataset", args->datasets, "a recording (three: stills, a wiggle, a sway)")->required();
  cmd->add_option("--out", args->out, "output folder (calibration.yaml, report.md, *.png)")->required();
  cmd->add_option("--intrinsics-board", args->intrinsics_board, "the stills' inner corners (default 9x6)");
  cmd->add_option("--intrinsics-square", args->intrinsics_square, "the stills' square [m] (default 0.025)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--board", args->board, "the wiggle's and sway's inner corners (default 9x6)");
  cmd->add_option("--square", args->square, "their square [m] (default: dataset.yaml's notes, else 0.03)");
  cmd->add_flag("-q,--quiet", args->quiet, "no progress output");
  cmd->footer(kAllHelp);
  *command = cmd;
}

}  // namespace freedog::calibrate_cli
