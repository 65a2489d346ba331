#include "datasets/calibration.h"

#include <cmath>

#include "datasets/dataset_error.h"
#include "datasets/yaml_fields.h"

namespace freedog {
namespace {

// OpenCV / ROS matrix block {rows, cols, data}.
Eigen::VectorXd ReadMatrixData(const YamlFile& file, const YAML::Node& node, const std::string& field,
                               int rows, int cols) {
  file.CheckMap(node, field, {"rows", "cols", "data"});
  const int64_t r = file.Int64(file.Required(node, "rows", field + ".rows"), field + ".rows");
  const int64_t c = file.Int64(file.Required(node, "cols", field + ".cols"), field + ".cols");
  if (r != rows || (cols > 0 && c != cols) || c <= 0) {
    file.Fail(node, field, "unexpected matrix size " + std::to_string(r) + "x" + std::to_string(c));
  }
  return file.Vector(file.Required(node, "data", field + ".data"), field + ".data", static_cast<int>(r * c));
}

CameraIntrinsics ReadIntrinsics(const YamlFile& file, const YAML::Node& camera) {
  CameraIntrinsics K;
  const int64_t width =
      file.Int64(file.Required(camera, "image_width", "camera.image_width"), "camera.image_width");
  const int64_t height =
      file.Int64(file.Required(camera, "image_height", "camera.image_height"), "camera.image_height");
  if (width <= 0 || height <= 0 || width > 1 << 20 || height > 1 << 20) {
    file.Fail(camera, "camera.image_width", "image size must be positive");
  }
  K.image_width = static_cast<int>(width);
  K.image_height = static_cast<int>(height);

  const YAML::Node matrix_node = file.Required(camera, "camera_matrix", "camera.camera_matrix");
  const Eigen::VectorXd m = ReadMatrixData(file, matrix_node, "camera.camera_matrix", 3, 3);
  // Only the pinhole form with zero skew is meaningful to the camera model.
  if (m[1] != 0.0 || m[3] != 0.0 || m[6] != 0.0 || m[7] != 0.0 || m[8] != 1.0) {
    file.Fail(matrix_node, "camera.camera_matrix", "expected [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  if (!(m[0] > 0.0) || !(m[4] > 0.0)) {
    file.Fail(matrix_node, "camera.camera_matrix", "focal lengths must be positive");
  }
  K.fx = m[0];
  K.cx = m[2];
  K.fy = m[4];
  K.cy = m[5];

  if (camera["distortion_model"]) {
    const std::string model = file.String(camera["distortion_model"], "camera.distortion_model");
    if (model != "plumb_bob") {
      file.Fail(camera["distortion_model"], "camera.distortion_model",
                "unsupported distortion model '" + model + "' (expected plumb_bob)");
    }
  }
  const YAML::Node dist_node =
      file.Required(camera, "distortion_coefficients", "camera.distortion_coefficients");
  const Eigen::VectorXd d = ReadMatrixData(file, dist_node, "camera.distortion_coefficients", 1, -1);
  if (d.size() != 4 && d.size() != 5) {
    file.Fail(dist_node, "camera.distortion_coefficients", "expected 4 or 5 coefficients");
  }
  K.distortion.assign(d.data(), d.data() + d.size());
  return K;
}

void EmitMatrixData(YAML::Emitter& out, int rows, int cols, const Eigen::VectorXd& data) {
  out << YAML::BeginMap;
  out << YAML::Key << "rows" << YAML::Value << rows;
  out << YAML::Key << "cols" << YAML::Value << cols;
  out << YAML::Key << "data" << YAML::Value;
  EmitVector(out, data);
  out << YAML::EndMap;
}

}  // namespace

Eigen::Isometry3d StoredTransform::ToIsometry() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation.normalized().toRotationMatrix();
  T.translation() = translation;
  return T;
}

StoredTransform StoredTransform::FromIsometry(const Eigen::Isometry3d& T) {
  StoredTransform stored;
  stored.translation = T.translation();
  stored.rotation = Eigen::Quaterniond(T.linear()).normalized();
  return stored;
}

bool ReadNoise(const Calibration& calibration, const std::string& key, double* value) {
  const auto it = calibration.noise.find(key);
  if (it == calibration.noise.end()) return false;
  *value = it->second;
  return true;
}

int64_t CameraTrueTimeNs(int64_t stamp_ns, double td_s) {
  return stamp_ns + static_cast<int64_t>(std::llround(td_s * 1e9));
}

Calibration ReadCalibrationYaml(const std::string& path, const std::string& display_name,
                                double quaternion_norm_tolerance) {
  const YamlFile file(path, display_name);
  const YAML::Node& root = file.root();
  file.CheckMap(root, "", {"camera", "imu", "noise", "sigma"});
  Calibration calibration;

  if (const YAML::Node camera = root["camera"]) {
    file.CheckMap(camera, "camera",
                  {"image_width", "image_height", "camera_matrix", "distortion_model",
                   "distortion_coefficients", "T_b_c", "td_s"});
    calibration.camera = ReadIntrinsics(file, camera);
    calibration.T_b_c = file.Transform(file.Required(camera, "T_b_c", "camera.T_b_c"), "camera.T_b_c",
                                       quaternion_norm_tolerance);
    calibration.td_s = file.FiniteDouble(file.Required(camera, "td_s", "camera.td_s"), "camera.td_s");
  }
  if (const YAML::Node imu = root["imu"]) {
    file.CheckMap(imu, "imu", {"T_b_i"});
    calibration.T_b_i =
        file.Transform(file.Required(imu, "T_b_i", "imu.T_b_i"), "imu.T_b_i", quaternion_norm_tolerance);
  }
  for (const char* key : {"noise", "sigma"}) {
    const YAML::Node map = root[key];
    if (!map) continue;
    if (!map.IsMap()) file.Fail(map, key, "expected a map name -> value");
    std::map<std::string, double>& out = std::string(key) == "noise" ? calibration.noise : calibration.sigma;
    for (const auto& item : map) {
      const std::string name = item.first.Scalar();
      out[name] = file.FiniteDouble(item.second, std::string(key) + "." + name);
      if (std::string(key) == "sigma" && !(out[name] >= 0.0))
        file.Fail(item.second, "sigma." + name, "expected >= 0");
    }
  }
  return calibration;
}

void WriteCalibrationYaml(const Calibration& calibration, const std::string& path,
                          const std::string& display_name) {
  const bool has_camera = calibration.camera.has_value();
  if (has_camera != calibration.T_b_c.has_value() || has_camera != calibration.td_s.has_value()) {
    throw DatasetError(display_name, 0, "camera",
                       "camera, T_b_c and td_s must be set together or not at all");
  }
  YAML::Emitter out;
  out << YAML::BeginMap;
  if (has_camera) {
    const CameraIntrinsics& K = *calibration.camera;
    if (K.distortion.size() != 4 && K.distortion.size() != 5) {
      throw DatasetError(display_name, 0, "camera.distortion_coefficients", "expected 4 or 5 coefficients");
    }
    out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "image_width" << YAML::Value << K.image_width;
    out << YAML::Key << "image_height" << YAML::Value << K.image_height;
    out << YAML::Key << "camera_matrix" << YAML::Value;
    Eigen::VectorXd k(9);
    k << K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0;
    EmitMatrixData(out, 3, 3, k);
    out << YAML::Key << "distortion_model" << YAML::Value << "plumb_bob";
    out << YAML::Key << "distortion_coefficients" << YAML::Value;
    EmitMatrixData(out, 1, static_cast<int>(K.distortion.size()),
                   Eigen::Map<const Eigen::VectorXd>(K.distortion.data(), K.distortion.size()));
    out << YAML::Key << "T_b_c" << YAML::Value;
    EmitTransform(out, *calibration.T_b_c);
    out << YAML::Key << "td_s" << YAML::Value;
    EmitDouble(out, *calibration.td_s);
    out << YAML::Comment("[s], t_true = t_stamp + td_s");
    out << YAML::EndMap;
  }
  if (calibration.T_b_i) {
    out << YAML::Key << "imu" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "T_b_i" << YAML::Value;
    EmitTransform(out, *calibration.T_b_i);
    out << YAML::EndMap;
  }
  for (const auto& [key, map] :
       {std::pair<const char*, const std::map<std::string, double>*>{"noise", &calibration.noise},
        {"sigma", &calibration.sigma}}) {
    if (map->empty()) continue;
    out << YAML::Key << key << YAML::Value << YAML::BeginMap;
    for (const auto& [name, value] : *map) {
      out << YAML::Key << name << YAML::Value;
      EmitDouble(out, value);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  WriteYamlText(out, path, display_name);
}

}  // namespace freedog
