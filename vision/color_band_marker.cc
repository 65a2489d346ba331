#include "vision/color_band_marker.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace freedog {

char BandColorLetter(BandColor color) {
  switch (color) {
    case BandColor::kRed:
      return 'R';
    case BandColor::kGreen:
      return 'G';
    case BandColor::kBlue:
      return 'B';
  }
  return '?';
}

std::string ColorBandMarker::ColorOrder() const {
  std::string s;
  for (const ColorBand& b : bands) s += BandColorLetter(b.color);
  return s;
}

double ColorBandMarker::Length() const {
  double length = 0.0;
  for (const ColorBand& b : bands) length += b.width;
  return length + gap * std::max<int>(0, static_cast<int>(bands.size()) - 1);
}

double ColorBandMarker::BandCenterX(int band) const {
  double x = -0.5 * Length();
  for (int i = 0; i < band; ++i) x += bands[i].width + gap;
  return x + 0.5 * bands[band].width;
}

std::vector<Eigen::Vector3d> ColorBandMarker::Corners() const {
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < static_cast<int>(bands.size()); ++i) {
    const double cx = BandCenterX(i), hw = 0.5 * bands[i].width, hh = 0.5 * bands[i].height;
    corners.emplace_back(cx - hw, hh, 0.0);
    corners.emplace_back(cx + hw, hh, 0.0);
    corners.emplace_back(cx + hw, -hh, 0.0);
    corners.emplace_back(cx - hw, -hh, 0.0);
  }
  return corners;
}

bool ColorBandMarker::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "ColorBandMarker " + std::to_string(id) + ": " + what;
    return false;
  };
  if (bands.size() < 2) return fail("needs at least 2 bands");
  for (const ColorBand& b : bands) {
    if (!(b.width > 0.0) || !(b.height > 0.0) || !std::isfinite(b.width) || !std::isfinite(b.height)) {
      return fail("band sizes must be positive");
    }
  }
  if (!(gap > 0.0) || !std::isfinite(gap))
    return fail("gap must be positive (bands of one colour must not merge)");
  if (!T_marker_object.t.allFinite() || std::abs(T_marker_object.q.norm() - 1.0) > 1e-6) {
    return fail("T_marker_object must be finite with a unit quaternion");
  }
  return true;
}

const ColorBandMarker* ColorBandMarkerLibrary::FindById(int id) const {
  for (const ColorBandMarker& m : markers) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

const ColorBandMarker* ColorBandMarkerLibrary::FindByColorOrder(const std::string& order,
                                                                bool* reversed) const {
  const std::string backwards(order.rbegin(), order.rend());
  for (const ColorBandMarker& m : markers) {
    const std::string o = m.ColorOrder();
    if (o == order || o == backwards) {
      if (reversed) *reversed = (o != order);
      return &m;
    }
  }
  return nullptr;
}

std::vector<int> ColorBandMarkerLibrary::BandCounts() const {
  std::set<int> counts;
  for (const ColorBandMarker& m : markers) counts.insert(static_cast<int>(m.bands.size()));
  return std::vector<int>(counts.begin(), counts.end());
}

bool ColorBandMarkerLibrary::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "ColorBandMarkerLibrary: " + what;
    return false;
  };
  if (markers.empty()) return fail("no markers");
  std::set<int> ids;
  std::set<std::string> orders;
  for (const ColorBandMarker& m : markers) {
    if (!m.IsValid(error)) return false;
    if (!ids.insert(m.id).second) return fail("duplicate id " + std::to_string(m.id));
    const std::string o = m.ColorOrder();
    const std::string r(o.rbegin(), o.rend());
    if (o == r) return fail("marker " + std::to_string(m.id) + ": palindromic colour order " + o);
    if (orders.count(o) || orders.count(r)) {
      return fail("marker " + std::to_string(m.id) + ": colour order " + o + " (or its reverse) used twice");
    }
    orders.insert(o);
  }
  return true;
}

std::vector<std::string> CanonicalColorOrders(int num_bands) {
  std::vector<std::string> out;
  if (num_bands < 2 || num_bands > 12) return out;
  int total = 1;
  for (int i = 0; i < num_bands; ++i) total *= 3;
  const char letters[3] = {'B', 'G', 'R'};  // lexicographic order
  for (int code = 0; code < total; ++code) {
    std::string s(num_bands, ' ');
    int c = code;
    for (int i = num_bands - 1; i >= 0; --i, c /= 3) s[i] = letters[c % 3];
    const std::string r(s.rbegin(), s.rend());
    if (s < r) out.push_back(s);
  }
  return out;
}

