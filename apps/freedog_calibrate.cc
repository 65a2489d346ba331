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

#include "datasets/atomic_file.h"
#include "datasets/dataset.h"
#include "datasets/dataset_error.h"
#include "datasets/number_format.h"
#include "estimation/calibration/extrinsic_calibration.h"
#include "estimation/calibration/hand_eye.h"
#include "estimation/calibration/hand_eye_io.h"
#include "vision/camera_model.h"
#include "vision/intrinsic_calibration.h"

namespace fs = std::filesystem;

namespace {

// An error with a message for the user; main prints it and exits with status 1.
struct UserError {
  std::string message;
};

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
  freedog::ReadOptions options;
  options.read_truth = false;  // calibration must not see the simulator's answer
  freedog::Dataset dataset;
  try {
    dataset = freedog::ReadDataset(dir, options);
  } catch (const freedog::DatasetError& e) {
    throw UserError{"cannot read dataset '" + dir + "': " + e.what()};
  }
  std::vector<std::string> paths;
  for (const freedog::FrameImage& image : dataset.frame_images) paths.push_back(image.source_png);
  if (paths.empty()) throw UserError{"dataset '" + dir + "' has no cam0/ images"};
  return paths;
}

// "9x6" -> (9, 6).
void ParseBoard(const std::string& text, int* cols, int* rows) {
  const size_t x = text.find_first_of("xX");
  try {
    size_t used_cols = 0, used_rows = 0;
    if (x == std::string::npos) throw std::invalid_argument("no x");
    *cols = std::stoi(text.substr(0, x), &used_cols);
    *rows = std::stoi(text.substr(x + 1), &used_rows);
    if (used_cols != x || used_rows != text.size() - x - 1) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw UserError{"--board '" + text + "': expected COLSxROWS inner corners, e.g. 9x6"};
  }
}

std::string LocalTime() {
  const std::time_t now = std::time(nullptr);
  char buffer[64];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%d %H:%M:%S", std::localtime(&now));
  return buffer;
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

std::string Numbers(std::initializer_list<double> values) {
  std::string text = "[";
  bool first = true;
  for (double v : values) {
    text += (first ? "" : ", ") + freedog::FormatDouble(v);
    first = false;
  }
  return text + "]";
}

std::string TransformYaml(const std::string& name, const std::string& role, const std::string& meaning,
                          const freedog::Rigid3d& T, const freedog::TransformSigma& sigma, bool have_sigma) {
  std::ostringstream out;
  const Eigen::Matrix4d M = T.Matrix();
  out << "  " << name << ":  # " << meaning << "\n";
  out << "    role: " << role << "\n";
  out << "    matrix:\n";
  for (int r = 0; r < 4; ++r) out << "      - " << Numbers({M(r, 0), M(r, 1), M(r, 2), M(r, 3)}) << "\n";
  out << "    translation: " << Numbers({T.t.x(), T.t.y(), T.t.z()}) << "  # m\n";
  out << "    quaternion_wxyz: " << Numbers({T.q.w(), T.q.x(), T.q.y(), T.q.z()}) << "\n";
  if (have_sigma) {
    out << "    translation_sigma: "
        << Numbers({sigma.translation.x(), sigma.translation.y(), sigma.translation.z()})
        << "  # m, 1 sigma\n";
    out << "    rotation_sigma: " << Numbers({sigma.rotation.x(), sigma.rotation.y(), sigma.rotation.z()})
        << "  # rad, 1 sigma\n";
  }
  return out.str();
}

// A YAML single-quoted scalar ('' stands for ').
std::string Quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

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

// ---- extrinsics ----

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
calibrateRobotWorldHandEye (Shah, Li). The table gives the errors against
truth/calibration.yaml when the dataset has one (read only for the report).
--out: our AX = XB result as YAML (T_b_c and T_w_board with 1 sigma, as hand-eye writes), and
the Markdown table next to it (same name, .md). Nothing is written on failure, nor when
our AX = XB 1 sigma exceeds --max-sigma / --max-sigma-deg (motion about nearly one axis).
)";

struct ExtrinsicsArgs {
  std::string dataset;
  std::string out;
  std::string board;    // empty: 9x6
  double square = 0.0;  // 0: from the dataset's notes, else 0.03
  double inlier_distance = freedog::ExtrinsicRansacOptions().inlier_translation_m;
  double max_sigma_m = 0.02;  // refuse our AX = XB answer beyond these 1σ
  double max_sigma_deg = 1.0;
  bool quiet = false;
  // Overrides of the dataset's calibration.yaml: the intrinsics `freedog-calibrate
  // intrinsics` wrote, and the latency td [s]. With the simulator's nominal calibration
  // (focal +-2 %, td +-20 ms) every method ends further from the true T_b_c than the
  // described mount; with the true intrinsics and td they reach 0.05-0.4 mm.
  std::string intrinsics;
  double td_s = std::nan("");  // NaN: calibration.yaml's
};

