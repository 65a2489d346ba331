// Shared pieces of freedog-calibrate's subcommands (apps/freedog_calibrate.cc holds main,
// intrinsics and hand-eye; calibrate_extrinsics.cc and calibrate_latency.cc the others):
// the user-error type main reports, number and YAML formatting, the intrinsics file reader.
#ifndef FREEDOG_APPS_CALIBRATE_CLI_H_
#define FREEDOG_APPS_CALIBRATE_CLI_H_

#include <cmath>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "datasets/calibration.h"
#include "datasets/dataset.h"
#include "estimation/calibration/extrinsic_refinement.h"
#include "estimation/calibration/hand_eye.h"
#include "estimation/calibration/latency_calibration.h"
#include "estimation/evaluation/line_plot.h"
#include "kinematics/rigid_transform.h"
#include "vision/camera_intrinsics.h"

namespace freedog::calibrate_cli {

// An error with a message for the user; main prints it and exits with status 1.
struct UserError {
  std::string message;
};

// "9x6" -> (9, 6); throws UserError naming --board.
void ParseBoard(const std::string& text, int* cols, int* rows);
// Local time "YYYY-MM-DD HH:MM:SS" for file headers.
std::string LocalTime();
// "[a, b, c]" with FormatDouble's round-trip digits.
std::string Numbers(std::initializer_list<double> values);
// One transform of an output YAML's "transforms:" map (matrix, translation, quaternion, 1σ).
std::string TransformYaml(const std::string& name, const std::string& role, const std::string& meaning,
                          const freedog::Rigid3d& T, const freedog::TransformSigma& sigma, bool have_sigma);
// A YAML single-quoted scalar ('' stands for ').
std::string Quoted(const std::string& text);
// printf("%.*f").
std::string Fixed(double value, int digits);
// The camera of an OpenCV FileStorage YAML as `freedog-calibrate intrinsics` writes it;
// throws UserError naming the file and field.
freedog::CameraIntrinsics ReadIntrinsicsYaml(const std::string& path);
// The board square [m]: `requested` when > 0, else the one freedog-sim states in dataset.yaml's
// notes ("scene.board_square=0.03"), else `fallback`.
double BoardSquare(double requested, const freedog::Dataset& dataset, double fallback = 0.03);
freedog::Rigid3d ToRigid(const freedog::StoredTransform& T);
// A dataset for calibration: read without truth/ (calibration must not see the simulator's
// answer); throws UserError naming the folder.
freedog::Dataset ReadDatasetForCalibration(const std::string& dir);
// truth/calibration.yaml of a dataset folder, for reports only: empty when there is none, and
// with a warning on stderr when it cannot be read.
std::optional<freedog::Calibration> ReadTruthCalibration(const std::string& dir);
// The thesis' Fig. 5.5: both latency curves at the stamps, then the image's at t_stamp + td.
std::vector<freedog::PlotPanel> LatencyPlotPanels(const freedog::LatencyCurves& curves, double td_s);

// ---- extrinsics (calibrate_extrinsics.cc) ----
struct ExtrinsicsArgs {
  std::string dataset;
  std::string out;
  std::string board;    // empty: 9x6
  double square = 0.0;  // 0: from the dataset's notes, else 0.03
  double inlier_distance = freedog::ExtrinsicRansacOptions().inlier_translation_m;
  double max_sigma_m = 0.02;  // refuse our AX = XB answer beyond these 1σ
  double max_sigma_deg = 1.0;
  // The joint corner-level refinement (extrinsic_refinement.h); its T_b_c and td are written.
  freedog::ExtrinsicRefinementOptions joint;
  bool fix_td = false;
  bool fix_rig_offset = false;
  bool fix_body_poses = false;
  bool quiet = false;
  // Overrides of the dataset's calibration.yaml: the intrinsics `freedog-calibrate
  // intrinsics` wrote, and the latency td [s]. With the simulator's nominal calibration
  // (focal +-2 %, td +-20 ms) every method ends further from the true T_b_c than the
  // described mount; with the true intrinsics and td they reach 0.05-0.4 mm.
  std::string intrinsics;
  double td_s = std::nan("");  // NaN: calibration.yaml's
};

void AddExtrinsicsCommand(CLI::App* app, ExtrinsicsArgs* args, CLI::App** command);
int RunExtrinsics(const ExtrinsicsArgs& args);

// ---- latency (calibrate_latency.cc) ----
struct LatencyArgs {
  std::string dataset;
  std::string out;      // YAML; the report (.md) and the plot (.png) beside it
  std::string board;    // empty: 9x6
  double square = 0.0;  // 0: from the dataset's notes, else 0.03
  double max_offset_s = 0.25;
  double td_s = std::nan("");  // NaN: start from the phase offset
  bool estimate_extrinsic = false;
  // Refuse a refined td with a larger 1σ [s]: a twelfth of a USB frame; the 20 s sway gives
  // 0.2–0.5 ms.
  double max_sigma_s = 0.005;
  double stamp_jitter_s = freedog::ExtrinsicRefinementOptions().stamp_jitter_sigma_s;
  bool quiet = false;
};

void AddLatencyCommand(CLI::App* app, LatencyArgs* args, CLI::App** command);
int RunLatency(const LatencyArgs& args);

// ---- all (calibrate_all.cc) ----
struct AllArgs {
  std::vector<std::string> datasets;  // three: stills, a wiggle, a sway (any order)
  std::string out;                    // output folder
  std::string intrinsics_board = "9x6";
  double intrinsics_square = 0.025;  // the stills' board (freedog-sim chessboard_intrinsics)
  std::string board;                 // the wiggle's and sway's; empty: 9x6
  double square = 0.0;               // 0: from the dataset's notes, else 0.03
  double max_td_sigma_s = 0.005;     // as latency's --max-sigma
  bool quiet = false;
};

void AddAllCommand(CLI::App* app, AllArgs* args, CLI::App** command);
int RunAll(const AllArgs& args);

}  // namespace freedog::calibrate_cli

#endif  // FREEDOG_APPS_CALIBRATE_CLI_H_
