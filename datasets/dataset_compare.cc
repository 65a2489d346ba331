#include "datasets/dataset_compare.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "datasets/number_format.h"

namespace freedog {
namespace {

// Collects differences, stopping once `max` are found so a wholly different dataset
// does not produce millions of lines.
class DifferenceList {
 public:
  explicit DifferenceList(size_t max) : max_(max) {}

  bool full() const { return lines_.size() >= max_; }
  std::vector<std::string> Take() { return std::move(lines_); }

  void Add(const std::string& where, const std::string& a, const std::string& b) {
    if (!full()) lines_.push_back(where + ": " + a + " vs " + b);
  }

  static bool BitEqual(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

  void Value(const std::string& where, double a, double b) {
    if (!BitEqual(a, b)) Add(where, FormatDouble(a), FormatDouble(b));
  }
  template <typename Int>
  void Integer(const std::string& where, Int a, Int b) {
    if (a != b) Add(where, std::to_string(a), std::to_string(b));
  }
  void Text(const std::string& where, const std::string& a, const std::string& b) {
    if (a != b) Add(where, "\"" + a + "\"", "\"" + b + "\"");
  }
  template <typename Derived>
  void Vector(const std::string& where, const Eigen::DenseBase<Derived>& a,
              const Eigen::DenseBase<Derived>& b) {
    if (a.size() != b.size()) {
      Add(where + ".size", std::to_string(a.size()), std::to_string(b.size()));
      return;
    }
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      Value(where + "[" + std::to_string(i) + "]", a.derived().data()[i], b.derived().data()[i]);
    }
  }
  void Quaternion(const std::string& where, const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
    Vector(where, a.coeffs(), b.coeffs());
  }
  void Transform(const std::string& where, const StoredTransform& a, const StoredTransform& b) {
    Vector(where + ".translation", a.translation, b.translation);
    Quaternion(where + ".rotation", a.rotation, b.rotation);
  }
  template <typename T, typename Fn>
  void Optional(const std::string& where, const std::optional<T>& a, const std::optional<T>& b, Fn compare) {
    if (a.has_value() != b.has_value()) {
      Add(where, a ? "present" : "absent", b ? "present" : "absent");
    } else if (a) {
      compare(*a, *b);
    }
  }
  template <typename T, typename Fn>
  void Samples(const std::string& where, const std::vector<T>& a, const std::vector<T>& b, Fn compare) {
    if (a.size() != b.size()) {
      Add(where + ".size", std::to_string(a.size()), std::to_string(b.size()));
      return;
    }
    for (size_t i = 0; i < a.size() && !full(); ++i) {
      compare(where + "[" + std::to_string(i) + "]", a[i], b[i]);
    }
  }
  void Names(const std::string& where, const std::vector<std::string>& a, const std::vector<std::string>& b) {
    auto join = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
      return s;
    };
    Text(where, join(a), join(b));
  }

