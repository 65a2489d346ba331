// freedog-calibrate extrinsics: T_b_c (and td, the rig offset) from a recording in front of a
// mocap-tracked chessboard rig (estimation/calibration/extrinsic_calibration.h and
// extrinsic_refinement.h): the thesis' per-frame RANSAC (§5.2.2), our AX = XB and AX = ZB,
// OpenCV's seven methods and our joint corner-level refinement side by side in a Markdown
// table (errors against truth/calibration.yaml when the dataset has one); the joint answer is
// written with its 1σ.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <Eigen/Geometry>

#include "apps/calibrate_cli.h"
#include "datasets/atomic_file.h"
#include "datasets/dataset.h"
#include "datasets/dataset_error.h"
#include "datasets/number_format.h"
#include "estimation/calibration/extrinsic_calibration.h"
#include "estimation/calibration/extrinsic_refinement.h"
#include "estimation/calibration/hand_eye.h"
#include "vision/camera_model.h"

namespace freedog::calibrate_cli {
namespace {

namespace fs = std::filesystem;

constexpr char kExtrinsicsHelp[] =
    R"(DATASET: a freedog dataset with cam0/ images of a chessboard, mocap.csv objects "body"
(T_w_b) and "chessboard" (the board rig, here its corner frame: origin at the first inner
corner, x along a row, z the normal) and calibration.yaml with the camera intrinsics and td_s
(mocap is interpolated at t_stamp + td_s). --board/--square default to the freedog-sim
chessboard scene: 9x6 inner corners; the square from dataset.yaml's notes
(scene.board_square) when stated, else 0.03 m.
Methods: the thesis baseline (per-frame T_b_c = T_w_b^-1 T_w_board T_c_board^-1, RANSAC over
triples, inliers within --inlier-distance, >= 40 % needed, inliers averaged), our AX = XB
(T_w_b, T_c_board; the board's world pose is estimated too, so a rig offset does not matter)
and AX = ZB, OpenCV's calibrateHandEye (Tsai, Park, Horaud, Andreff, Daniilidis) and
calibrateRobotWorldHandEye (Shah, Li), and ours joint: every corner of every frame in one
problem with T_b_c, td (the body pose interpolated at t_stamp + td between mocap states
smoothed by a motion prior, each frame's stamp jitter weighed by --stamp-jitter) and the rig
offset free, started from AX = XB on the RANSAC inliers; frames over --outlier-rms are
dropped (wrong corners). --refine-intrinsics frees the camera too (use it when the
intrinsics are not calibrated: from freedog-sim's nominal ones, 2 % focal error, it still
ends within 1 mm). The table gives the errors against truth/calibration.yaml when the
dataset has one (read only for the report).
--out: the joint result as YAML (T_b_c, td, the rig offset, each with 1 sigma), and the
Markdown table next to it (same name, .md). Nothing is written on failure, nor when a
1 sigma of T_b_c exceeds --max-sigma / --max-sigma-deg (motion about nearly one axis).
)";

std::string ExtrinsicsTable(const std::vector<freedog::ExtrinsicMethodResult>& rows,
                            const freedog::Rigid3d* truth) {
  std::ostringstream out;
  out << "| method | frames | inliers | T_b_c translation [m] | error [mm] | error [deg] | 1σ [mm] | 1σ "
         "[deg] |\n";
  out << "|---|---:|---:|---|---:|---:|---:|---:|\n";
  for (const freedog::ExtrinsicMethodResult& r : rows) {
    out << "| " << r.method << " | " << r.frames << " | " << (r.inliers >= 0 ? std::to_string(r.inliers) : "")
        << " | ";
    if (!r.ok) {
      std::string why = r.error;
      std::replace(why.begin(), why.end(), '\n', ' ');
      std::replace(why.begin(), why.end(), '|', '/');
      if (why.size() > 80) why = why.substr(0, 77) + "...";
      out << "failed: " << why << " | | | | |\n";
      continue;
    }
    out << "[" << Fixed(r.T_b_c.t.x(), 4) << ", " << Fixed(r.T_b_c.t.y(), 4) << ", "
        << Fixed(r.T_b_c.t.z(), 4) << "] | ";
    if (truth) {
      double dt = 0.0, dr = 0.0;
      freedog::TransformError(r.T_b_c, *truth, &dt, &dr);
      out << Fixed(dt * 1e3, 2) << " | " << Fixed(dr * 180.0 / M_PI, 3) << " | ";
    } else {
      out << " | | ";
    }
    if (r.have_sigma) {
      out << Fixed(r.sigma.translation.norm() * 1e3, 2) << " | "
          << Fixed(r.sigma.rotation.norm() * 180.0 / M_PI, 3) << " |\n";
    } else {
      out << " | |\n";
    }
  }
  return out.str();
}

}  // namespace

int RunExtrinsics(const ExtrinsicsArgs& args) {
  freedog::Dataset dataset = ReadDatasetForCalibration(args.dataset);
  if (!args.intrinsics.empty()) {
    const freedog::CameraIntrinsics camera = ReadIntrinsicsYaml(args.intrinsics);
    if (dataset.calibration.camera && (dataset.calibration.camera->image_width != camera.image_width ||
                                       dataset.calibration.camera->image_height != camera.image_height)) {
      throw UserError{args.intrinsics + ": image size " + std::to_string(camera.image_width) + "x" +
                      std::to_string(camera.image_height) + " differs from the dataset's " +
                      std::to_string(dataset.calibration.camera->image_width) + "x" +
                      std::to_string(dataset.calibration.camera->image_height)};
    }
    dataset.calibration.camera = camera;
  }
  if (!std::isnan(args.td_s)) {
    if (!std::isfinite(args.td_s) || std::abs(args.td_s) > 1.0) throw UserError{"--td must be within +-1 s"};
    dataset.calibration.td_s = args.td_s;
  }
  freedog::ExtrinsicFrameOptions frame_options;
  if (!args.board.empty()) ParseBoard(args.board, &frame_options.board.cols, &frame_options.board.rows);
  frame_options.board.square_size = BoardSquare(args.square, dataset);
  freedog::ExtrinsicRansacOptions ransac;
  ransac.inlier_translation_m = args.inlier_distance;
  std::string error;
  if (!frame_options.IsValid(&error) || !ransac.IsValid(&error)) throw UserError{error};
  if (!args.quiet) {
    std::cerr << "extrinsics: " << dataset.frames.size() << " cam0 frames, board " << frame_options.board.cols
              << "x" << frame_options.board.rows << " inner corners of "
              << Fixed(frame_options.board.square_size * 1e3, 1) << " mm, td "
              << (dataset.calibration.td_s ? Fixed(*dataset.calibration.td_s * 1e3, 1) + " ms" : "missing")
              << "\n";
  }
  int next_report = 0;
  const freedog::ExtrinsicProgress progress = [&](int done, int total) {
    if (args.quiet || done < next_report) return;
    std::cerr << "  detecting the board: " << done << " / " << total << " frames\n";
    next_report = done + std::max(1, total / 10);
  };
  freedog::ExtrinsicFrameStats stats;
  std::vector<freedog::ExtrinsicFrame> frames;
  try {
    frames = freedog::CollectExtrinsicFrames(dataset, frame_options, &stats, progress);
  } catch (const freedog::ExtrinsicCalibrationError& e) {
    throw UserError{"dataset '" + args.dataset + "': " + e.what()};
  }
  std::ostringstream summary;
  summary << stats.frames << " frames, board found in " << stats.board_detected << ", PnP rejected "
          << stats.pnp_rejected << ", mocap missing " << stats.mocap_missing << ", usable " << stats.usable;
  if (!args.quiet) std::cerr << "  " << summary.str() << "\n";
  if (stats.usable < 3) {
    throw UserError{"fewer than 3 usable frames (" + summary.str() +
                    "): need the board and both mocap objects in at least 3 frames"};
  }

  std::vector<freedog::Rigid3d> per_frame, T_w_b, T_c_board, T_b_w;
  for (const freedog::ExtrinsicFrame& f : frames) {
    per_frame.push_back(f.T_b_c());
    T_w_b.push_back(f.T_w_b);
    T_b_w.push_back(f.T_w_b.Inverse());
    T_c_board.push_back(f.T_c_board);
  }
  std::vector<freedog::ExtrinsicMethodResult> rows;
  {
    freedog::ExtrinsicMethodResult row;
    row.method = "thesis RANSAC (§5.2.2)";
    row.frames = stats.usable;
    try {
      const freedog::ExtrinsicRansacResult r = freedog::RansacAverageTransforms(per_frame, ransac);
      row.ok = true;
      row.T_b_c = r.T_b_c;
      row.inliers = static_cast<int>(r.inliers.size());
      if (!args.quiet) {
        std::cerr << "  thesis RANSAC: " << r.inliers.size() << " of " << per_frame.size()
                  << " inliers, scatter " << Fixed(r.translation_rms_m * 1e3, 2) << " mm / "
                  << Fixed(r.rotation_rms_rad * 180.0 / M_PI, 3) << " deg RMS\n";
      }
    } catch (const freedog::ExtrinsicCalibrationError& e) {
      row.error = e.what();
    }
    rows.push_back(row);
  }
  // Ours, AX = XB: the answer written. Refusal here (e.g. rotation about one axis only) fails
  // the run: the other methods would then be as undetermined.
  freedog::HandEyeOptions hand_eye_options;
  freedog::HandEyeResult ours;
  try {
    if (!args.quiet) std::cerr << "  hand-eye AX = XB on " << T_w_b.size() << " frames\n";
    ours = freedog::CalibrateHandEyeAXXB(T_w_b, T_c_board, hand_eye_options);
  } catch (const freedog::HandEyeError& e) {
    throw UserError{std::string("calibration failed: ") + e.what()};
  }
  // A hand-eye answer this uncertain is not a calibration: say why (the motion) rather than
  // write it. The limits are several times our 1σ on wiggle_extrinsic (2–8 mm, 0.2°).
  if (ours.covariance_ok && (ours.X_sigma.translation.norm() > args.max_sigma_m ||
                             ours.X_sigma.rotation.norm() > args.max_sigma_deg * M_PI / 180.0)) {
    const Eigen::Vector3d spread = freedog::RotationSpread(T_w_b) * 180.0 / M_PI;
    throw UserError{"calibration failed: the AX = XB answer is undetermined (1 sigma " +
                    Fixed(ours.X_sigma.translation.norm() * 1e3, 1) + " mm / " +
                    Fixed(ours.X_sigma.rotation.norm() * 180.0 / M_PI, 2) + " deg, limits " +
                    Fixed(args.max_sigma_m * 1e3, 1) + " mm / " + Fixed(args.max_sigma_deg, 2) +
                    " deg): the body rotates " + Fixed(spread(0), 2) +
                    " deg RMS about its main axis but only " + Fixed(spread(1), 2) + " / " +
                    Fixed(spread(2), 2) +
                    " deg about the other two, nearly rotation about one axis only; rotate about more axes"};
  }
  {
    freedog::ExtrinsicMethodResult row;
    row.method = "ours AX=XB";
    row.ok = true;
    row.T_b_c = ours.X;
    row.have_sigma = ours.covariance_ok;
    row.sigma = ours.X_sigma;
    row.frames = ours.num_stops;
    rows.push_back(row);
  }
  {
    freedog::ExtrinsicMethodResult row;
    row.method = "ours AX=ZB";
    row.frames = stats.usable;
    try {
      // A_i = T_c_board, B_i = T_b_w: X = T_board_w, Z = T_c_b.
      const freedog::HandEyeResult r = freedog::CalibrateHandEyeAXZB(T_c_board, T_b_w, hand_eye_options);
      row.ok = true;
      row.T_b_c = r.Z.Inverse();
    } catch (const freedog::HandEyeError& e) {
      row.error = e.what();
    }
    rows.push_back(row);
  }
  if (!args.quiet) std::cerr << "  OpenCV calibrateHandEye / calibrateRobotWorldHandEye\n";
  for (const freedog::ExtrinsicMethodResult& row : freedog::OpenCvHandEyeT_b_c(T_w_b, T_c_board))
    rows.push_back(row);

  // Ours, joint: every corner of every frame, T_b_c, td and the rig offset free, started from
  // AX = XB on the RANSAC inliers (frames whose corners are wrong do not bias the start).
  freedog::ExtrinsicRefinementInput joint_input;
  try {
    joint_input = freedog::RefinementInputFromDataset(dataset, frame_options);
    freedog::InitializeJointRefinement(frames, ransac, &joint_input);
  } catch (const freedog::ExtrinsicCalibrationError& e) {
    throw UserError{std::string("calibration failed: ") + e.what()};
  }
  freedog::ExtrinsicRefinementOptions joint_options = args.joint;
  joint_options.estimate_td = !args.fix_td;
  joint_options.estimate_rig_offset = !args.fix_rig_offset;
  joint_options.refine_body_poses = !args.fix_body_poses;
  if (args.fix_rig_offset) joint_input.T_rig_board = frame_options.T_rig_board;
  freedog::ExtrinsicRefinementResult joint;
  try {
    if (!args.quiet) std::cerr << "  joint refinement over every corner (T_b_c, td, rig offset)\n";
    joint = freedog::RefineExtrinsicJointly(frames, joint_input, joint_options, [&](const std::string& line) {
      if (!args.quiet) std::cerr << "    " << line << "\n";
    });
  } catch (const freedog::ExtrinsicCalibrationError& e) {
    throw UserError{std::string("calibration failed: ") + e.what()};
  }
  if (!joint.covariance_ok) {
    throw UserError{
        "calibration failed: the joint refinement's information is rank-deficient: T_b_c, td "
        "and the rig offset are not all determined by this motion (rotate about more axes, "
        "move while the board is in view)"};
  }
  if (joint.T_b_c_sigma.translation.norm() > args.max_sigma_m ||
      joint.T_b_c_sigma.rotation.norm() > args.max_sigma_deg * M_PI / 180.0) {
    throw UserError{"calibration failed: the joint answer is undetermined (1 sigma " +
                    Fixed(joint.T_b_c_sigma.translation.norm() * 1e3, 1) + " mm / " +
                    Fixed(joint.T_b_c_sigma.rotation.norm() * 180.0 / M_PI, 2) + " deg, limits " +
                    Fixed(args.max_sigma_m * 1e3, 1) + " mm / " + Fixed(args.max_sigma_deg, 2) + " deg)"};
  }
  {
    freedog::ExtrinsicMethodResult row;
    row.method = "ours joint, corners (written)";
    row.ok = true;
    row.T_b_c = joint.T_b_c;
    row.have_sigma = true;
    row.sigma = joint.T_b_c_sigma;
    row.frames = joint.frames_used;
    rows.insert(rows.begin() + 1, row);
  }
  {
    freedog::ExtrinsicMethodResult row;
    row.method = "calibration.yaml (as described)";
    row.ok = dataset.calibration.T_b_c.has_value();
    if (row.ok) row.T_b_c = ToRigid(*dataset.calibration.T_b_c);
    if (!row.ok) row.error = "no T_b_c";
    rows.push_back(row);
  }

  // The truth, for the report only.
  std::optional<freedog::Rigid3d> truth;
  std::optional<double> truth_td;
  if (const std::optional<freedog::Calibration> c = ReadTruthCalibration(args.dataset)) {
    if (c->T_b_c) truth = ToRigid(*c->T_b_c);
    truth_td = c->td_s;
  }

  std::ostringstream report;
  report << "# freedog-calibrate extrinsics\n\n";
  report << "Dataset " << args.dataset << " (" << summary.str() << "); board " << frame_options.board.cols
         << "x" << frame_options.board.rows << " inner corners of "
         << Fixed(frame_options.board.square_size * 1e3, 1) << " mm; td "
         << Fixed(*dataset.calibration.td_s * 1e3, 1) << " ms (calibration.yaml). "
         << (truth ? "Errors against truth/calibration.yaml." : "No truth/calibration.yaml: no errors.")
         << "\n\n";
  report << ExtrinsicsTable(rows, truth ? &*truth : nullptr);
  const freedog::HandEyeResidualStats& r = ours.residuals;
  report << "\nOurs joint: " << joint.frames_used << " frames (" << joint.frames_rejected << " rejected over "
         << Fixed(joint_options.outlier_frame_rms_px, 1) << " px RMS, " << joint.frames_no_mocap
         << " without body mocap around t_stamp + td), " << joint.corners << " corners, RMS "
         << Fixed(joint.rms_px, 3) << " px, " << joint.passes << " passes; td " << Fixed(joint.td_s * 1e3, 3)
         << " ms";
  if (joint_options.estimate_td) report << " +- " << Fixed(joint.td_sigma_s * 1e3, 3) << " (1 sigma)";
  if (truth_td) report << ", true " << Fixed(*truth_td * 1e3, 3) << " ms";
  report << "; rig offset [" << Fixed(joint.T_rig_board.t.x() * 1e3, 2) << ", "
         << Fixed(joint.T_rig_board.t.y() * 1e3, 2) << ", " << Fixed(joint.T_rig_board.t.z() * 1e3, 2)
         << "] mm, " << Fixed(Eigen::AngleAxisd(joint.T_rig_board.q).angle() * 180.0 / M_PI, 3) << " deg"
         << (joint.static_rig ? "" : " (the rig moved: its pose interpolated per frame)")
         << "; variance factor " << Fixed(joint.variance_factor, 3) << ".\n";
  report << "\nOurs AX=XB: residual of T_w_b X = T_w_board T_board_c median "
         << Fixed(r.translation_median_m * 1e3, 2) << " mm (max " << Fixed(r.translation_max_m * 1e3, 2)
         << "), " << Fixed(r.rotation_median_rad * 180.0 / M_PI, 3) << " deg (max "
         << Fixed(r.rotation_max_rad * 180.0 / M_PI, 3) << "); variance factor "
         << Fixed(ours.variance_factor, 3)
         << (ours.covariance_ok ? "" : " (covariance unavailable: no sigma)") << ".\n";

  if (!args.out.empty()) {
    std::ostringstream yaml;
    yaml << "# freedog-calibrate extrinsics, " << LocalTime() << "\n";
    yaml << "model: joint  # every corner of every frame; T_b_c, td, rig offset free\n";
    yaml << "dataset: " << Quoted(args.dataset) << "\n";
    yaml << "board: {cols: " << frame_options.board.cols << ", rows: " << frame_options.board.rows
         << ", square_size: " << freedog::FormatDouble(frame_options.board.square_size) << "}\n";
    yaml << "td_s: " << freedog::FormatDouble(joint.td_s)
         << (joint_options.estimate_td ? "  # t_true = t_stamp + td, estimated\n" : "  # held as given\n");
    if (joint_options.estimate_td) yaml << "td_sigma_s: " << freedog::FormatDouble(joint.td_sigma_s) << "\n";
    yaml << "td_initial_s: " << freedog::FormatDouble(*dataset.calibration.td_s) << "\n";
    yaml << "frames_used: " << joint.frames_used << "\n";
    yaml << "frames_rejected: " << joint.frames_rejected << "\n";
    yaml << "corners: " << joint.corners << "\n";
    yaml << "rms_reprojection_px: " << freedog::FormatDouble(joint.rms_px) << "\n";
    yaml << "transforms:\n";
    yaml << TransformYaml("T_b_c", "X", "X: the camera in the body frame, p_b = T_b_c p_c", joint.T_b_c,
                          joint.T_b_c_sigma, true);
    yaml << TransformYaml("T_rig_board", "rig_offset",
                          "the board's corner frame in the mocap rig object, p_rig = T_rig_board p_board",
                          joint.T_rig_board, joint.T_rig_board_sigma, joint_options.estimate_rig_offset);
    yaml << "sigma_scaled_by_variance_factor: true\n";
    yaml << "variance_factor: " << freedog::FormatDouble(joint.variance_factor) << "\n";
    yaml << "covariance_ok: true\n";
    yaml << "options:  # the joint refinement's\n";
    yaml << "  corner_sigma_px: " << freedog::FormatDouble(joint_options.corner_sigma_px) << "\n";
    yaml << "  robust_scale: " << freedog::FormatDouble(joint_options.robust_scale) << "\n";
    yaml << "  outlier_frame_rms_px: " << freedog::FormatDouble(joint_options.outlier_frame_rms_px) << "\n";
    yaml << "  mocap_position_sigma_m: " << freedog::FormatDouble(joint_options.mocap_position_sigma_m)
         << "\n";
    yaml << "  mocap_rotation_sigma_rad: " << freedog::FormatDouble(joint_options.mocap_rotation_sigma_rad)
         << "\n";
    yaml << "  stamp_jitter_sigma_s: " << freedog::FormatDouble(joint_options.stamp_jitter_sigma_s) << "\n";
    yaml << "  estimate_intrinsics: " << (joint_options.estimate_intrinsics ? "true" : "false") << "\n";
    yaml << "ax_xb:  # our AX = XB on the PnP poses, for comparison\n";
    yaml << "  T_b_c_translation: " << Numbers({ours.X.t.x(), ours.X.t.y(), ours.X.t.z()}) << "\n";
    yaml << "  T_b_c_quaternion_wxyz: " << Numbers({ours.X.q.w(), ours.X.q.x(), ours.X.q.y(), ours.X.q.z()})
         << "\n";
    yaml << "  residual_translation_median_m: " << freedog::FormatDouble(r.translation_median_m) << "\n";
    yaml << "  residual_rotation_median_rad: " << freedog::FormatDouble(r.rotation_median_rad) << "\n";
    const std::string report_path = fs::path(args.out).replace_extension(".md").string();
    try {
      if (report_path != args.out) freedog::WriteTextFileAtomically(report.str(), report_path);
      freedog::WriteTextFileAtomically(yaml.str(), args.out);
    } catch (const std::runtime_error& e) {
      std::error_code ignored;
      if (report_path != args.out) fs::remove(report_path, ignored);
      throw UserError{e.what()};
    }
    std::cout << report.str() << "wrote " << args.out << " and " << report_path << "\n";
  } else {
    std::cout << report.str();
  }
  return 0;
}

void AddExtrinsicsCommand(CLI::App* app, ExtrinsicsArgs* args, CLI::App** command) {
  CLI::App* cmd_extrinsics = app->add_subcommand(
      "extrinsics", "body-to-camera extrinsic T_b_c from a dataset with a mocap-tracked chessboard rig");
  cmd_extrinsics->add_option("dataset", args->dataset, "the dataset folder")->required();
  cmd_extrinsics->add_option("--out", args->out,
                             "output YAML (the joint T_b_c, td and rig offset with 1 sigma)");
  cmd_extrinsics->add_option("--board", args->board, "inner corners COLSxROWS (default 9x6)");
  cmd_extrinsics->add_option(
      "--intrinsics", args->intrinsics,
      "camera intrinsics YAML (as `intrinsics --out` writes it) instead of calibration.yaml's");
  cmd_extrinsics->add_option("--td", args->td_s, "camera latency td [s] instead of calibration.yaml's");
  cmd_extrinsics->add_option("--square", args->square,
                             "square size [m] (default: dataset.yaml's scene.board_square, else 0.03)");
  cmd_extrinsics
      ->add_option("--inlier-distance", args->inlier_distance,
                   "thesis RANSAC: inlier translation distance [m]")
      ->capture_default_str();
  cmd_extrinsics
      ->add_option("--max-sigma", args->max_sigma_m,
                   "refuse an AX = XB answer whose translation 1 sigma exceeds this [m]")
      ->capture_default_str();
  cmd_extrinsics
      ->add_option("--max-sigma-deg", args->max_sigma_deg,
                   "refuse an AX = XB answer whose rotation 1 sigma exceeds this [deg]")
      ->capture_default_str();
  cmd_extrinsics->add_flag("--fix-td", args->fix_td,
                           "hold td at calibration.yaml's (or --td) in the joint refinement");
  cmd_extrinsics->add_flag("--fix-rig-offset", args->fix_rig_offset,
                           "hold the rig offset at the identity (the mocap object is the corner frame)");
  cmd_extrinsics->add_flag(
      "--fix-body-poses", args->fix_body_poses,
      "hold the body at its mocap samples (default: free, with a prior at the mocap noise)");
  cmd_extrinsics->add_flag("--refine-intrinsics", args->joint.estimate_intrinsics,
                           "free fx fy cx cy k1 k2 p1 p2 in the joint refinement");
  cmd_extrinsics
      ->add_option("--corner-sigma", args->joint.corner_sigma_px, "corner noise 1 sigma [px] (default 0.3)")
      ->check(CLI::PositiveNumber);
  cmd_extrinsics
      ->add_option("--stamp-jitter", args->joint.stamp_jitter_sigma_s,
                   "camera stamp jitter 1 sigma [s] (default 0.003; 0: every frame at td)")
      ->check(CLI::NonNegativeNumber);
  cmd_extrinsics
      ->add_option("--outlier-rms", args->joint.outlier_frame_rms_px,
                   "drop frames whose RMS reprojection error exceeds this [px] (default 2)")
      ->check(CLI::PositiveNumber);
  cmd_extrinsics->add_flag("-q,--quiet", args->quiet, "no progress output");
  cmd_extrinsics->footer(kExtrinsicsHelp);
  *command = cmd_extrinsics;
}

}  // namespace freedog::calibrate_cli
