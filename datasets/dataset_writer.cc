// WriteDataset: writes a dataset folder atomically (format in dataset.h).

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>

#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>

#include "datasets/dataset.h"
#include "datasets/number_format.h"
#include "datasets/png_file.h"
#include "datasets/yaml_fields.h"

namespace freedog {
namespace fs = std::filesystem;

namespace {

// Builds a CSV file in memory; written in one go by Save().
class CsvText {
 public:
  explicit CsvText(std::string display_name) : display_name_(std::move(display_name)) {}

  CsvText& Add(const std::string& field) {
    if (!at_line_start_) text_ += ',';
    text_ += field;
    at_line_start_ = false;
    return *this;
  }
  CsvText& Add(double value) { return Add(FormatDouble(value)); }
  CsvText& Add(int64_t value) { return Add(std::to_string(value)); }
  CsvText& Add(const Eigen::VectorXd& values) {
    for (int i = 0; i < values.size(); ++i) Add(values[i]);
    return *this;
  }
  CsvText& AddQuaternion(const Eigen::Quaterniond& q) { return Add(q.w()).Add(q.x()).Add(q.y()).Add(q.z()); }
  void EndLine() {
    text_ += '\n';
    at_line_start_ = true;
    ++lines_;
  }
  // Line number (1-based) of the line being built, for error messages.
  int line() const { return lines_ + 1; }
  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw DatasetError(display_name_, line(), field, what);
  }

  void Save(const fs::path& path) const {
    std::ofstream stream(path, std::ios::binary);
    stream << text_;
    stream.close();
    if (!stream) throw DatasetError(display_name_, 0, "", "cannot write file");
  }

 private:
  std::string display_name_;
  std::string text_;
  bool at_line_start_ = true;
  int lines_ = 0;
};

void AddNamedHeader(CsvText* csv, const std::string& prefix, const std::vector<std::string>& names) {
  for (const std::string& name : names) csv->Add(prefix + name);
}

void CheckSize(const CsvText& csv, const std::string& field, Eigen::Index size, size_t expected) {
  if (static_cast<size_t>(size) != expected) {
    csv.Fail(field, "has " + std::to_string(size) + " values, expected " + std::to_string(expected) +
                        " (one per name)");
  }
}

void WriteInfo(const DatasetInfo& info, const fs::path& path) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kDatasetFormatName;
  out << YAML::Key << "version" << YAML::Value << kDatasetFormatVersion;
  out << YAML::Key << "robot" << YAML::Value << YAML::DoubleQuoted << info.robot;
  out << YAML::Key << "scenario" << YAML::Value << YAML::DoubleQuoted << info.scenario;
  out << YAML::Key << "seed" << YAML::Value << info.seed;
  out << YAML::Key << "rates" << YAML::Value << YAML::BeginMap;
  for (const auto& [name, hz] : info.rates_hz) {
    out << YAML::Key << name << YAML::Value;
    EmitDouble(out, hz);
  }
  out << YAML::EndMap;
  out << YAML::Key << "notes" << YAML::Value << YAML::DoubleQuoted << info.notes;
  out << YAML::EndMap;
  WriteYamlText(out, path, "dataset.yaml");
}

void WriteJoints(const Dataset& d, const fs::path& path) {
  CsvText csv("joints.csv");
  const size_t n = d.joint_names.size();
  if (n == 0) csv.Fail("q_", "joint_names is empty");
  // The optional blocks are written when the first sample has them; all samples must agree.
  const bool has_dq = !d.joints.empty() && d.joints.front().dq.size() > 0;
  const bool has_tau = !d.joints.empty() && d.joints.front().tau.size() > 0;
  csv.Add("t_ns");
  AddNamedHeader(&csv, "q_", d.joint_names);
  if (has_dq) AddNamedHeader(&csv, "dq_", d.joint_names);
  if (has_tau) AddNamedHeader(&csv, "tau_", d.joint_names);
  csv.EndLine();
  for (const JointSample& s : d.joints) {
    CheckSize(csv, "q", s.q.size(), n);
    CheckSize(csv, "dq", s.dq.size(), has_dq ? n : 0);
    CheckSize(csv, "tau", s.tau.size(), has_tau ? n : 0);
    csv.Add(s.t_ns).Add(s.q).Add(s.dq).Add(s.tau);
    csv.EndLine();
  }
  csv.Save(path);
}

