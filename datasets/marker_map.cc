#include "datasets/marker_map.h"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "datasets/atomic_file.h"
#include "datasets/dataset_error.h"
#include "datasets/number_format.h"
#include "datasets/yaml_fields.h"

namespace freedog {
namespace {

constexpr const char* kColorBandFamily = "color_band";

// A sigma: finite and >= 0 (0 is an exact pose).
double ReadSigma(const YamlFile& file, const YAML::Node& node, const std::string& field) {
  const double sigma = file.FiniteDouble(node, field);
  if (!(sigma >= 0.0)) file.Fail(node, field, "expected >= 0, got " + FormatDouble(sigma));
  return sigma;
}

MapLandmark ReadLandmark(const YamlFile& file, const YAML::Node& node, const std::string& field,
                         double quaternion_norm_tolerance) {
  file.CheckMap(node, field, {"family", "id", "T_w_m", "position_sigma_m", "rotation_sigma_rad"});
  MapLandmark landmark;
  const YAML::Node family = file.Required(node, "family", field + ".family");
  landmark.family = file.String(family, field + ".family");
  if (landmark.family.empty()) file.Fail(family, field + ".family", "empty family");
  const YAML::Node id = file.Required(node, "id", field + ".id");
  const int64_t id_value = file.Int64(id, field + ".id");
  if (id_value < 0 || id_value > std::numeric_limits<int>::max()) {
    file.Fail(id, field + ".id", "expected a non-negative integer");
  }
  landmark.id = static_cast<int>(id_value);
  landmark.T_w_m = file.Transform(file.Required(node, "T_w_m", field + ".T_w_m"), field + ".T_w_m",
                                  quaternion_norm_tolerance);
  if (const YAML::Node sigma = node["position_sigma_m"]) {
    landmark.position_sigma_m = ReadSigma(file, sigma, field + ".position_sigma_m");
  }
  if (const YAML::Node sigma = node["rotation_sigma_rad"]) {
    landmark.rotation_sigma_rad = ReadSigma(file, sigma, field + ".rotation_sigma_rad");
  }
  return landmark;
}

// A problem with one landmark found by CheckLandmarks: its index (-1: none), the key at fault.
struct LandmarkProblem {
  int index = -1;
  std::string key;
  std::string reason;
};

// The checks the reader makes across landmarks, shared with the writer: (family, id) unique,
// every family one the map says how to detect, and a coloured-band landmark naming a marker
// of the library (its band sizes define the frame M).
LandmarkProblem CheckLandmarks(const MarkerMap& map) {
  const std::set<std::string> families(map.apriltag_families.begin(), map.apriltag_families.end());
  std::set<std::pair<std::string, int>> seen;
  for (size_t i = 0; i < map.landmarks.size(); ++i) {
    const MapLandmark& l = map.landmarks[i];
    const int index = static_cast<int>(i);
    const std::string name = l.family + " " + std::to_string(l.id);
    if (!seen.insert({l.family, l.id}).second) return {index, "id", "duplicate landmark " + name};
    if (l.family == kColorBandFamily) {
      if (map.color_band_library.FindById(l.id) == nullptr) {
        return {index, "id", name + " is not in color_band_library"};
      }
    } else if (families.count(l.family) == 0) {
      return {index, "family", "'" + l.family + "' is neither color_band nor in apriltag_families"};
    }
  }
  return {};
}

void CheckForWriting(const MarkerMap& map, const std::string& display_name) {
  auto fail = [&](const std::string& field, const std::string& reason) {
    throw DatasetError(display_name, 0, field, reason);
  };
  std::string error;
  if (!map.color_band_library.markers.empty() && !map.color_band_library.IsValid(&error)) {
    fail("color_band_library", error);
  }
  std::set<std::string> families;
  for (const std::string& family : map.apriltag_families) {
    if (family.empty() || family == kColorBandFamily || !families.insert(family).second) {
      fail("apriltag_families", "empty, reserved or repeated family '" + family + "'");
    }
  }
  if (!std::isfinite(map.apriltag_size_m) || map.apriltag_size_m < 0.0 ||
      (!map.apriltag_families.empty() && !(map.apriltag_size_m > 0.0))) {
    fail("apriltag_size_m", "expected > 0 with apriltag_families (and never negative)");
  }
  for (size_t i = 0; i < map.landmarks.size(); ++i) {
    const MapLandmark& l = map.landmarks[i];
    const std::string field = "landmarks[" + std::to_string(i) + "]";
    if (l.family.empty()) fail(field + ".family", "empty family");
    if (l.id < 0) fail(field + ".id", "expected a non-negative integer");
    if (!l.T_w_m.translation.allFinite() || !l.T_w_m.rotation.coeffs().allFinite() ||
        std::abs(l.T_w_m.rotation.norm() - 1.0) > 1e-6) {
      fail(field + ".T_w_m", "expected a finite translation and a unit quaternion");
    }
    if (!std::isfinite(l.position_sigma_m) || l.position_sigma_m < 0.0)
      fail(field + ".position_sigma_m", "expected finite and >= 0");
    if (!std::isfinite(l.rotation_sigma_rad) || l.rotation_sigma_rad < 0.0)
      fail(field + ".rotation_sigma_rad", "expected finite and >= 0");
  }
  const LandmarkProblem problem = CheckLandmarks(map);
  if (problem.index >= 0)
    fail("landmarks[" + std::to_string(problem.index) + "]." + problem.key, problem.reason);
}

}  // namespace

MarkerMap ReadMarkerMapYaml(const std::string& path, const std::string& display_name,
                            double quaternion_norm_tolerance) {
  const YamlFile file(path, display_name);
  const YAML::Node& root = file.root();
  file.CheckMap(root, "", {"color_band_library", "apriltag_families", "apriltag_size_m", "landmarks"});
  MarkerMap map;

  if (const YAML::Node library = root["color_band_library"]) {
    try {
      map.color_band_library = ParseColorBandMarkerLibraryNode(library, display_name, "color_band_library");
    } catch (const ColorBandLibraryError& e) {
      throw DatasetError(display_name, e.line(), e.key(), e.reason());
    }
  }

  const YAML::Node families = root["apriltag_families"];
  if (families) {
    if (!families.IsSequence()) file.Fail(families, "apriltag_families", "expected a sequence of names");
    std::set<std::string> seen;
    for (size_t i = 0; i < families.size(); ++i) {
      const std::string field = "apriltag_families[" + std::to_string(i) + "]";
      const std::string family = file.String(families[i], field);
      if (family.empty() || family == kColorBandFamily) {
        file.Fail(families[i], field, "empty or reserved family name '" + family + "'");
      }
      if (!seen.insert(family).second) file.Fail(families[i], field, "family '" + family + "' listed twice");
      map.apriltag_families.push_back(family);
    }
  }
  if (const YAML::Node size = root["apriltag_size_m"]) {
    map.apriltag_size_m = file.FiniteDouble(size, "apriltag_size_m");
    if (!(map.apriltag_size_m > 0.0)) file.Fail(size, "apriltag_size_m", "expected > 0");
  }
  if (!map.apriltag_families.empty() && !(map.apriltag_size_m > 0.0)) {
    file.Fail(families, "apriltag_size_m", "apriltag_families given without a positive apriltag_size_m");
  }

  if (const YAML::Node landmarks = root["landmarks"]) {
    if (!landmarks.IsSequence()) file.Fail(landmarks, "landmarks", "expected a sequence");
    for (size_t i = 0; i < landmarks.size(); ++i) {
      map.landmarks.push_back(ReadLandmark(file, landmarks[i], "landmarks[" + std::to_string(i) + "]",
                                           quaternion_norm_tolerance));
    }
    const LandmarkProblem problem = CheckLandmarks(map);
    if (problem.index >= 0) {
      file.Fail(landmarks[static_cast<size_t>(problem.index)][problem.key],
                "landmarks[" + std::to_string(problem.index) + "]." + problem.key, problem.reason);
    }
  }
  return map;
}

void WriteMarkerMapYaml(const MarkerMap& map, const std::string& path, const std::string& display_name) {
  CheckForWriting(map, display_name);
  YAML::Emitter out;
  out << YAML::BeginMap;
  if (!map.color_band_library.markers.empty()) {
    out << YAML::Key << "color_band_library" << YAML::Value;
    EmitColorBandMarkerLibrary(out, map.color_band_library);
  }
  if (!map.apriltag_families.empty()) {
    out << YAML::Key << "apriltag_families" << YAML::Value << YAML::Flow << map.apriltag_families;
  }
  if (map.apriltag_size_m > 0.0) {
    out << YAML::Key << "apriltag_size_m" << YAML::Value;
    EmitDouble(out, map.apriltag_size_m);
  }
  if (!map.landmarks.empty()) {
    out << YAML::Key << "landmarks" << YAML::Value << YAML::BeginSeq;
    for (const MapLandmark& l : map.landmarks) {
      out << YAML::BeginMap;
      out << YAML::Key << "family" << YAML::Value << l.family;
      out << YAML::Key << "id" << YAML::Value << l.id;
      out << YAML::Key << "T_w_m" << YAML::Value;
      EmitTransform(out, l.T_w_m);
      out << YAML::Key << "position_sigma_m" << YAML::Value;
      EmitDouble(out, l.position_sigma_m);
      out << YAML::Key << "rotation_sigma_rad" << YAML::Value;
      EmitDouble(out, l.rotation_sigma_rad);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  if (!out.good()) throw DatasetError(display_name, 0, "", "YAML emitter: " + out.GetLastError());
  // An empty map is written as "{}" so that the file is still a YAML map.
  try {
    WriteTextFileAtomically(std::string(out.c_str()) + "\n", path);
  } catch (const std::runtime_error& e) {
    throw DatasetError(display_name, 0, "", e.what());
  }
}

}  // namespace freedog
