#include "datasets/yaml_fields.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "datasets/dataset_error.h"
#include "datasets/number_format.h"

namespace freedog {

int YamlLine(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

YamlFile::YamlFile(const std::string& path, const std::string& display_name) : display_name_(display_name) {
  if (!std::filesystem::is_regular_file(path)) {
    throw DatasetError(display_name_, 0, "", "missing file");
  }
  try {
    root_ = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw DatasetError(display_name_, e.mark.is_null() ? 0 : e.mark.line + 1, "",
                       "YAML syntax error: " + e.msg);
  }
  if (!root_.IsMap()) throw DatasetError(display_name_, 1, "", "expected a YAML map");
}

void YamlFile::Fail(const YAML::Node& node, const std::string& field, const std::string& what) const {
  throw DatasetError(display_name_, YamlLine(node), field, what);
}

void YamlFile::CheckMap(const YAML::Node& node, const std::string& field,
                        const std::set<std::string>& allowed) const {
  if (!node.IsMap()) Fail(node, field, "expected a map");
  for (const auto& item : node) {
    const std::string key = item.first.Scalar();
    if (allowed.count(key) == 0) {
      Fail(item.first, field.empty() ? key : field + "." + key, "unknown key");
    }
  }
}

YAML::Node YamlFile::Required(const YAML::Node& parent, const std::string& key,
                              const std::string& field) const {
  const YAML::Node node = parent[key];
  if (!node.IsDefined() || node.IsNull()) Fail(parent, field, "missing required key");
  return node;
}

std::string YamlFile::String(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar()) Fail(node, field, "expected a scalar");
  return node.Scalar();
}

double YamlFile::FiniteDouble(const YAML::Node& node, const std::string& field) const {
  const std::string text = String(node, field);
  double value = 0.0;
  if (!ParseDouble(text, &value)) Fail(node, field, "not a number: '" + text + "'");
  if (!std::isfinite(value)) Fail(node, field, "NaN or infinite value: '" + text + "'");
  return value;
}

int64_t YamlFile::Int64(const YAML::Node& node, const std::string& field) const {
  const std::string text = String(node, field);
  int64_t value = 0;
  if (!ParseInt64(text, &value)) Fail(node, field, "not an integer: '" + text + "'");
  return value;
}

uint64_t YamlFile::Uint64(const YAML::Node& node, const std::string& field) const {
  const std::string text = String(node, field);
  uint64_t value = 0;
  if (!ParseUint64(text, &value)) Fail(node, field, "not a non-negative integer: '" + text + "'");
  return value;
}

Eigen::VectorXd YamlFile::Vector(const YAML::Node& node, const std::string& field, int size) const {
  if (!node.IsSequence()) Fail(node, field, "expected a sequence of numbers");
  if (size >= 0 && static_cast<int>(node.size()) != size) {
    Fail(node, field, "expected " + std::to_string(size) + " numbers, got " + std::to_string(node.size()));
  }
  Eigen::VectorXd values(node.size());
  for (size_t i = 0; i < node.size(); ++i) values[i] = FiniteDouble(node[i], field);
  return values;
}

Eigen::Quaterniond YamlFile::Quaternion(const YAML::Node& node, const std::string& field,
                                        double norm_tolerance) const {
  const Eigen::VectorXd v = Vector(node, field, 4);
  const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
  if (std::abs(q.norm() - 1.0) > norm_tolerance) {
    Fail(node, field, "quaternion [qw, qx, qy, qz] is not unit (norm " + FormatDouble(q.norm()) + ")");
  }
  return q;
}

StoredTransform YamlFile::Transform(const YAML::Node& node, const std::string& field,
                                    double norm_tolerance) const {
  CheckMap(node, field, {"translation", "rotation"});
  StoredTransform T;
  T.translation = Vector(Required(node, "translation", field + ".translation"), field + ".translation", 3);
  T.rotation =
      Quaternion(Required(node, "rotation", field + ".rotation"), field + ".rotation", norm_tolerance);
  return T;
}

void EmitDouble(YAML::Emitter& out, double value) {
  std::string text = FormatDouble(value);
  // YAML 1.1 readers (PyYAML) take "1e-04" for a string: their float needs a '.'.
  const size_t e = text.find('e');
  if (e != std::string::npos && text.find('.') == std::string::npos) text.insert(e, ".0");
  out << text;
}

void EmitVector(YAML::Emitter& out, const Eigen::VectorXd& values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < values.size(); ++i) EmitDouble(out, values[i]);
  out << YAML::EndSeq;
}

void EmitQuaternion(YAML::Emitter& out, const Eigen::Quaterniond& q) {
  EmitVector(out, Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
}

void EmitTransform(YAML::Emitter& out, const StoredTransform& T) {
  out << YAML::BeginMap;
  out << YAML::Key << "translation" << YAML::Value;
  EmitVector(out, T.translation);
  out << YAML::Key << "rotation" << YAML::Value;
  EmitQuaternion(out, T.rotation);
  out << YAML::EndMap;
}

void WriteYamlText(const YAML::Emitter& out, const std::string& path, const std::string& display_name) {
  if (!out.good()) throw DatasetError(display_name, 0, "", "YAML emitter: " + out.GetLastError());
  std::ofstream stream(path);
  stream << out.c_str() << "\n";
  stream.close();
  if (!stream) throw DatasetError(display_name, 0, "", "cannot write file");
}

}  // namespace freedog