namespace {

[[noreturn]] void Fail(const std::string& source, const YAML::Node& node, const std::string& key,
                       const std::string& what) {
  const int line = node.IsDefined() && !node.Mark().is_null() ? node.Mark().line + 1 : 0;
  throw ColorBandLibraryError(source, line, key, what);
}

double Number(const std::string& source, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) Fail(source, node, key, "expected a number");
  std::istringstream in(node.Scalar());
  double v = 0.0;
  in >> v;
  if (in.fail() || !in.eof() || !std::isfinite(v))
    Fail(source, node, key, "'" + node.Scalar() + "' is not a finite number");
  return v;
}

void CheckKeys(const std::string& source, const YAML::Node& node, const std::string& key,
               const std::set<std::string>& allowed) {
  if (!node.IsMap()) Fail(source, node, key, "expected a map");
  for (const auto& kv : node) {
    const std::string k = kv.first.Scalar();
    if (!allowed.count(k)) Fail(source, kv.first, key.empty() ? k : key + "." + k, "unknown key");
  }
}

YAML::Node Required(const std::string& source, const YAML::Node& parent, const std::string& name,
                    const std::string& key) {
  const YAML::Node n = parent[name];
  if (!n.IsDefined()) Fail(source, parent, key, "missing key '" + name + "'");
  return n;
}

}  // namespace

ColorBandMarkerLibrary ParseColorBandMarkerLibrary(const std::string& yaml_text,
                                                   const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ColorBandLibraryError(source_name, e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
  return ParseColorBandMarkerLibraryNode(root, source_name);
}

ColorBandMarkerLibrary ParseColorBandMarkerLibraryNode(const YAML::Node& root, const std::string& source_name,
                                                       const std::string& key_prefix) {
  const std::string prefix = key_prefix.empty() ? "" : key_prefix + ".";
  CheckKeys(source_name, root, key_prefix, {"markers"});
  const YAML::Node list = Required(source_name, root, "markers", prefix + "markers");
  if (!list.IsSequence()) Fail(source_name, list, prefix + "markers", "expected a sequence");
  ColorBandMarkerLibrary library;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node m = list[i];
    const std::string key = prefix + "markers[" + std::to_string(i) + "]";
    CheckKeys(source_name, m, key, {"id", "colors", "band_sizes", "gap", "T_marker_object"});
    ColorBandMarker marker;
    const YAML::Node id = Required(source_name, m, "id", key);
    const double id_value = Number(source_name, id, key + ".id");
    if (id_value != std::floor(id_value) || id_value < 0 || id_value > 1e9) {
      Fail(source_name, id, key + ".id", "must be a non-negative integer");
    }
    marker.id = static_cast<int>(id_value);
    const YAML::Node colors = Required(source_name, m, "colors", key);
    const std::string letters = colors.IsScalar() ? colors.Scalar() : "";
    const YAML::Node sizes = Required(source_name, m, "band_sizes", key);
    if (!sizes.IsSequence() || sizes.size() != letters.size()) {
      Fail(source_name, sizes, key + ".band_sizes", "needs one [width, height] per colour letter");
    }
    for (size_t b = 0; b < letters.size(); ++b) {
      ColorBand band;
      switch (letters[b]) {
        case 'R':
          band.color = BandColor::kRed;
          break;
        case 'G':
          band.color = BandColor::kGreen;
          break;
        case 'B':
          band.color = BandColor::kBlue;
          break;
        default:
          Fail(source_name, colors, key + ".colors", "letters must be R, G or B, got '" + letters + "'");
      }
      const YAML::Node wh = sizes[b];
      const std::string k = key + ".band_sizes[" + std::to_string(b) + "]";
      if (!wh.IsSequence() || wh.size() != 2) Fail(source_name, wh, k, "expected [width, height]");
      band.width = Number(source_name, wh[0], k);
      band.height = Number(source_name, wh[1], k);
      marker.bands.push_back(band);
    }
    if (m["gap"].IsDefined()) marker.gap = Number(source_name, m["gap"], key + ".gap");
    if (m["T_marker_object"].IsDefined()) {
      const YAML::Node t = m["T_marker_object"];
      const std::string k = key + ".T_marker_object";
      CheckKeys(source_name, t, k, {"translation", "rotation"});
      const YAML::Node tr = Required(source_name, t, "translation", k);
      const YAML::Node rot = Required(source_name, t, "rotation", k);
      if (!tr.IsSequence() || tr.size() != 3) Fail(source_name, tr, k + ".translation", "expected [x, y, z]");
      if (!rot.IsSequence() || rot.size() != 4)
        Fail(source_name, rot, k + ".rotation", "expected [qw, qx, qy, qz]");
      Eigen::Quaterniond q(
          Number(source_name, rot[0], k + ".rotation"), Number(source_name, rot[1], k + ".rotation"),
          Number(source_name, rot[2], k + ".rotation"), Number(source_name, rot[3], k + ".rotation"));
      if (std::abs(q.norm() - 1.0) > 1e-3)
        Fail(source_name, rot, k + ".rotation", "quaternion norm must be 1");
      q.normalize();
      marker.T_marker_object =
          Rigid3d(q, Eigen::Vector3d(Number(source_name, tr[0], k), Number(source_name, tr[1], k),
                                     Number(source_name, tr[2], k)));
    }
    std::string error;
    if (!marker.IsValid(&error)) Fail(source_name, m, key, error);
    library.markers.push_back(marker);
  }
  std::string error;
  if (!library.IsValid(&error)) Fail(source_name, list, prefix + "markers", error);
  return library;
}

