// freedog-calibrate: offline batch calibration of the robot's camera (§5.2.2, §5.2.3).
//
//   freedog-calibrate intrinsics --images DIR|GLOB --board 9x6 --square 0.025 --out camera.yaml
//   freedog-calibrate intrinsics --dataset DIR ...         (the dataset's cam0/ stills)
//   freedog-calibrate hand-eye --body-poses FILE --camera-poses FILE [--model ax=xb|ax=zb]
//                              [--format freedog|tabb] --out hand_eye.yaml
//   freedog-calibrate extrinsics DATASET [--out T_b_c.yaml] [--board 9x6] [--square 0.03]
//
// extrinsics estimates T_b_c from a recording in front of a mocap-tracked chessboard rig
// (estimation/calibration/extrinsic_calibration.h): the thesis' per-frame RANSAC (§5.2.2),
// our AX = XB and AX = ZB solvers and OpenCV's seven, side by side in a Markdown table
// (errors against truth/calibration.yaml when the dataset has one), and writes our AX = XB
// answer with its 1σ (the same layout as hand-eye's YAML).
//
// hand-eye solves AX = XB or AX = ZB (estimation/calibration/hand_eye.h) from paired body and
// camera poses and writes the transforms with their 1σ as YAML. The intrinsics are written
// as OpenCV FileStorage YAML with the key names of OpenCV's
// calibration sample (samples/cpp/calibration.cpp), so OpenCV tools read them unchanged.
// The file is written only on success, and atomically (temporary file + rename), so a
// failed run never leaves a half-written or stale-looking result.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <initializer_list>
#include <iostream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "apps/calibrate_cli.h"
#include "datasets/atomic_file.h"
#include "datasets/dataset.h"
#include "datasets/dataset_error.h"
#include "datasets/number_format.h"
#include "estimation/calibration/hand_eye.h"
#include "estimation/calibration/hand_eye_io.h"
#include "vision/camera_model.h"
#include "vision/intrinsic_calibration.h"

namespace fs = std::filesystem;
using namespace freedog::calibrate_cli;  // NOLINT: this file's subcommands share the CLI helpers

namespace {

bool HasImageExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
}

// --images: a folder (its image files, sorted), a glob pattern, or a single file.
std::vector<std::string> ListImages(const std::string& spec) {
  std::vector<std::string> paths;
  std::error_code ec;
  if (fs::is_directory(spec, ec)) {
    for (const fs::directory_entry& entry : fs::directory_iterator(spec, ec)) {
      if (entry.is_regular_file() && HasImageExtension(entry.path())) paths.push_back(entry.path().string());
    }
    if (ec) throw UserError{"cannot list folder '" + spec + "': " + ec.message()};
    std::sort(paths.begin(), paths.end());
    if (paths.empty()) throw UserError{"no image files (.png, .jpg, .bmp, .tif) in folder '" + spec + "'"};
    return paths;
  }
  if (spec.find_first_of("*?[") != std::string::npos) {
    std::vector<cv::String> matches;
    try {
      cv::glob(spec, matches, false);
    } catch (const cv::Exception&) {
      matches.clear();  // OpenCV throws when the pattern's folder does not exist
    }
    for (const cv::String& m : matches) paths.push_back(m);
    std::sort(paths.begin(), paths.end());
    if (paths.empty()) throw UserError{"no files match '" + spec + "'"};
    return paths;
  }
  if (fs::is_regular_file(spec, ec)) return {spec};
  throw UserError{"'" + spec + "' is neither a folder, a glob pattern nor an image file"};
}

std::vector<std::string> ListDatasetImages(const std::string& dir) {
  const freedog::Dataset dataset = ReadDatasetForCalibration(dir);
  std::vector<std::string> paths;
  for (const freedog::FrameImage& image : dataset.frame_images) paths.push_back(image.source_png);
  if (paths.empty()) throw UserError{"dataset '" + dir + "' has no cam0/ images"};
  return paths;
}