// The camera of an OpenCV FileStorage YAML as `freedog-calibrate intrinsics` writes it
// (image_width, image_height, camera_matrix, distortion_coefficients).
freedog::CameraIntrinsics ReadIntrinsicsYaml(const std::string& path) {
  cv::FileStorage file;
  try {
    file.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw UserError{"cannot read intrinsics '" + path + "': " + e.what()};
  }
  if (!file.isOpened()) throw UserError{"cannot open intrinsics '" + path + "'"};
  cv::Mat K, d;
  int width = 0, height = 0;
  file["camera_matrix"] >> K;
  file["distortion_coefficients"] >> d;
  file["image_width"] >> width;
  file["image_height"] >> height;
  if (K.rows != 3 || K.cols != 3) throw UserError{path + ": field 'camera_matrix': missing or not 3x3"};
  if (d.total() != 4 && d.total() != 5) {
    throw UserError{path +
                    ": field 'distortion_coefficients': missing or not 4 or 5 values (k1 k2 p1 p2 [k3])"};
  }
  if (width <= 0 || height <= 0)
    throw UserError{path + ": fields 'image_width', 'image_height': missing or not > 0"};
  K.convertTo(K, CV_64F);
  d.convertTo(d, CV_64F);
  // As calibration.yaml's reader: only the zero-skew pinhole form means anything to the model.
  if (K.at<double>(0, 1) != 0.0 || K.at<double>(1, 0) != 0.0 || K.at<double>(2, 0) != 0.0 ||
      K.at<double>(2, 1) != 0.0 || K.at<double>(2, 2) != 1.0) {
    throw UserError{path + ": field 'camera_matrix': expected [fx 0 cx; 0 fy cy; 0 0 1]"};
  }
  freedog::CameraIntrinsics c;
  c.image_width = width;
  c.image_height = height;
  c.fx = K.at<double>(0, 0);
  c.fy = K.at<double>(1, 1);
  c.cx = K.at<double>(0, 2);
  c.cy = K.at<double>(1, 2);
  for (size_t i = 0; i < d.total(); ++i) c.distortion.push_back(d.at<double>(static_cast<int>(i)));
  if (!(c.fx > 0.0) || !(c.fy > 0.0) || !std::isfinite(c.cx) || !std::isfinite(c.cy)) {
    throw UserError{path + ": field 'camera_matrix': focal lengths must be > 0 and the centre finite"};
  }
  return c;
}

// The board square freedog-sim states in dataset.yaml's notes ("scene.board_square=0.03").
double SquareFromNotes(const std::string& notes) {
  const std::string key = "scene.board_square=";
  const size_t at = notes.find(key);
  if (at == std::string::npos) return 0.0;
  try {
    const double value = std::stod(notes.substr(at + key.size()));
    return value > 0.0 && std::isfinite(value) ? value : 0.0;
  } catch (const std::exception&) {
    return 0.0;
  }
}

freedog::Rigid3d ToRigid(const freedog::StoredTransform& T) {
  return freedog::Rigid3d(T.rotation.normalized(), T.translation);
}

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