 private:
  size_t max_;
  std::vector<std::string> lines_;
};

void CompareCalibration(DifferenceList& d, const std::string& where, const Calibration& a,
                        const Calibration& b) {
  d.Optional(where + ".camera", a.camera, b.camera,
             [&](const CameraIntrinsics& x, const CameraIntrinsics& y) {
               d.Integer(where + ".camera.image_width", x.image_width, y.image_width);
               d.Integer(where + ".camera.image_height", x.image_height, y.image_height);
               d.Value(where + ".camera.fx", x.fx, y.fx);
               d.Value(where + ".camera.fy", x.fy, y.fy);
               d.Value(where + ".camera.cx", x.cx, y.cx);
               d.Value(where + ".camera.cy", x.cy, y.cy);
               d.Vector(where + ".camera.distortion",
                        Eigen::Map<const Eigen::VectorXd>(x.distortion.data(), x.distortion.size()),
                        Eigen::Map<const Eigen::VectorXd>(y.distortion.data(), y.distortion.size()));
             });
  d.Optional(where + ".T_b_c", a.T_b_c, b.T_b_c,
             [&](const auto& x, const auto& y) { d.Transform(where + ".T_b_c", x, y); });
  d.Optional(where + ".td_s", a.td_s, b.td_s, [&](double x, double y) { d.Value(where + ".td_s", x, y); });
  d.Optional(where + ".T_b_i", a.T_b_i, b.T_b_i,
             [&](const auto& x, const auto& y) { d.Transform(where + ".T_b_i", x, y); });
  if (a.noise.size() != b.noise.size()) {
    d.Integer(where + ".noise.size", a.noise.size(), b.noise.size());
  }
  for (const auto& [name, value] : a.noise) {
    auto it = b.noise.find(name);
    if (it == b.noise.end()) {
      d.Add(where + ".noise." + name, "present", "absent");
    } else {
      d.Value(where + ".noise." + name, value, it->second);
    }
  }
}

void CompareMarkerMaps(DifferenceList& d, const std::string& where, const MarkerMap& a, const MarkerMap& b) {
  // The library is compared through its YAML text, which holds every field at 17 digits.
  if (ColorBandMarkerLibraryToYaml(a.color_band_library) !=
      ColorBandMarkerLibraryToYaml(b.color_band_library)) {
    d.Add(where + ".color_band_library", std::to_string(a.color_band_library.markers.size()) + " markers",
          std::to_string(b.color_band_library.markers.size()) + " markers (differ)");
  }
  d.Names(where + ".apriltag_families", a.apriltag_families, b.apriltag_families);
  d.Value(where + ".apriltag_size_m", a.apriltag_size_m, b.apriltag_size_m);
  d.Samples(where + ".landmarks", a.landmarks, b.landmarks,
            [&](const std::string& w, const MapLandmark& x, const MapLandmark& y) {
              d.Text(w + ".family", x.family, y.family);
              d.Integer(w + ".id", x.id, y.id);
              d.Transform(w + ".T_w_m", x.T_w_m, y.T_w_m);
              d.Value(w + ".position_sigma_m", x.position_sigma_m, y.position_sigma_m);
              d.Value(w + ".rotation_sigma_rad", x.rotation_sigma_rad, y.rotation_sigma_rad);
            });
}

}  // namespace