void WriteIntrinsicsYaml(const freedog::IntrinsicCalibrationResult& result, const std::string& out) {
  // The temporary file ends in ".yaml" like `out`, so that cv::FileStorage picks YAML.
  try {
    freedog::WriteFileAtomically(out, [&](const std::string& temporary) {
      cv::FileStorage file(temporary, cv::FileStorage::WRITE);
      if (!file.isOpened()) throw UserError{"cannot write '" + out + "' (folder missing or not writable?)"};
      const freedog::IntrinsicCalibrationOptions& o = result.options;
      file << "calibration_time" << LocalTime();
      file << "nr_of_frames" << result.NumGoodViews();
      file << "image_width" << result.image_width;
      file << "image_height" << result.image_height;
      file << "board_width" << o.board.cols;
      file << "board_height" << o.board.rows;
      file << "square_size" << o.board.square_size;
      file << "fix_aspect_ratio" << static_cast<int>(o.fix_aspect_ratio);
      file << "estimate_k3" << static_cast<int>(o.estimate_k3);
      file << "camera_matrix" << freedog::CameraMatrix(result.camera);
      file << "distortion_coefficients" << freedog::DistortionCoefficients(result.camera);
      // 1σ of fx fy cx cy k1 k2 p1 p2 k3 (cv::calibrateCamera's stdDeviationsIntrinsics).
      const Eigen::Matrix<double, 9, 1> sigma = result.camera_sigma.ToVector();
      cv::Mat sigma_mat(1, 9, CV_64F);
      for (int i = 0; i < 9; ++i) sigma_mat.at<double>(0, i) = sigma(i);
      file << "intrinsics_std_deviations" << sigma_mat;
      file << "avg_reprojection_error" << result.rms_reprojection_error_px;
      std::vector<double> errors;
      std::vector<std::string> used, rejected;
      for (const freedog::CalibrationViewResult& v : result.views) {
        if (v.board_found) {
          errors.push_back(v.rms_reprojection_error_px);
          used.push_back(v.name);
        } else {
          rejected.push_back(v.name);
        }
      }
      file << "per_view_reprojection_errors" << cv::Mat(errors, true);
      file << "views" << used;
      file << "rejected_views" << rejected;
      file.release();
      return true;
    });
  } catch (const cv::Exception& e) {
    throw UserError{"cannot write '" + out + "': " + e.what()};
  } catch (const std::runtime_error& e) {
    throw UserError{e.what()};
  }
}

struct IntrinsicsArgs {
  // Each entry a folder, a glob pattern or an image (an unquoted glob arrives expanded by
  // the shell as many files).
  std::vector<std::string> images;
  std::string dataset;
  std::string board = "9x6";
  double square = 0.025;
  bool fix_aspect = false;
  bool k3 = false;
  int min_views = freedog::IntrinsicCalibrationOptions().min_good_views;
  std::string out;
};

int RunIntrinsics(const IntrinsicsArgs& args) {
  freedog::IntrinsicCalibrationOptions options;
  ParseBoard(args.board, &options.board.cols, &options.board.rows);
  options.board.square_size = args.square;
  options.fix_aspect_ratio = args.fix_aspect;
  options.estimate_k3 = args.k3;
  options.min_good_views = args.min_views;
  std::string error;
  if (!options.IsValid(&error)) throw UserError{error};
  if (args.images.empty() == args.dataset.empty())
    throw UserError{"give exactly one of --images and --dataset"};

  std::vector<std::string> paths;
  if (!args.dataset.empty()) {
    paths = ListDatasetImages(args.dataset);
  } else {
    for (const std::string& spec : args.images) {
      const std::vector<std::string> more = ListImages(spec);
      paths.insert(paths.end(), more.begin(), more.end());
    }
  }
  std::vector<freedog::CalibrationImage> images;
  for (const std::string& path : paths) {
    freedog::CalibrationImage image;
    image.name = fs::path(path).filename().string();
    image.image = cv::imread(path, cv::IMREAD_COLOR);
    if (image.image.empty()) throw UserError{"cannot read image '" + path + "'"};
    images.push_back(std::move(image));
  }

  freedog::IntrinsicCalibrationResult result;
  try {
    result = freedog::CalibrateIntrinsics(images, options);
  } catch (const freedog::CalibrationError& e) {
    throw UserError{std::string("calibration failed: ") + e.what()};
  }
  WriteIntrinsicsYaml(result, args.out);
  std::cout << result.Report() << "wrote " << args.out << "\n";
  return 0;
}

// ---- hand-eye ----