int RunExtrinsics(const ExtrinsicsArgs& args) {
  freedog::ReadOptions read;
  read.read_truth = false;  // calibration must not see the simulator's answer
  freedog::Dataset dataset;
  try {
    dataset = freedog::ReadDataset(args.dataset, read);
  } catch (const freedog::DatasetError& e) {
    throw UserError{"cannot read dataset '" + args.dataset + "': " + e.what()};
  }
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
  const double noted_square = SquareFromNotes(dataset.info.notes);
  frame_options.board.square_size = args.square > 0.0    ? args.square
                                    : noted_square > 0.0 ? noted_square
                                                         : 0.03;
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
    row.method = "ours AX=XB (written)";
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
  const fs::path truth_path = fs::path(args.dataset) / "truth" / "calibration.yaml";
  std::error_code ec;
  if (fs::is_regular_file(truth_path, ec)) {
    try {
      const freedog::Calibration c =
          freedog::ReadCalibrationYaml(truth_path.string(), "truth/calibration.yaml");
      if (c.T_b_c) truth = ToRigid(*c.T_b_c);
    } catch (const freedog::DatasetError& e) {
      std::cerr << "freedog-calibrate: warning: ignoring " << truth_path.string() << ": " << e.what() << "\n";
    }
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
  report << "\nOurs AX=XB: residual of T_w_b X = T_w_board T_board_c median "
         << Fixed(r.translation_median_m * 1e3, 2) << " mm (max " << Fixed(r.translation_max_m * 1e3, 2)
         << "), " << Fixed(r.rotation_median_rad * 180.0 / M_PI, 3) << " deg (max "
         << Fixed(r.rotation_max_rad * 180.0 / M_PI, 3) << "); variance factor "
         << Fixed(ours.variance_factor, 3)
         << (ours.covariance_ok ? "" : " (covariance unavailable: no sigma)") << ".\n";

  if (!args.out.empty()) {
    const bool sigma = ours.covariance_ok;
    std::ostringstream yaml;
    yaml << "# freedog-calibrate extrinsics, " << LocalTime() << "\n";
    yaml << "model: ax=xb\n";
    yaml << "dataset: " << Quoted(args.dataset) << "\n";
    yaml << "board: {cols: " << frame_options.board.cols << ", rows: " << frame_options.board.rows
         << ", square_size: " << freedog::FormatDouble(frame_options.board.square_size) << "}\n";
    yaml << "td_s: " << freedog::FormatDouble(*dataset.calibration.td_s)
         << "  # calibration.yaml, used as given\n";
    yaml << "stops: " << ours.num_stops << "\n";
    yaml << "transforms:\n";
    yaml << TransformYaml("T_b_c", "X", "X: the camera in the body frame, p_b = T_b_c p_c", ours.X,
                          ours.X_sigma, sigma);
    yaml << TransformYaml("T_w_t", "target", "the board (corner frame) in the world, p_w = T_w_t p_t", ours.Z,
                          ours.Z_sigma, sigma);
    yaml << "residuals:  # of A_i X = Z B_i over the stops (T_w_b X = T_w_t T_t_c: the camera in the world, "
            "two ways)\n";
    yaml << "  translation_median_m: " << freedog::FormatDouble(r.translation_median_m) << "\n";
    yaml << "  translation_max_m: " << freedog::FormatDouble(r.translation_max_m) << "\n";
    yaml << "  rotation_median_rad: " << freedog::FormatDouble(r.rotation_median_rad) << "\n";
    yaml << "  rotation_max_rad: " << freedog::FormatDouble(r.rotation_max_rad) << "\n";
    yaml << "sigma_scaled_by_variance_factor: " << (hand_eye_options.scale_covariance ? "true" : "false")
         << "\n";
    yaml << "variance_factor: " << freedog::FormatDouble(ours.variance_factor) << "\n";
    yaml << "covariance_ok: " << (sigma ? "true" : "false") << "\n";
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

int NotImplemented(const std::string& name) {
  std::cerr << "freedog-calibrate " << name << ": not implemented yet\n";
  return 2;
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
  CLI::App* cmd_extrinsics = app.add_subcommand(
      "extrinsics", "body-to-camera extrinsic T_b_c from a dataset with a mocap-tracked chessboard rig");
  cmd_extrinsics->add_option("dataset", extrinsics.dataset, "the dataset folder")->required();
  cmd_extrinsics->add_option("--out", extrinsics.out, "output YAML (our AX = XB T_b_c with 1 sigma)");
  cmd_extrinsics->add_option("--board", extrinsics.board, "inner corners COLSxROWS (default 9x6)");
  cmd_extrinsics->add_option(
      "--intrinsics", extrinsics.intrinsics,
      "camera intrinsics YAML (as `intrinsics --out` writes it) instead of calibration.yaml's");
  cmd_extrinsics->add_option("--td", extrinsics.td_s, "camera latency td [s] instead of calibration.yaml's");
  cmd_extrinsics->add_option("--square", extrinsics.square,
                             "square size [m] (default: dataset.yaml's scene.board_square, else 0.03)");
  cmd_extrinsics
      ->add_option("--inlier-distance", extrinsics.inlier_distance,
                   "thesis RANSAC: inlier translation distance [m]")
      ->capture_default_str();
  cmd_extrinsics
      ->add_option("--max-sigma", extrinsics.max_sigma_m,
                   "refuse an AX = XB answer whose translation 1 sigma exceeds this [m]")
      ->capture_default_str();
  cmd_extrinsics
      ->add_option("--max-sigma-deg", extrinsics.max_sigma_deg,
                   "refuse an AX = XB answer whose rotation 1 sigma exceeds this [deg]")
      ->capture_default_str();
  cmd_extrinsics->add_flag("-q,--quiet", extrinsics.quiet, "no progress output");
  cmd_extrinsics->footer(kExtrinsicsHelp);
  CLI::App* cmd_latency = app.add_subcommand("latency", "camera latency td (not implemented yet)");
  CLI::App* cmd_all = app.add_subcommand("all", "intrinsics, extrinsics and latency (not implemented yet)");
  for (CLI::App* cmd : {cmd_latency, cmd_all}) cmd->allow_extras();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*cmd_intrinsics) return RunIntrinsics(intrinsics);
    if (*cmd_hand_eye) return RunHandEye(hand_eye);
    if (*cmd_extrinsics) return RunExtrinsics(extrinsics);
    if (*cmd_latency) return NotImplemented("latency");
    if (*cmd_all) return NotImplemented("all");
  } catch (const UserError& e) {
    std::cerr << "freedog-calibrate: " << e.message << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "freedog-calibrate: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
