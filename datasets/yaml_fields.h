#ifndef FREEDOG_DATASETS_YAML_FIELDS_H_
#define FREEDOG_DATASETS_YAML_FIELDS_H_

#include <cstdint>
#include <set>
#include <string>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datasets/calibration.h"

namespace freedog {

// Helpers shared by the YAML readers of dataset.yaml, calibration.yaml and markers.yaml: every failure
// throws DatasetError naming the file, the 1-based line of the offending node and the key
// path ("camera.camera_matrix"). Numbers are parsed from the scalar text with the same
// strict parser as the CSV files (yaml-cpp's own conversion accepts trailing junk).
class YamlFile {
 public:
  // Loads `path`; a missing file or a syntax error throws.
  YamlFile(const std::string& path, const std::string& display_name);

  const YAML::Node& root() const { return root_; }
  const std::string& display_name() const { return display_name_; }

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& field, const std::string& what) const;

  // The node must be a map whose keys are all in `allowed`.
  void CheckMap(const YAML::Node& node, const std::string& field, const std::set<std::string>& allowed) const;
  // `parent[key]`, throwing if absent.
  YAML::Node Required(const YAML::Node& parent, const std::string& key, const std::string& field) const;

  std::string String(const YAML::Node& node, const std::string& field) const;
  double FiniteDouble(const YAML::Node& node, const std::string& field) const;
  int64_t Int64(const YAML::Node& node, const std::string& field) const;
  uint64_t Uint64(const YAML::Node& node, const std::string& field) const;
  // A sequence of exactly `size` finite numbers (size < 0: any length).
  Eigen::VectorXd Vector(const YAML::Node& node, const std::string& field, int size) const;
  // [qw, qx, qy, qz] with |q| within `norm_tolerance` of 1; not renormalised.
  Eigen::Quaterniond Quaternion(const YAML::Node& node, const std::string& field,
                                double norm_tolerance) const;
  // {translation: [x, y, z], rotation: [qw, qx, qy, qz]}, the quaternion as Quaternion().
  StoredTransform Transform(const YAML::Node& node, const std::string& field, double norm_tolerance) const;

 private:
  std::string display_name_;
  YAML::Node root_;
};

// 1-based line of a node, 0 if unknown.
int YamlLine(const YAML::Node& node);

// Emits numbers as exact text (17 significant digits) in flow sequences.
void EmitDouble(YAML::Emitter& out, double value);
void EmitVector(YAML::Emitter& out, const Eigen::VectorXd& values);
void EmitQuaternion(YAML::Emitter& out, const Eigen::Quaterniond& q);
void EmitTransform(YAML::Emitter& out, const StoredTransform& T);

// Writes the emitter's text to `path`, throwing DatasetError on I/O failure.
void WriteYamlText(const YAML::Emitter& out, const std::string& path, const std::string& display_name);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_YAML_FIELDS_H_