constexpr char kHandEyeHelp[] = R"(Pose files (--format freedog, the default): one pose per line,
    stop px py pz qw qx qy qz
  stop: an integer key (stop index or t_ns) pairing the two files; p in metres; q a unit
  quaternion (w first); separated by spaces, tabs or commas; '#' starts a comment.
  --body-poses holds T_w_b, the body (gripper) pose in the world (robot base): it maps body
  coordinates into the world, p_w = T_w_b p_b. --camera-poses holds T_c_t, the target (board)
  pose in the camera, p_c = T_c_t p_t. Both files must list the same stops.
--format tabb: Amy Tabb's robot-world hand-eye files, --body-poses robot_cali.txt (count, then
  4x4 row-major B_i = T_gripper_base, mm) and --camera-poses cali.txt (count, then per image:
  name, K, R, t in mm of T_camera_board, 8 distortion numbers), paired in file order.
--model ax=xb (eye-in-hand): X = T_b_c, the camera in the body frame (also T_w_t, the target in
  the world). --model ax=zb (robot-world, A_i X = Z B_i with A_i = T_c_t, B_i = T_b_w):
  X = T_t_w (world in the target frame) and Z = T_c_b (body in the camera frame).
The YAML holds each transform as a 4x4, translation [m] and quaternion (w x y z), the 1 sigma of
its translation [m] and rotation [rad, as Exp(d) R in the frame it maps into], scaled by the
a-posteriori variance factor; the residual medians of A_i X = Z B_i; the number of stops. On any
failure nothing is written.
)";

struct HandEyeArgs {
  std::string body_poses;
  std::string camera_poses;
  std::string model = "ax=xb";
  std::string format = "freedog";
  std::string out;
  freedog::HandEyeOptions options;
};

std::string TransformReport(const std::string& name, const freedog::Rigid3d& T,
                            const freedog::TransformSigma& s, bool have_sigma) {
  const Eigen::AngleAxisd aa(T.q);
  std::ostringstream out;
  out << "  " << name << ": t = [" << Fixed(T.t.x(), 4) << ", " << Fixed(T.t.y(), 4) << ", "
      << Fixed(T.t.z(), 4) << "] m";
  if (have_sigma) out << " (1 sigma " << Fixed(s.translation.norm() * 1e3, 2) << " mm)";
  out << ", rotation " << Fixed(aa.angle() * 180.0 / M_PI, 3) << " deg about [" << Fixed(aa.axis().x(), 3)
      << ", " << Fixed(aa.axis().y(), 3) << ", " << Fixed(aa.axis().z(), 3) << "]";
  if (have_sigma) out << " (1 sigma " << Fixed(s.rotation.norm() * 180.0 / M_PI, 3) << " deg)";
  return out.str() + "\n";
}

