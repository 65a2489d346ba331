// ReadDataset: parses and validates every file of a dataset folder (format in dataset.h).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>

#include "datasets/csv_reader.h"
#include "datasets/dataset.h"
#include "datasets/yaml_fields.h"

namespace freedog {
namespace fs = std::filesystem;

namespace {

bool StartsWith(const std::string& text, const std::string& prefix) {
  return text.compare(0, prefix.size(), prefix) == 0;
}

// The header must be exactly `expected` (no more, no fewer columns).
void ExpectHeader(const CsvReader& csv, const std::vector<std::string>& expected) {
  const auto& header = csv.header();
  for (size_t i = 0; i < header.size() && i < expected.size(); ++i) {
    if (header[i] != expected[i]) {
      csv.FailHeader(header[i], "unexpected column at position " + std::to_string(i + 1) + " (expected '" +
                                    expected[i] + "')");
    }
  }
  if (header.size() > expected.size()) csv.FailHeader(header[expected.size()], "unknown column");
  if (header.size() < expected.size()) csv.FailHeader(expected[header.size()], "missing column");
}

void ExpectTimeColumn(const CsvReader& csv) {
  if (csv.header().empty() || csv.header()[0] != "t_ns") {
    csv.FailHeader(csv.header().empty() ? "t_ns" : csv.header()[0], "the first column must be t_ns");
  }
}

// Strictly increasing time stamps, checked row by row.
class StrictTime {
 public:
  int64_t Read(const CsvReader& csv) {
    const int64_t t = csv.Int64(0);
    if (has_last_ && t <= last_) {
      csv.Fail(0, "time stamp " + std::to_string(t) + " does not increase (previous " +
                      std::to_string(last_) + ")");
    }
    last_ = t;
    has_last_ = true;
    return t;
  }

 private:
  int64_t last_ = 0;
  bool has_last_ = false;
};

// Strictly increasing arrival times in column `column`.
class StrictArrival {
 public:
  int64_t Read(const CsvReader& csv, size_t column) {
    const int64_t t = csv.Int64(column);
    if (has_last_ && t <= last_) {
      csv.Fail(static_cast<int>(column), "arrival time " + std::to_string(t) +
                                             " does not increase (previous " + std::to_string(last_) + ")");
    }
    last_ = t;
    has_last_ = true;
    return t;
  }