void WriteImu(const std::vector<ImuSample>& samples, const fs::path& path) {
  CsvText csv("imu.csv");
  const bool has_orientation = samples.front().orientation.has_value();
  csv.Add("t_ns").Add("wx").Add("wy").Add("wz").Add("ax").Add("ay").Add("az");
  if (has_orientation) csv.Add("qw").Add("qx").Add("qy").Add("qz");
  csv.EndLine();
  for (const ImuSample& s : samples) {
    if (s.orientation.has_value() != has_orientation) {
      csv.Fail("qw", "orientation must be present in all samples or in none");
    }
    csv.Add(s.t_ns).Add(Eigen::VectorXd(s.gyro)).Add(Eigen::VectorXd(s.accel));
    if (has_orientation) csv.AddQuaternion(*s.orientation);
    csv.EndLine();
  }
  csv.Save(path);
}

void WriteFeet(const Dataset& d, const fs::path& path) {
  CsvText csv("feet.csv");
  if (d.foot_names.empty()) csv.Fail("f_", "foot_names is empty");
  csv.Add("t_ns");
  AddNamedHeader(&csv, "f_", d.foot_names);
  csv.EndLine();
  for (const FootForceSample& s : d.feet) {
    CheckSize(csv, "force", s.force.size(), d.foot_names.size());
    csv.Add(s.t_ns).Add(s.force);
    csv.EndLine();
  }
  csv.Save(path);
}

void WriteMocap(const std::vector<MocapSample>& samples, const fs::path& path) {
  CsvText csv("mocap.csv");
  csv.Add("t_ns").Add("object").Add("px").Add("py").Add("pz");
  csv.Add("qw").Add("qx").Add("qy").Add("qz");
  csv.EndLine();
  for (const MocapSample& s : samples) {
    if (s.object.empty() || s.object.find_first_of(", \t\n\r\"") != std::string::npos) {
      csv.Fail("object", "invalid object name '" + s.object + "'");
    }
    csv.Add(s.t_ns).Add(s.object).Add(Eigen::VectorXd(s.p)).AddQuaternion(s.q);
    csv.EndLine();
  }
  csv.Save(path);
}

