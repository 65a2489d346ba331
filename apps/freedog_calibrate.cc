// freedog-calibrate: offline batch calibration of the robot's camera (§5.2.2, §5.2.3).
//
//   freedog-calibrate intrinsics --images DIR|GLOB --board 9x6 --square 0.025 --out camera.yaml
//   freedog-calibrate intrinsics --dataset DIR ...         (the dataset's cam0/ stills)
//
// The intrinsics are written as OpenCV FileStorage YAML with the key names of OpenCV's
// calibration sample (samples/cpp/calibration.cpp), so OpenCV tools read them unchanged.
// The file is written only on success, and atomically (temporary file + rename), so a
// failed run never leaves a half-written or stale-looking result.
#include <algorithm>
#include <cctype>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "datasets/atomic_file.h"
#include "datasets/dataset.h"
#include "datasets/dataset_error.h"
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

int NotImplemented(const std::string& name) {
  std::cerr << "freedog-calibrate " << name << ": not implemented yet\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "freedog-calibrate: offline batch calibration of the camera (intrinsics, extrinsics, latency)"};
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

  CLI::App* cmd_extrinsics =
      app.add_subcommand("extrinsics", "body-to-camera extrinsic T_b_c (not implemented yet)");
  CLI::App* cmd_latency = app.add_subcommand("latency", "camera latency td (not implemented yet)");
  CLI::App* cmd_all = app.add_subcommand("all", "intrinsics, extrinsics and latency (not implemented yet)");
  for (CLI::App* cmd : {cmd_extrinsics, cmd_latency, cmd_all}) cmd->allow_extras();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*cmd_intrinsics) return RunIntrinsics(intrinsics);
    if (*cmd_extrinsics) return NotImplemented("extrinsics");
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