int RunHandEye(const HandEyeArgs& args) {
  if (args.model != "ax=xb" && args.model != "ax=zb")
    throw UserError{"--model '" + args.model + "': expected ax=xb or ax=zb"};
  if (args.format != "freedog" && args.format != "tabb")
    throw UserError{"--format '" + args.format + "': expected freedog or tabb"};
  std::string error;
  if (!args.options.IsValid(&error)) throw UserError{error};
  // Body poses as T_w_b, camera poses as T_c_t, in stop order.
  std::vector<freedog::Rigid3d> T_w_b, T_c_t;
  try {
    if (args.format == "freedog") {
      freedog::PairPoseLists(freedog::ReadPoseList(args.body_poses), args.body_poses,
                             freedog::ReadPoseList(args.camera_poses), args.camera_poses, &T_w_b, &T_c_t);
    } else {
      for (const freedog::Rigid3d& T_b_w : freedog::ReadTabbRobotPoses(args.body_poses)) {
        T_w_b.push_back(T_b_w.Inverse());
      }
      T_c_t = freedog::ReadTabbCameraPoses(args.camera_poses);
    }
  } catch (const freedog::HandEyeIoError& e) {
    throw UserError{e.what()};
  }
  freedog::HandEyeResult result;
  const bool xb = args.model == "ax=xb";
  std::vector<freedog::Rigid3d> A, B;  // as the residual statistics pose them
  try {
    if (xb) {
      result = freedog::CalibrateHandEyeAXXB(T_w_b, T_c_t, args.options);
    } else {
      std::vector<freedog::Rigid3d> T_b_w;
      for (const freedog::Rigid3d& T : T_w_b) T_b_w.push_back(T.Inverse());
      result = freedog::CalibrateHandEyeAXZB(T_c_t, T_b_w, args.options);
    }
  } catch (const freedog::HandEyeError& e) {
    throw UserError{std::string("calibration failed: ") + e.what()};
  }
  const bool sigma = result.covariance_ok;
  const std::string x_name = xb ? "T_b_c" : "T_t_w", z_name = xb ? "T_w_t" : "T_c_b";
  const std::string x_meaning = xb ? "X: the camera in the body frame, p_b = T_b_c p_c"
                                   : "X: the world in the target frame, p_t = T_t_w p_w";
  const std::string z_meaning =
      xb ? "the target in the world, p_w = T_w_t p_t" : "Z: the body in the camera frame, p_c = T_c_b p_b";
  std::ostringstream yaml;
  yaml << "# freedog-calibrate hand-eye, " << LocalTime() << "\n";
  yaml << "model: " << args.model << "\n";
  yaml << "format: " << args.format << "\n";
  yaml << "body_poses: " << Quoted(args.body_poses) << "\n";
  yaml << "camera_poses: " << Quoted(args.camera_poses) << "\n";
  yaml << "stops: " << result.num_stops << "\n";
  yaml << "transforms:\n";
  yaml << TransformYaml(x_name, "X", x_meaning, result.X, result.X_sigma, sigma);
  yaml << TransformYaml(z_name, xb ? "target" : "Z", z_meaning, result.Z, result.Z_sigma, sigma);
  const freedog::HandEyeResidualStats& r = result.residuals;
  yaml << "residuals:  # of A_i X = Z B_i over the stops"
       << (xb ? " (T_w_b X = T_w_t T_t_c: the camera in the world, two ways)\n" : "\n");
  yaml << "  translation_median_m: " << freedog::FormatDouble(r.translation_median_m) << "\n";
  yaml << "  translation_max_m: " << freedog::FormatDouble(r.translation_max_m) << "\n";
  yaml << "  rotation_median_rad: " << freedog::FormatDouble(r.rotation_median_rad) << "\n";
  yaml << "  rotation_max_rad: " << freedog::FormatDouble(r.rotation_max_rad) << "\n";
  yaml << "sigma_scaled_by_variance_factor: " << (args.options.scale_covariance ? "true" : "false") << "\n";
  yaml << "variance_factor: " << freedog::FormatDouble(result.variance_factor) << "\n";
  yaml << "covariance_ok: " << (sigma ? "true" : "false") << "\n";
  const freedog::HandEyeOptions& o = args.options;
  yaml << "options:\n";
  yaml << "  camera_rotation_sigma_rad: " << freedog::FormatDouble(o.camera_rotation_sigma_rad) << "\n";
  yaml << "  camera_translation_sigma_m: " << freedog::FormatDouble(o.camera_translation_sigma_m) << "\n";
  yaml << "  body_rotation_sigma_rad: " << freedog::FormatDouble(o.body_rotation_sigma_rad) << "\n";
  yaml << "  body_translation_sigma_m: " << freedog::FormatDouble(o.body_translation_sigma_m) << "\n";
  yaml << "  huber_scale: " << freedog::FormatDouble(o.huber_scale) << "\n";
  try {
    freedog::WriteTextFileAtomically(yaml.str(), args.out);
  } catch (const std::runtime_error& e) {
    throw UserError{e.what()};
  }
  std::ostringstream report;
  report << "Hand-eye calibration (" << args.model << "), " << result.num_stops << " stops\n";
  report << TransformReport(x_name, result.X, result.X_sigma, sigma);
  report << TransformReport(z_name, result.Z, result.Z_sigma, sigma);
  report << "residual of A_i X = Z B_i: median " << Fixed(r.translation_median_m * 1e3, 2) << " mm (max "
         << Fixed(r.translation_max_m * 1e3, 2) << "), " << Fixed(r.rotation_median_rad * 180.0 / M_PI, 3)
         << " deg (max " << Fixed(r.rotation_max_rad * 180.0 / M_PI, 3) << ")\n";
  report << "variance factor " << Fixed(result.variance_factor, 3)
         << (sigma ? "" : " (covariance unavailable: no sigma written)") << "\n";
  std::cout << report.str() << "wrote " << args.out << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "freedog-calibrate: offline batch calibration of the camera (intrinsics, hand-eye, extrinsics, "
      "latency)"};
  app.require_subcommand(1);

  IntrinsicsArgs intrinsics;
  CLI::App* cmd_intrinsics = app.add_subcommand(
      "intrinsics", "intrinsic calibration (pinhole + k1 k2 p1 p2 [k3]) from chessboard images");
  CLI::Option* images_option = cmd_intrinsics->add_option("--images", intrinsics.images,
                                                          "folders of images, glob patterns or image files");
  CLI::Option* dataset_option = cmd_intrinsics->add_option("--dataset", intrinsics.dataset,
                                                           "a freedog dataset whose cam0/ images to use");
  images_option->excludes(dataset_option);
  cmd_intrinsics->add_option("--board", intrinsics.board, "inner corners COLSxROWS")->capture_default_str();
  cmd_intrinsics->add_option("--square", intrinsics.square, "square size [m]")->capture_default_str();
  cmd_intrinsics->add_flag("--fix-aspect", intrinsics.fix_aspect, "estimate one focal length (fx = fy)");
  cmd_intrinsics->add_flag("--k3", intrinsics.k3, "also estimate the third radial coefficient k3");
  cmd_intrinsics->add_option("--min-views", intrinsics.min_views, "views with the board needed")
      ->capture_default_str();
  cmd_intrinsics->add_option("--out", intrinsics.out, "output YAML (OpenCV FileStorage)")->required();

  HandEyeArgs hand_eye;
  CLI::App* cmd_hand_eye = app.add_subcommand(
      "hand-eye", "hand-eye calibration from paired body and camera poses (AX = XB or AX = ZB)");
  cmd_hand_eye
      ->add_option("--body-poses", hand_eye.body_poses,
                   "body (gripper) poses T_w_b, or Tabb's robot_cali.txt")
      ->required();
  cmd_hand_eye
      ->add_option("--camera-poses", hand_eye.camera_poses,
                   "target poses in the camera T_c_t, or Tabb's cali.txt")
      ->required();
  cmd_hand_eye->add_option("--model", hand_eye.model, "ax=xb (eye-in-hand) or ax=zb (robot-world)")
      ->capture_default_str();
  cmd_hand_eye->add_option("--format", hand_eye.format, "pose files: freedog or tabb")->capture_default_str();
  cmd_hand_eye
      ->add_option("--camera-rotation-sigma", hand_eye.options.camera_rotation_sigma_rad,
                   "1 sigma of a camera pose's rotation [rad]")
      ->capture_default_str();
  cmd_hand_eye
      ->add_option("--camera-translation-sigma", hand_eye.options.camera_translation_sigma_m,
                   "1 sigma of a camera pose's translation [m]")
      ->capture_default_str();
  cmd_hand_eye
      ->add_option("--body-rotation-sigma", hand_eye.options.body_rotation_sigma_rad,
                   "1 sigma of a body pose's rotation [rad]")
      ->capture_default_str();
  cmd_hand_eye
      ->add_option("--body-translation-sigma", hand_eye.options.body_translation_sigma_m,
                   "1 sigma of a body pose's translation [m]")
      ->capture_default_str();
  cmd_hand_eye->add_option("--huber", hand_eye.options.huber_scale, "Huber loss scale in sigmas (0: off)")
      ->capture_default_str();
  cmd_hand_eye->add_option("--out", hand_eye.out, "output YAML")->required();
  cmd_hand_eye->footer(kHandEyeHelp);

  ExtrinsicsArgs extrinsics;
  CLI::App* cmd_extrinsics = nullptr;
  AddExtrinsicsCommand(&app, &extrinsics, &cmd_extrinsics);
  LatencyArgs latency;
  CLI::App* cmd_latency = nullptr;
  AddLatencyCommand(&app, &latency, &cmd_latency);
  AllArgs all;
  CLI::App* cmd_all = nullptr;
  AddAllCommand(&app, &all, &cmd_all);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*cmd_intrinsics) return RunIntrinsics(intrinsics);
    if (*cmd_hand_eye) return RunHandEye(hand_eye);
    if (*cmd_extrinsics) return RunExtrinsics(extrinsics);
    if (*cmd_latency) return RunLatency(latency);
    if (*cmd_all) return RunAll(all);
  } catch (const UserError& e) {
    std::cerr << "freedog-calibrate: " << e.message << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "freedog-calibrate: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
