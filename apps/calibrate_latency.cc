// freedog-calibrate latency: the camera's time offset td (t_true = t_stamp + td) from a sway in
// front of a chessboard on a stand (§5.2.3): the thesis' phase offset between the tracked
// corners' centroid and the feet's centroid (estimation/calibration/latency_calibration.h) as
// the start, then the batch refinement over every corner with td free (the board's pose free,
// T_b_c held), and the thesis' Fig. 5.5 as a PNG: both curves before and after alignment.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "apps/calibrate_cli.h"
#include "datasets/atomic_file.h"
#include "datasets/dataset.h"
#include "datasets/dataset_error.h"
#include "datasets/number_format.h"
#include "estimation/calibration/latency_calibration.h"
#include "estimation/evaluation/line_plot.h"
#include "kinematics/robot_model.h"

namespace freedog::calibrate_cli {
namespace {

namespace fs = std::filesystem;

constexpr char kLatencyHelp[] =
    R"(DATASET: a freedog dataset of the robot swaying its body over planted feet in front of a
chessboard (freedog-sim sway_latency): cam0/ images, joints.csv, calibration.yaml with the
camera intrinsics and T_b_c, and mocap.csv's "body" object for the refinement.
1. The thesis' procedure (§5.2.3): the board's corners found once and tracked by Lucas-Kanade,
   their centroid per frame; the feet's centroid in the body frame from the joint encoders;
   both as normalised squared distances from their means; td = the offset of the best
   correlation within +-max-offset (sub-sample parabola).
2. The refinement: every corner of every frame, the body interpolated at t_stamp + td between
   smoothed mocap states, the board's pose free, T_b_c held (--free-extrinsic frees it), td
   free from step 1's value (or --td).
Without mocap.csv's body only step 1 runs. --out: td with 1 sigma as YAML, the report (.md)
and the curves before and after alignment (.png, the thesis' Fig. 5.5) beside it; nothing is
written on failure. The report gives the error against truth/calibration.yaml when the
dataset has one (read only for the report).
)";

}  // namespace

int RunLatency(const LatencyArgs& args) {
  const Dataset dataset = ReadDatasetForCalibration(args.dataset);
  if (dataset.info.robot != "littledog") {
    throw UserError{"dataset '" + args.dataset + "' is of robot '" + dataset.info.robot +
                    "': only the LittleDog's kinematics are built in"};
  }
  const RobotModel robot = RobotModel::LittleDog();
  LatencyCurveOptions curve_options;
  if (!args.board.empty()) ParseBoard(args.board, &curve_options.board.cols, &curve_options.board.rows);
  curve_options.board.square_size = BoardSquare(args.square, dataset);
  PhaseOffsetOptions phase;
  phase.max_offset_s = args.max_offset_s;
  std::string error;
  if (!curve_options.IsValid(&error) || !phase.IsValid(&error)) throw UserError{error};

  int next_report = 0;
  const LatencyProgress progress = [&](int done, int total) {
    if (args.quiet || done < next_report) return;
    std::cerr << "  tracking the board: " << done << " / " << total << " frames\n";
    next_report = done + std::max(1, total / 10);
  };
  if (!args.quiet) std::cerr << "latency: " << dataset.frames.size() << " cam0 frames\n";
  LatencyCurves curves;
  PhaseOffsetResult offset;
  try {
    curves = ComputeLatencyCurves(dataset, robot, curve_options, progress);
    offset = EstimatePhaseOffset(curves.image, curves.legs, phase);
  } catch (const LatencyCalibrationError& e) {
    throw UserError{"dataset '" + args.dataset + "': " + e.what()};
  }
  if (!args.quiet) {
    std::cerr << "  phase offset (thesis): td " << Fixed(offset.td_s * 1e3, 2) << " ms, correlation "
              << Fixed(offset.peak_correlation, 3) << " over " << curves.frames_tracked << " frames\n";
  }

  // The refinement, when the body's mocap and the camera calibration are there.
  bool have_body = false;
  for (const MocapSample& m : dataset.mocap) have_body = have_body || m.object == kMocapBodyObject;
  std::optional<ExtrinsicRefinementResult> refined;
  std::string refinement_note;
  const double start = std::isnan(args.td_s) ? offset.td_s : args.td_s;
  if (!have_body) {
    refinement_note =
        "no mocap.csv object 'body': the refinement needs the body's trajectory; td is the phase offset";
  } else if (!dataset.calibration.camera || !dataset.calibration.T_b_c) {
    refinement_note = "calibration.yaml has no camera: td is the phase offset";
  } else {
    ExtrinsicFrameOptions frame_options;
    frame_options.board = curve_options.board;
    ExtrinsicRefinementOptions options = SwayRefinementOptions();
    options.estimate_extrinsic = args.estimate_extrinsic;
    options.stamp_jitter_sigma_s = args.stamp_jitter_s;
    if (!args.quiet) std::cerr << "  refinement over every corner (td, board pose)\n";
    try {
      refined = RefineLatencyJointly(dataset, start, frame_options, options, [&](const std::string& line) {
        if (!args.quiet) std::cerr << "    " << line << "\n";
      });
    } catch (const ExtrinsicCalibrationError& e) {
      throw UserError{std::string("calibration failed: ") + e.what()};
    }
    if (refined->covariance_ok && refined->td_sigma_s > args.max_sigma_s) {
      throw UserError{"calibration failed: td is undetermined (1 sigma " +
                      Fixed(refined->td_sigma_s * 1e3, 2) + " ms, limit " + Fixed(args.max_sigma_s * 1e3, 2) +
                      " ms): too little sway while the board is in view"};
    }
    if (!refined->covariance_ok) {
      throw UserError{
          "calibration failed: td is not determined by this motion (the refinement's information is "
          "rank-deficient: does the body sway while the board is in view?)"};
    }
  }
  const double td = refined ? refined->td_s : offset.td_s;

  std::optional<double> truth_td;
  if (const std::optional<Calibration> truth = ReadTruthCalibration(args.dataset)) truth_td = truth->td_s;
  auto error_text = [&](double value) {
    return truth_td ? " (error " + Fixed((value - *truth_td) * 1e3, 3) + " ms)" : std::string();
  };
  std::ostringstream report;
  report << "# freedog-calibrate latency\n\n";
  report << "Dataset " << args.dataset << ": " << curves.frames_tracked << " frames tracked from frame "
         << curves.first_frame << " (" << curves.corners_tracked << " corners at the end), "
         << curves.legs.t_s.size() << " joint samples.";
  if (truth_td) report << " True td " << Fixed(*truth_td * 1e3, 3) << " ms (truth/calibration.yaml).";
  report << "\n\n| method | td [ms] | 1σ [ms] |\n|---|---:|---:|\n";
  report << "| thesis phase offset (§5.2.3), correlation " << Fixed(offset.peak_correlation, 3) << " | "
         << Fixed(offset.td_s * 1e3, 3) << error_text(offset.td_s) << " | |\n";
  if (refined) {
    report << "| ours joint, corners (written) | " << Fixed(refined->td_s * 1e3, 3)
           << error_text(refined->td_s) << " | " << Fixed(refined->td_sigma_s * 1e3, 3) << " |\n";
    report << "\nRefinement: " << refined->frames_used << " frames, " << refined->frames_rejected
           << " rejected, RMS " << Fixed(refined->rms_px, 3) << " px, " << refined->passes
           << " passes, started at " << Fixed(start * 1e3, 2) << " ms; variance factor "
           << Fixed(refined->variance_factor, 3) << ".\n";
  } else {
    report << "\n" << refinement_note << ".\n";
  }
  if (dataset.calibration.td_s)
    report << "calibration.yaml's td was " << Fixed(*dataset.calibration.td_s * 1e3, 2) << " ms.\n";

  if (!args.out.empty()) {
    std::ostringstream yaml;
    yaml << "# freedog-calibrate latency, " << LocalTime() << "\n";
    yaml << "dataset: " << Quoted(args.dataset) << "\n";
    yaml << "td_s: " << FormatDouble(td) << "  # t_true = t_stamp + td\n";
    if (refined) yaml << "td_sigma_s: " << FormatDouble(refined->td_sigma_s) << "\n";
    yaml << "method: " << (refined ? "joint" : "phase_offset") << "\n";
    yaml << "phase_offset:\n";
    yaml << "  td_s: " << FormatDouble(offset.td_s) << "\n";
    yaml << "  peak_correlation: " << FormatDouble(offset.peak_correlation) << "\n";
    yaml << "  max_offset_s: " << FormatDouble(phase.max_offset_s) << "\n";
    yaml << "  frames: " << curves.frames_tracked << "\n";
    if (refined) {
      yaml << "refinement:\n";
      yaml << "  frames_used: " << refined->frames_used << "\n";
      yaml << "  rms_reprojection_px: " << FormatDouble(refined->rms_px) << "\n";
      yaml << "  variance_factor: " << FormatDouble(refined->variance_factor) << "\n";
      yaml << "  estimate_extrinsic: " << (args.estimate_extrinsic ? "true" : "false") << "\n";
      yaml << "  stamp_jitter_sigma_s: " << FormatDouble(args.stamp_jitter_s) << "\n";
    }
    // Fig. 5.5: the curves at the stamps, then with the image curve at t_stamp + td.
    LinePlotOptions plot;
    plot.title = "latency: td = " + Fixed(td * 1e3, 2) + " ms";
    const std::string report_path = fs::path(args.out).replace_extension(".md").string();
    const std::string plot_path = fs::path(args.out).replace_extension(".png").string();
    try {
      WriteLinePlotPng(LatencyPlotPanels(curves, td), plot, plot_path);
      if (report_path != args.out) WriteTextFileAtomically(report.str(), report_path);
      WriteTextFileAtomically(yaml.str(), args.out);
    } catch (const std::runtime_error& e) {
      std::error_code ignored;
      fs::remove(plot_path, ignored);
      if (report_path != args.out) fs::remove(report_path, ignored);
      throw UserError{e.what()};
    }
    std::cout << report.str() << "wrote " << args.out << ", " << report_path << " and " << plot_path << "\n";
  } else {
    std::cout << report.str();
  }
  return 0;
}

void AddLatencyCommand(CLI::App* app, LatencyArgs* args, CLI::App** command) {
  CLI::App* cmd = app->add_subcommand("latency", "camera latency td from a sway in front of a chessboard");
  cmd->add_option("dataset", args->dataset, "the dataset folder")->required();
  cmd->add_option("--out", args->out, "output YAML (td with 1 sigma); .md and .png beside it");
  cmd->add_option("--board", args->board, "inner corners COLSxROWS (default 9x6)");
  cmd->add_option("--square", args->square, "square size [m] (default: dataset.yaml's notes, else 0.03)");
  cmd->add_option("--max-offset", args->max_offset_s,
                  "phase-offset search range +- [s] (default 0.25; below a quarter of the sway period)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--td", args->td_s, "start the refinement here [s] instead of at the phase offset");
  cmd->add_option("--max-sigma", args->max_sigma_s, "refuse a td 1 sigma above this [s] (default 0.005)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--free-extrinsic", args->estimate_extrinsic, "free T_b_c in the refinement (default: held)");
  cmd->add_option("--stamp-jitter", args->stamp_jitter_s, "camera stamp jitter 1 sigma [s] (default 0.003)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("-q,--quiet", args->quiet, "no progress output");
  cmd->footer(kLatencyHelp);
  *command = cmd;
}

}  // namespace freedog::calibrate_cli