bool HasPngSignature(const std::string& path) {
  static constexpr char kSignature[8] = {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n'};
  char head[8] = {};
  std::ifstream stream(path, std::ios::binary);
  return stream.read(head, sizeof(head)) && std::equal(head, head + 8, kSignature);
}

void WriteFrames(const Dataset& d, const fs::path& cam_dir) {
  CsvText csv("cam0/frames.csv");
  if (d.frame_images.size() != d.frames.size()) {
    csv.Fail("file", "frame_images has " + std::to_string(d.frame_images.size()) + " entries for " +
                         std::to_string(d.frames.size()) + " frames");
  }
  // Arrival times: on every frame or on none (the column is all or nothing).
  const bool has_arrival = !d.frames.empty() && d.frames.front().t_arrival_ns.has_value();
  for (const CameraFrame& frame : d.frames) {
    if (frame.t_arrival_ns.has_value() != has_arrival) {
      csv.Fail("t_arrival_ns", "set on some frames but not on others (all or none)");
    }
  }
  fs::create_directory(cam_dir);
  csv.Add("t_ns").Add("file");
  if (has_arrival) csv.Add("t_arrival_ns");
  csv.EndLine();
  std::set<std::string> written;
  for (size_t i = 0; i < d.frames.size(); ++i) {
    const CameraFrame& frame = d.frames[i];
    const FrameImage& image = d.frame_images[i];
    if (frame.file.empty() || frame.file.find_first_of("/\\,") != std::string::npos) {
      csv.Fail("file", "'" + frame.file + "' is not a plain file name");
    }
    const fs::path target = cam_dir / frame.file;
    if (written.count(frame.file)) {
      // A re-delivered frame names its original file, already written (the reader checks
      // that it repeats the stamp and that only arrival-ordered streams do this).
    } else if (!image.source_png.empty()) {
      // Copied, not re-encoded: keeps the bytes (and any metadata) as recorded. The
      // signature check stops a JPEG from being stored under a .png name.
      if (!HasPngSignature(image.source_png)) {
        csv.Fail("file", "not a PNG file: " + image.source_png);
      }
      std::error_code ec;
      fs::copy_file(image.source_png, target, ec);
      if (ec) csv.Fail("file", "cannot copy " + image.source_png + ": " + ec.message());
    } else if (!image.pixels.empty()) {
      if (!WritePngFile(target.string(), image.pixels)) {
        csv.Fail("file", "cannot encode PNG " + frame.file);
      }
    } else {
      csv.Fail("file", "no image for frame " + frame.file + " (neither source_png nor pixels)");
    }
    written.insert(frame.file);
    csv.Add(frame.t_ns).Add(frame.file);
    if (has_arrival) csv.Add(*frame.t_arrival_ns);
    csv.EndLine();
  }
  csv.Save(cam_dir / "frames.csv");
}

void WriteTruthBody(const std::vector<BodyStateSample>& samples, const fs::path& path) {
  CsvText csv("truth/body.csv");
  for (const char* name :
       {"t_ns", "px", "py", "pz", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz"}) {
    csv.Add(name);
  }
  csv.EndLine();
  for (const BodyStateSample& s : samples) {
    csv.Add(s.t_ns).Add(Eigen::VectorXd(s.p_w_b)).AddQuaternion(s.q_w_b);
    csv.Add(Eigen::VectorXd(s.v_w_b)).Add(Eigen::VectorXd(s.w_b));
    csv.EndLine();
  }
  csv.Save(path);
}

void WriteTruthContacts(const Dataset& d, const fs::path& path) {
  CsvText csv("truth/contacts.csv");
  if (d.foot_names.empty()) csv.Fail("c_", "foot_names is empty");
  csv.Add("t_ns");
  AddNamedHeader(&csv, "c_", d.foot_names);
  AddNamedHeader(&csv, "slip_", d.foot_names);
  // roll_ columns when every sample carries them.
  const bool roll = std::all_of(d.truth.contacts.begin(), d.truth.contacts.end(),
                                [](const ContactSample& s) { return s.roll_m.size() > 0; });
  if (roll) AddNamedHeader(&csv, "roll_", d.foot_names);
  csv.EndLine();
  for (const ContactSample& s : d.truth.contacts) {
    CheckSize(csv, "contact", static_cast<Eigen::Index>(s.contact.size()), d.foot_names.size());
    CheckSize(csv, "slip_m", s.slip_m.size(), d.foot_names.size());
    csv.Add(s.t_ns);
    for (bool c : s.contact) csv.Add(c ? "1" : "0");
    csv.Add(s.slip_m);
    if (roll) {
      CheckSize(csv, "roll_m", s.roll_m.size(), d.foot_names.size());
      csv.Add(s.roll_m);
    }
    csv.EndLine();
  }
  csv.Save(path);
}

void WriteTruthStances(const Dataset& d, const fs::path& path) {
  CsvText csv("truth/stances.csv");
  for (const char* name : {"foot", "t_start_ns", "t_end_ns", "slide_m", "roll_m", "centre_motion_m", "slip"})
    csv.Add(name);
  csv.EndLine();
  for (const StanceSample& s : d.truth.stances) {
    if (std::find(d.foot_names.begin(), d.foot_names.end(), s.foot) == d.foot_names.end())
      csv.Fail("foot", "'" + s.foot + "' is not one of the dataset's feet");
    csv.Add(s.foot).Add(s.t_start_ns).Add(s.t_end_ns).Add(s.slide_m).Add(s.roll_m).Add(s.centre_motion_m);
    csv.Add(s.slip ? "1" : "0");
    csv.EndLine();
  }
  csv.Save(path);
}

// A text file as it is (truth/robot.urdf).
void WriteTruthText(const std::string& text, const fs::path& path, const std::string& display_name) {
  std::ofstream stream(path, std::ios::binary);
  stream << text;
  stream.close();
  if (!stream) throw DatasetError(display_name, 0, "", "cannot write file");
}

void WriteAll(const Dataset& d, const fs::path& dir, const WriteOptions& options) {
  WriteInfo(d.info, dir / "dataset.yaml");
  WriteCalibrationYaml(d.calibration, (dir / "calibration.yaml").string(), "calibration.yaml");
  if (d.markers) WriteMarkerMapYaml(*d.markers, (dir / "markers.yaml").string(), "markers.yaml");
  WriteJoints(d, dir / "joints.csv");
  if (!d.imu.empty()) WriteImu(d.imu, dir / "imu.csv");
  if (!d.feet.empty()) WriteFeet(d, dir / "feet.csv");
  if (!d.mocap.empty()) WriteMocap(d.mocap, dir / "mocap.csv");
  if (!d.frames.empty()) WriteFrames(d, dir / "cam0");
  if (options.write_truth && !d.truth.empty()) {
    fs::create_directory(dir / "truth");
    if (!d.truth.body.empty()) WriteTruthBody(d.truth.body, dir / "truth" / "body.csv");
    if (!d.truth.contacts.empty()) WriteTruthContacts(d, dir / "truth" / "contacts.csv");
    if (!d.truth.stances.empty()) WriteTruthStances(d, dir / "truth" / "stances.csv");
    if (d.truth.calibration) {
      WriteCalibrationYaml(*d.truth.calibration, (dir / "truth" / "calibration.yaml").string(),
                           "truth/calibration.yaml");
    }
    if (d.truth.markers) {
      WriteMarkerMapYaml(*d.truth.markers, (dir / "truth" / "markers.yaml").string(), "truth/markers.yaml");
    }
    if (!d.truth.robot_urdf.empty())
      WriteTruthText(d.truth.robot_urdf, dir / "truth" / "robot.urdf", "truth/robot.urdf");
  }
}

// A sibling of `dir` that no other writer (thread or process) picks.
fs::path UniqueSibling(const fs::path& dir, const std::string& tag) {
  static std::atomic<uint64_t> counter{0};
  const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
  const std::string name = "." + dir.filename().string() + "." + tag + "-" + std::to_string(::getpid()) +
                           "-" + std::to_string(now) + "-" + std::to_string(counter++);
  return dir.parent_path() / name;
}

}  // namespace

bool WriteOptions::IsValid(std::string* error) const { return true; }

void WriteDataset(const Dataset& dataset, const std::string& dir_name, const WriteOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw DatasetError(dir_name, 0, "WriteOptions", error);
  // Normalise so that "out/run/" has a file name and a parent.
  fs::path dir = fs::absolute(fs::path(dir_name)).lexically_normal();
  if (!dir.has_filename()) dir = dir.parent_path();

  std::error_code ec;
  const bool exists = fs::exists(dir, ec);
  if (exists && !fs::is_directory(dir)) {
    throw DatasetError(dir_name, 0, "", "exists and is not a folder");
  }
  if (exists && !fs::is_empty(dir) && !options.overwrite) {
    throw DatasetError(dir_name, 0, "", "folder exists and is not empty (set overwrite)");
  }

  // Parents that do not exist yet are created and, on failure, removed again: the
  // topmost one created is remembered.
  fs::path first_created;
  for (fs::path p = dir.parent_path(); !p.empty() && !fs::exists(p); p = p.parent_path()) {
    first_created = p;
    if (p == p.parent_path()) break;
  }
  const fs::path temp = UniqueSibling(dir, "tmp");
  const fs::path backup = UniqueSibling(dir, "old");
  try {
    fs::create_directories(temp);
    WriteAll(dataset, temp, options);
    // Read back what was written: the folder only appears if it is a valid dataset
    // (timestamp order, finite values ...), so a writer bug cannot produce a bad file.
    ReadDataset(temp.string(), ReadOptions{});
    if (exists) fs::rename(dir, backup);
    try {
      fs::rename(temp, dir);
    } catch (...) {
      if (exists) fs::rename(backup, dir);
      throw;
    }
    if (exists) fs::remove_all(backup, ec);
  } catch (const DatasetError&) {
    fs::remove_all(temp, ec);
    if (!first_created.empty()) fs::remove_all(first_created, ec);
    throw;
  } catch (const std::exception& e) {
    fs::remove_all(temp, ec);
    if (!first_created.empty()) fs::remove_all(first_created, ec);
    throw DatasetError(dir_name, 0, "", std::string("write failed: ") + e.what());
  }
  VLOG(1) << "wrote dataset " << dir.string();
}

}  // namespace freedog