std::vector<std::string> CompareDatasets(const Dataset& a, const Dataset& b, size_t max_differences) {
  DifferenceList d(max_differences);
  d.Text("info.format", a.info.format, b.info.format);
  d.Integer("info.version", a.info.version, b.info.version);
  d.Text("info.robot", a.info.robot, b.info.robot);
  d.Text("info.scenario", a.info.scenario, b.info.scenario);
  d.Integer("info.seed", a.info.seed, b.info.seed);
  d.Text("info.notes", a.info.notes, b.info.notes);
  if (a.info.rates_hz != b.info.rates_hz) d.Add("info.rates", "differ", "");
  CompareCalibration(d, "calibration", a.calibration, b.calibration);
  d.Optional("markers", a.markers, b.markers,
             [&](const MarkerMap& x, const MarkerMap& y) { CompareMarkerMaps(d, "markers", x, y); });
  d.Names("joint_names", a.joint_names, b.joint_names);
  d.Names("foot_names", a.foot_names, b.foot_names);

  d.Samples("joints", a.joints, b.joints,
            [&](const std::string& w, const JointSample& x, const JointSample& y) {
              d.Integer(w + ".t_ns", x.t_ns, y.t_ns);
              d.Vector(w + ".q", x.q, y.q);
              d.Vector(w + ".dq", x.dq, y.dq);
              d.Vector(w + ".tau", x.tau, y.tau);
            });
  d.Samples("imu", a.imu, b.imu, [&](const std::string& w, const ImuSample& x, const ImuSample& y) {
    d.Integer(w + ".t_ns", x.t_ns, y.t_ns);
    d.Vector(w + ".gyro", x.gyro, y.gyro);
    d.Vector(w + ".accel", x.accel, y.accel);
    d.Optional(w + ".orientation", x.orientation, y.orientation,
               [&](const auto& qx, const auto& qy) { d.Quaternion(w + ".orientation", qx, qy); });
  });
  d.Samples("feet", a.feet, b.feet,
            [&](const std::string& w, const FootForceSample& x, const FootForceSample& y) {
              d.Integer(w + ".t_ns", x.t_ns, y.t_ns);
              d.Vector(w + ".force", x.force, y.force);
            });
  d.Samples("mocap", a.mocap, b.mocap, [&](const std::string& w, const MocapSample& x, const MocapSample& y) {
    d.Integer(w + ".t_ns", x.t_ns, y.t_ns);
    d.Text(w + ".object", x.object, y.object);
    d.Vector(w + ".p", x.p, y.p);
    d.Quaternion(w + ".q", x.q, y.q);
  });
  d.Samples("frames", a.frames, b.frames,
            [&](const std::string& w, const CameraFrame& x, const CameraFrame& y) {
              d.Integer(w + ".t_ns", x.t_ns, y.t_ns);
              d.Text(w + ".file", x.file, y.file);
              d.Optional(w + ".t_arrival_ns", x.t_arrival_ns, y.t_arrival_ns,
                         [&](int64_t a, int64_t b) { d.Integer(w + ".t_arrival_ns", a, b); });
            });
  d.Samples("truth.body", a.truth.body, b.truth.body,
            [&](const std::string& w, const BodyStateSample& x, const BodyStateSample& y) {
              d.Integer(w + ".t_ns", x.t_ns, y.t_ns);
              d.Vector(w + ".p_w_b", x.p_w_b, y.p_w_b);
              d.Quaternion(w + ".q_w_b", x.q_w_b, y.q_w_b);
              d.Vector(w + ".v_w_b", x.v_w_b, y.v_w_b);
              d.Vector(w + ".w_b", x.w_b, y.w_b);
            });
  d.Samples("truth.contacts", a.truth.contacts, b.truth.contacts,
            [&](const std::string& w, const ContactSample& x, const ContactSample& y) {
              d.Integer(w + ".t_ns", x.t_ns, y.t_ns);
              if (x.contact != y.contact) d.Add(w + ".contact", "differ", "");
              d.Vector(w + ".slip_m", x.slip_m, y.slip_m);
              d.Vector(w + ".roll_m", x.roll_m, y.roll_m);
            });
  d.Samples("truth.stances", a.truth.stances, b.truth.stances,
            [&](const std::string& w, const StanceSample& x, const StanceSample& y) {
              if (x.foot != y.foot) d.Add(w + ".foot", x.foot, y.foot);
              d.Integer(w + ".t_start_ns", x.t_start_ns, y.t_start_ns);
              d.Integer(w + ".t_end_ns", x.t_end_ns, y.t_end_ns);
              d.Vector(w + ".slide_m", Eigen::Matrix<double, 1, 1>(x.slide_m),
                       Eigen::Matrix<double, 1, 1>(y.slide_m));
              d.Vector(w + ".roll_m", Eigen::Matrix<double, 1, 1>(x.roll_m),
                       Eigen::Matrix<double, 1, 1>(y.roll_m));
              if (x.slip != y.slip) d.Add(w + ".slip", x.slip ? "1" : "0", y.slip ? "1" : "0");
            });
  d.Optional(
      "truth.calibration", a.truth.calibration, b.truth.calibration,
      [&](const Calibration& x, const Calibration& y) { CompareCalibration(d, "truth.calibration", x, y); });
  d.Optional("truth.markers", a.truth.markers, b.truth.markers,
             [&](const MarkerMap& x, const MarkerMap& y) { CompareMarkerMaps(d, "truth.markers", x, y); });
  // The URDF texts are long: only whether they differ, and their sizes.
  if (a.truth.robot_urdf != b.truth.robot_urdf) {
    d.Add("truth.robot_urdf", std::to_string(a.truth.robot_urdf.size()) + " bytes",
          std::to_string(b.truth.robot_urdf.size()) + " bytes (differ)");
  }
  return d.Take();
}

bool FilesIdentical(const std::string& path_a, const std::string& path_b, std::string* why) {
  std::ifstream a(path_a, std::ios::binary), b(path_b, std::ios::binary);
  if (!a || !b) {
    if (why) *why = "cannot read " + (a ? path_b : path_a);
    return false;
  }
  std::string bytes_a((std::istreambuf_iterator<char>(a)), {});
  std::string bytes_b((std::istreambuf_iterator<char>(b)), {});
  if (bytes_a != bytes_b) {
    if (why) *why = path_a + " and " + path_b + " differ";
    return false;
  }
  return true;
}

}  // namespace freedog