 private:
  int64_t last_ = 0;
  bool has_last_ = false;
};

Eigen::Vector3d ReadVector3(const CsvReader& csv, size_t first) {
  return Eigen::Vector3d(csv.Double(first), csv.Double(first + 1), csv.Double(first + 2));
}

// Columns first..first+3 hold qw, qx, qy, qz.
Eigen::Quaterniond ReadQuaternion(const CsvReader& csv, size_t first, double tolerance) {
  const Eigen::Quaterniond q(csv.Double(first), csv.Double(first + 1), csv.Double(first + 2),
                             csv.Double(first + 3));
  if (std::abs(q.norm() - 1.0) > tolerance) {
    csv.Fail(static_cast<int>(first),
             "quaternion (qw, qx, qy, qz) is not unit (norm " + std::to_string(q.norm()) + ")");
  }
  return q;
}

// Columns "<prefix><name>" starting at `first`, as long as the prefix matches.
std::vector<std::string> ReadNamedColumns(const CsvReader& csv, size_t first, const std::string& prefix) {
  std::vector<std::string> names;
  const auto& header = csv.header();
  for (size_t i = first; i < header.size() && StartsWith(header[i], prefix); ++i) {
    const std::string name = header[i].substr(prefix.size());
    if (name.empty()) csv.FailHeader(header[i], "empty name after '" + prefix + "'");
    names.push_back(name);
  }
  return names;
}

// The columns at `first` must be "<prefix><names[k]>" for every k.
void ExpectNamedColumns(const CsvReader& csv, size_t first, const std::string& prefix,
                        const std::vector<std::string>& names, const std::string& why) {
  const auto& header = csv.header();
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string expected = prefix + names[k];
    if (first + k >= header.size()) csv.FailHeader(expected, "missing column (" + why + ")");
    if (header[first + k] != expected) {
      csv.FailHeader(header[first + k], "expected '" + expected + "' (" + why + ")");
    }
  }
}

// --- dataset.yaml ------------------------------------------------------------------------

DatasetInfo ReadInfo(const fs::path& dir) {
  const YamlFile file((dir / "dataset.yaml").string(), "dataset.yaml");
  const YAML::Node& root = file.root();
  // Format and version first: a file of another format or version should be reported
  // as such, not as a list of unknown keys.
  DatasetInfo info;
  info.format = file.String(file.Required(root, "format", "format"), "format");
  if (info.format != kDatasetFormatName) {
    file.Fail(root["format"], "format",
              "unknown format '" + info.format + "' (expected " + kDatasetFormatName + ")");
  }
  const int64_t version = file.Int64(file.Required(root, "version", "version"), "version");
  if (version != kDatasetFormatVersion) {
    file.Fail(root["version"], "version",
              "unsupported version " + std::to_string(version) + " (this reader reads " +
                  std::to_string(kDatasetFormatVersion) + ")");
  }
  info.version = static_cast<int>(version);
  file.CheckMap(root, "", {"format", "version", "robot", "scenario", "seed", "rates", "notes"});
  info.robot = file.String(file.Required(root, "robot", "robot"), "robot");
  if (info.robot.empty()) file.Fail(root["robot"], "robot", "empty robot name");
  if (root["scenario"]) info.scenario = file.String(root["scenario"], "scenario");
  if (root["seed"]) info.seed = file.Uint64(root["seed"], "seed");
  if (root["notes"]) info.notes = file.String(root["notes"], "notes");
  if (const YAML::Node rates = root["rates"]) {
    if (!rates.IsMap()) file.Fail(rates, "rates", "expected a map name -> Hz");
    for (const auto& item : rates) {
      const std::string name = item.first.Scalar();
      const double hz = file.FiniteDouble(item.second, "rates." + name);
      if (!(hz > 0.0)) file.Fail(item.second, "rates." + name, "rate must be positive");
      info.rates_hz[name] = hz;
    }
  }
  return info;
}

// --- CSV files ---------------------------------------------------------------------------

void ReadJoints(const fs::path& path, Dataset* dataset) {
  CsvReader csv(path.string(), "joints.csv");
  ExpectTimeColumn(csv);
  const auto& header = csv.header();
  const std::vector<std::string> names = ReadNamedColumns(csv, 1, "q_");
  if (names.empty()) {
    csv.FailHeader(header.size() > 1 ? header[1] : "q_", "expected q_<joint> columns");
  }
  const size_t n = names.size();
  size_t next = 1 + n;
  bool has_dq = false, has_tau = false;
  if (next < header.size() && StartsWith(header[next], "dq_")) {
    ExpectNamedColumns(csv, next, "dq_", names, "one dq_ per q_ column, same order");
    has_dq = true;
    next += n;
  }
  if (next < header.size() && StartsWith(header[next], "tau_")) {
    ExpectNamedColumns(csv, next, "tau_", names, "one tau_ per q_ column, same order");
    has_tau = true;
    next += n;
  }
  if (next < header.size()) csv.FailHeader(header[next], "unknown column");

  std::vector<JointSample> samples;
  StrictTime time;
  while (csv.NextRow()) {
    JointSample s;
    s.t_ns = time.Read(csv);
    s.q.resize(n);
    for (size_t j = 0; j < n; ++j) s.q[j] = csv.Double(1 + j);
    size_t column = 1 + n;
    if (has_dq) {
      s.dq.resize(n);
      for (size_t j = 0; j < n; ++j) s.dq[j] = csv.Double(column + j);
      column += n;
    }
    if (has_tau) {
      s.tau.resize(n);
      for (size_t j = 0; j < n; ++j) s.tau[j] = csv.Double(column + j);
    }
    samples.push_back(std::move(s));
  }
  dataset->joint_names = names;
  dataset->joints = std::move(samples);
}

void ReadImu(const fs::path& path, double tolerance, Dataset* dataset) {
  CsvReader csv(path.string(), "imu.csv");
  ExpectTimeColumn(csv);
  std::vector<std::string> expected = {"t_ns", "wx", "wy", "wz", "ax", "ay", "az"};
  // The orientation columns come as a block of four or not at all.
  const bool has_orientation = csv.header().size() > expected.size();
  if (has_orientation) expected.insert(expected.end(), {"qw", "qx", "qy", "qz"});
  ExpectHeader(csv, expected);

  StrictTime time;
  while (csv.NextRow()) {
    ImuSample s;
    s.t_ns = time.Read(csv);
    s.gyro = ReadVector3(csv, 1);
    s.accel = ReadVector3(csv, 4);
    if (has_orientation) s.orientation = ReadQuaternion(csv, 7, tolerance);
    dataset->imu.push_back(s);
  }
}

std::vector<FootForceSample> ReadFeet(const fs::path& path, std::vector<std::string>* names) {
  CsvReader csv(path.string(), "feet.csv");
  ExpectTimeColumn(csv);
  *names = ReadNamedColumns(csv, 1, "f_");
  if (names->empty()) {
    csv.FailHeader(csv.header().size() > 1 ? csv.header()[1] : "f_", "expected f_<foot> columns");
  }
  if (1 + names->size() < csv.header().size()) {
    csv.FailHeader(csv.header()[1 + names->size()], "unknown column");
  }
  std::vector<FootForceSample> samples;
  StrictTime time;
  while (csv.NextRow()) {
    FootForceSample s;
    s.t_ns = time.Read(csv);
    s.force.resize(names->size());
    for (size_t k = 0; k < names->size(); ++k) s.force[k] = csv.Double(1 + k);
    samples.push_back(std::move(s));
  }
  return samples;
}

bool IsValidObjectName(std::string_view name) {
  if (name.empty()) return false;
  for (char c : name) {
    if (c == ',' || c == ' ' || c == '\t' || c == '"') return false;
  }
  return true;
}

void ReadMocap(const fs::path& path, double tolerance, Dataset* dataset) {
  CsvReader csv(path.string(), "mocap.csv");
  ExpectTimeColumn(csv);
  ExpectHeader(csv, {"t_ns", "object", "px", "py", "pz", "qw", "qx", "qy", "qz"});
  // Non-decreasing overall (objects of one mocap frame share a stamp), strictly
  // increasing per object.
  int64_t last_t = 0;
  bool has_last = false;
  std::map<std::string, int64_t> last_per_object;
  while (csv.NextRow()) {
    MocapSample s;
    s.t_ns = csv.Int64(0);
    if (has_last && s.t_ns < last_t) {
      csv.Fail(
          0, "time stamp " + std::to_string(s.t_ns) + " decreases (previous " + std::to_string(last_t) + ")");
    }
    last_t = s.t_ns;
    has_last = true;
    s.object = std::string(csv.Field(1));
    if (!IsValidObjectName(s.object)) csv.Fail(1, "invalid object name '" + s.object + "'");
    const auto it = last_per_object.find(s.object);
    if (it != last_per_object.end() && s.t_ns <= it->second) {
      csv.Fail(0,
               "time stamp " + std::to_string(s.t_ns) + " does not increase for object '" + s.object + "'");
    }
    last_per_object[s.object] = s.t_ns;
    s.p = ReadVector3(csv, 2);
    s.q = ReadQuaternion(csv, 5, tolerance);
    dataset->mocap.push_back(std::move(s));
  }
}

bool IsValidImageName(const std::string& file) {
  if (file.size() <= 4 || file.compare(file.size() - 4, 4, ".png") != 0) return false;
  if (file.find('/') != std::string::npos || file.find('\\') != std::string::npos) return false;
  return file[0] != '.';
}

void ReadFrames(const fs::path& cam_dir, const ReadOptions& options, Dataset* dataset) {
  const std::string name = "cam0/frames.csv";
  if (!fs::is_regular_file(cam_dir / "frames.csv")) {
    throw DatasetError(name, 0, "", "missing file (the folder cam0/ exists)");
  }
  CsvReader csv((cam_dir / "frames.csv").string(), name);
  ExpectTimeColumn(csv);
  // The optional third column: arrival time, for streams with re-delivered frames.
  const bool has_arrival = csv.header().size() >= 3 && csv.header()[2] == "t_arrival_ns";
  if (has_arrival) {
    ExpectHeader(csv, {"t_ns", "file", "t_arrival_ns"});
  } else {
    ExpectHeader(csv, {"t_ns", "file"});
  }
  StrictTime time;  // t_ns without arrival times
  StrictArrival arrival;
  std::map<std::string, int64_t> stamp_of_file;
  while (csv.NextRow()) {
    CameraFrame frame;
    frame.file = std::string(csv.Field(1));
    if (has_arrival) {
      frame.t_ns = csv.Int64(0);
      frame.t_arrival_ns = arrival.Read(csv, 2);
    } else {
      frame.t_ns = time.Read(csv);
    }
    if (!IsValidImageName(frame.file)) {
      csv.Fail(1, "'" + frame.file + "' is not a plain file name ending in .png");
    }
    const auto listed = stamp_of_file.find(frame.file);
    if (listed != stamp_of_file.end()) {
      // Only a re-delivery (arrival order) may name a file again, and it keeps the stamp.
      if (!has_arrival) csv.Fail(1, "image '" + frame.file + "' listed twice");
      if (listed->second != frame.t_ns) {
        csv.Fail(0, "image '" + frame.file + "' listed again with stamp " + std::to_string(frame.t_ns) +
                        " (first listed with " + std::to_string(listed->second) + ")");
      }
    }
    stamp_of_file.emplace(frame.file, frame.t_ns);
    const fs::path image_path = fs::absolute(cam_dir / frame.file);
    if (!fs::is_regular_file(image_path)) {
      csv.Fail(1, "image file not found: cam0/" + frame.file);
    }
    FrameImage image;
    image.source_png = image_path.string();
    if (options.load_images) {
      image.pixels = cv::imread(image.source_png, cv::IMREAD_UNCHANGED);
      if (image.pixels.empty()) csv.Fail(1, "cannot decode PNG cam0/" + frame.file);
    }
    dataset->frames.push_back(std::move(frame));
    dataset->frame_images.push_back(std::move(image));
  }
}

// truth/robot.urdf byte for byte; its contents are the robot model's business.
std::string ReadTruthText(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw DatasetError("truth/robot.urdf", 0, "", "cannot open file");
  std::ostringstream text;
  text << stream.rdbuf();
  if (stream.bad()) throw DatasetError("truth/robot.urdf", 0, "", "cannot read file");
  if (text.str().empty()) throw DatasetError("truth/robot.urdf", 0, "", "empty file");
  return text.str();
}

void ReadTruthBody(const fs::path& path, double tolerance, DatasetTruth* truth) {
  CsvReader csv(path.string(), "truth/body.csv");
  ExpectTimeColumn(csv);
  ExpectHeader(csv, {"t_ns", "px", "py", "pz", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz"});
  StrictTime time;
  while (csv.NextRow()) {
    BodyStateSample s;
    s.t_ns = time.Read(csv);
    s.p_w_b = ReadVector3(csv, 1);
    s.q_w_b = ReadQuaternion(csv, 4, tolerance);
    s.v_w_b = ReadVector3(csv, 8);
    s.w_b = ReadVector3(csv, 11);
    truth->body.push_back(s);
  }
}

std::vector<ContactSample> ReadTruthContacts(const fs::path& path, std::vector<std::string>* names) {
  CsvReader csv(path.string(), "truth/contacts.csv");
  ExpectTimeColumn(csv);
  *names = ReadNamedColumns(csv, 1, "c_");
  if (names->empty()) {
    csv.FailHeader(csv.header().size() > 1 ? csv.header()[1] : "c_", "expected c_<foot> columns");
  }
  const size_t n = names->size();
  ExpectNamedColumns(csv, 1 + n, "slip_", *names, "one slip_ per c_ column, same order");
  // Optional roll_ columns (datasets written before they existed lack them).
  const bool roll = csv.header().size() > 1 + 2 * n;
  if (roll) ExpectNamedColumns(csv, 1 + 2 * n, "roll_", *names, "one roll_ per c_ column, same order");
  const size_t columns = 1 + (roll ? 3 : 2) * n;
  if (columns < csv.header().size()) csv.FailHeader(csv.header()[columns], "unknown column");

  std::vector<ContactSample> samples;
  StrictTime time;
  while (csv.NextRow()) {
    ContactSample s;
    s.t_ns = time.Read(csv);
    s.contact.resize(n);
    s.slip_m.resize(n);
    for (size_t k = 0; k < n; ++k) {
      const std::string_view flag = csv.Field(1 + k);
      if (flag != "0" && flag != "1") {
        csv.Fail(1 + k, "contact flag must be 0 or 1, got '" + std::string(flag) + "'");
      }
      s.contact[k] = flag == "1";
      s.slip_m[k] = csv.Double(1 + n + k);
    }
    if (roll) {
      s.roll_m.resize(n);
      for (size_t k = 0; k < n; ++k) s.roll_m[k] = csv.Double(1 + 2 * n + k);
    }
    samples.push_back(std::move(s));
  }
  return samples;
}

std::vector<StanceSample> ReadTruthStances(const fs::path& path) {
  CsvReader csv(path.string(), "truth/stances.csv");
  const std::vector<std::string> expected = {"foot",   "t_start_ns",      "t_end_ns", "slide_m",
                                             "roll_m", "centre_motion_m", "slip"};
  for (size_t k = 0; k < expected.size(); ++k) {
    if (k >= csv.header().size() || csv.header()[k] != expected[k]) {
      csv.FailHeader(k < csv.header().size() ? csv.header()[k] : expected[k],
                     "expected column '" + expected[k] + "'");
    }
  }
  if (csv.header().size() > expected.size()) csv.FailHeader(csv.header()[expected.size()], "unknown column");
  std::vector<StanceSample> stances;
  while (csv.NextRow()) {
    StanceSample s;
    s.foot = std::string(csv.Field(0));
    s.t_start_ns = csv.Int64(1);
    s.t_end_ns = csv.Int64(2);
    if (s.t_end_ns < s.t_start_ns) csv.Fail(2, "stance ends before it starts");
    s.slide_m = csv.Double(3);
    s.roll_m = csv.Double(4);
    s.centre_motion_m = csv.Double(5);
    const std::string_view flag = csv.Field(6);
    if (flag != "0" && flag != "1") csv.Fail(6, "slip flag must be 0 or 1, got '" + std::string(flag) + "'");
    s.slip = flag == "1";
    stances.push_back(std::move(s));
  }
  return stances;
}

}  // namespace

bool ReadOptions::IsValid(std::string* error) const {
  if (!(quaternion_norm_tolerance > 0.0 && quaternion_norm_tolerance < 1.0)) {
    if (error) *error = "quaternion_norm_tolerance must be in (0, 1)";
    return false;
  }
  return true;
}

Dataset ReadDataset(const std::string& dir_name, const ReadOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw DatasetError("", 0, "ReadOptions", error);
  const fs::path dir(dir_name);
  if (!fs::is_directory(dir)) throw DatasetError(dir_name, 0, "", "not a dataset folder");
  const double tolerance = options.quaternion_norm_tolerance;

  // Everything is parsed into a local Dataset that is returned only when complete, so a
  // failure anywhere leaves the caller with nothing.
  Dataset dataset;
  dataset.info = ReadInfo(dir);
  if (!fs::is_regular_file(dir / "joints.csv")) {
    throw DatasetError("joints.csv", 0, "", "missing required file");
  }
  ReadJoints(dir / "joints.csv", &dataset);
  if (fs::exists(dir / "calibration.yaml")) {
    dataset.calibration =
        ReadCalibrationYaml((dir / "calibration.yaml").string(), "calibration.yaml", tolerance);
  }
  if (fs::exists(dir / "markers.yaml")) {
    dataset.markers = ReadMarkerMapYaml((dir / "markers.yaml").string(), "markers.yaml", tolerance);
  }
  if (fs::exists(dir / "imu.csv")) ReadImu(dir / "imu.csv", tolerance, &dataset);
  std::vector<std::string> feet_names;
  if (fs::exists(dir / "feet.csv")) dataset.feet = ReadFeet(dir / "feet.csv", &feet_names);
  if (fs::exists(dir / "mocap.csv")) ReadMocap(dir / "mocap.csv", tolerance, &dataset);
  if (fs::exists(dir / "cam0")) ReadFrames(dir / "cam0", options, &dataset);

  std::vector<std::string> contact_names;
  const fs::path truth_dir = dir / "truth";
  if (options.read_truth && fs::is_directory(truth_dir)) {
    if (fs::exists(truth_dir / "body.csv")) {
      ReadTruthBody(truth_dir / "body.csv", tolerance, &dataset.truth);
    }
    if (fs::exists(truth_dir / "contacts.csv")) {
      dataset.truth.contacts = ReadTruthContacts(truth_dir / "contacts.csv", &contact_names);
    }
    if (fs::exists(truth_dir / "stances.csv"))
      dataset.truth.stances = ReadTruthStances(truth_dir / "stances.csv");
    if (fs::exists(truth_dir / "calibration.yaml")) {
      dataset.truth.calibration =
          ReadCalibrationYaml((truth_dir / "calibration.yaml").string(), "truth/calibration.yaml", tolerance);
    }
    if (fs::exists(truth_dir / "markers.yaml")) {
      dataset.truth.markers =
          ReadMarkerMapYaml((truth_dir / "markers.yaml").string(), "truth/markers.yaml", tolerance);
    }
    if (fs::exists(truth_dir / "robot.urdf"))
      dataset.truth.robot_urdf = ReadTruthText(truth_dir / "robot.urdf");
  }
  if (!feet_names.empty() && !contact_names.empty() && feet_names != contact_names) {
    throw DatasetError("truth/contacts.csv", 1, "c_" + contact_names[0],
                       "foot names differ from those of feet.csv");
  }
  dataset.foot_names = !feet_names.empty() ? feet_names : contact_names;
  VLOG(1) << "read dataset " << dir_name << ": " << dataset.joints.size() << " joint, " << dataset.imu.size()
          << " imu, " << dataset.feet.size() << " feet, " << dataset.mocap.size() << " mocap samples, "
          << dataset.frames.size() << " frames";
  return dataset;
}

}  // namespace freedog
