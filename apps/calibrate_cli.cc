#include "apps/calibrate_cli.h"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "datasets/dataset_error.h"
#include "datasets/number_format.h"

namespace freedog::calibrate_cli {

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
namespace {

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

}  // namespace

double BoardSquare(double requested, const freedog::Dataset& dataset, double fallback) {
  if (requested > 0.0) return requested;
  const double noted = SquareFromNotes(dataset.info.notes);
  return noted > 0.0 ? noted : fallback;
}

freedog::Rigid3d ToRigid(const freedog::StoredTransform& T) {
  return freedog::Rigid3d(T.rotation.normalized(), T.translation);
}

freedog::Dataset ReadDatasetForCalibration(const std::string& dir) {
  freedog::ReadOptions read;
  read.read_truth = false;  // calibration must not see the simulator's answer
  try {
    return freedog::ReadDataset(dir, read);
  } catch (const freedog::DatasetError& e) {
    throw UserError{"cannot read dataset '" + dir + "': " + e.what()};
  }
}

std::optional<freedog::Calibration> ReadTruthCalibration(const std::string& dir) {
  const std::filesystem::path path = std::filesystem::path(dir) / "truth" / "calibration.yaml";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  try {
    return freedog::ReadCalibrationYaml(path.string(), "truth/calibration.yaml");
  } catch (const freedog::DatasetError& e) {
    std::cerr << "freedog-calibrate: warning: ignoring " << path.string() << ": " << e.what() << "\n";
    return std::nullopt;
  }
}

std::vector<freedog::PlotPanel> LatencyPlotPanels(const freedog::LatencyCurves& curves, double td_s) {
  freedog::PlotPanel before, after;
  before.y_label = "before (stamps)";
  after.y_label = "after (t_stamp + td)";
  before.series = {{"image: corner centroid", curves.image.t_s, curves.image.value},
                   {"legs: foot centroid", curves.legs.t_s, curves.legs.value}};
  std::vector<double> shifted = curves.image.t_s;
  for (double& t : shifted) t += td_s;
  after.series = {{"image at t_stamp + td", shifted, curves.image.value},
                  {"legs", curves.legs.t_s, curves.legs.value}};
  return {before, after};
}

}  // namespace freedog::calibrate_cli