ColorBandMarkerLibrary LoadColorBandMarkerLibrary(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read marker library '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  return ParseColorBandMarkerLibrary(text.str(), path);
}

namespace {

// The shortest text that reads back to the same double (std::to_chars), so that 0.03 stays
// "0.03" rather than yaml-cpp's 17-digit "0.029999999999999999"; "1e-04" gets a ".0" because
// YAML 1.1 readers (PyYAML) take a float without a '.' for a string.
std::string ExactText(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  std::string text(buffer, result.ptr);
  const size_t e = text.find('e');
  if (e != std::string::npos && text.find('.') == std::string::npos) text.insert(e, ".0");
  return text;
}

}  // namespace

void EmitColorBandMarkerLibrary(YAML::Emitter& out, const ColorBandMarkerLibrary& library) {
  out << YAML::BeginMap << YAML::Key << "markers" << YAML::Value << YAML::BeginSeq;
  for (const ColorBandMarker& m : library.markers) {
    out << YAML::BeginMap << YAML::Key << "id" << YAML::Value << m.id;
    out << YAML::Key << "colors" << YAML::Value << m.ColorOrder();
    out << YAML::Key << "band_sizes" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const ColorBand& b : m.bands)
      out << YAML::Flow << YAML::BeginSeq << ExactText(b.width) << ExactText(b.height) << YAML::EndSeq;
    out << YAML::EndSeq;
    out << YAML::Key << "gap" << YAML::Value << ExactText(m.gap);
    out << YAML::Key << "T_marker_object" << YAML::Value << YAML::BeginMap;
    const Eigen::Vector3d& t = m.T_marker_object.t;
    out << YAML::Key << "translation" << YAML::Value << YAML::Flow << YAML::BeginSeq << ExactText(t.x())
        << ExactText(t.y()) << ExactText(t.z()) << YAML::EndSeq;
    const Eigen::Quaterniond& q = m.T_marker_object.q;
    out << YAML::Key << "rotation" << YAML::Value << YAML::Flow << YAML::BeginSeq << ExactText(q.w())
        << ExactText(q.x()) << ExactText(q.y()) << ExactText(q.z()) << YAML::EndSeq;
    out << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
}

std::string ColorBandMarkerLibraryToYaml(const ColorBandMarkerLibrary& library) {
  YAML::Emitter out;
  EmitColorBandMarkerLibrary(out, library);
  return std::string(out.c_str()) + "\n";
}

void SaveColorBandMarkerLibrary(const ColorBandMarkerLibrary& library, const std::string& path) {
  std::string error;
  if (!library.IsValid(&error)) throw std::invalid_argument(error);
  std::ofstream out(path);
  out << ColorBandMarkerLibraryToYaml(library);
  if (!out) throw std::runtime_error("cannot write marker library '" + path + "'");
}

}  // namespace freedog
