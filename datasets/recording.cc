#include "datasets/recording.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <regex>

#include "datasets/dataset_error.h"

namespace freedog {

namespace fs = std::filesystem;

RecordingWriter::RecordingWriter(const std::string& dir, const Dataset& header, double segment_s)
    : dir_(dir), segment_s_(segment_s) {
  if (!(segment_s > 0.0)) throw DatasetError(dir, 0, "segment_s", "the segment length must be > 0");
  if (fs::exists(dir_) && !fs::is_empty(dir_))
    throw DatasetError(dir, 0, "", "the recording folder exists and is not empty");
  fs::create_directories(dir_);
  segment_.info = header.info;
  segment_.calibration = header.calibration;
  segment_.markers = header.markers;
  segment_.joint_names = header.joint_names;
  segment_.foot_names = header.foot_names;
}

RecordingWriter::~RecordingWriter() {
  try {
    Finish();
  } catch (...) {
  }
}

void RecordingWriter::MaybeClose(int64_t t_ns) {
  if (!have_start_) {
    have_start_ = true;
    start_ns_ = t_ns;
  }
  if (1e-9 * static_cast<double>(t_ns - start_ns_) >= segment_s_ && !segment_.joints.empty()) {
    Close();
    have_start_ = true;
    start_ns_ = t_ns;
  }
}

void RecordingWriter::Add(const ImuSample& s) {
  MaybeClose(s.t_ns);
  segment_.imu.push_back(s);
}
void RecordingWriter::Add(const JointSample& s) {
  MaybeClose(s.t_ns);
  segment_.joints.push_back(s);
}
void RecordingWriter::Add(const FootForceSample& s) {
  MaybeClose(s.t_ns);
  segment_.feet.push_back(s);
}
void RecordingWriter::Add(const MocapSample& s) {
  MaybeClose(s.t_ns);
  segment_.mocap.push_back(s);
}

void RecordingWriter::Finish() {
  if (!segment_.joints.empty()) Close();
}

void RecordingWriter::Close() {
  char name[32];
  std::snprintf(name, sizeof(name), "segment_%06zu", segments_ + failed_);
  try {
    WriteOptions options;
    options.write_truth = false;
    WriteDataset(segment_, (fs::path(dir_) / name).string(), options);
    ++segments_;
  } catch (const std::exception& e) {
    if (failed_++ == 0) first_error_ = std::string(name) + ": " + e.what();
  }
  segment_.joints.clear();
  segment_.imu.clear();
  segment_.feet.clear();
  segment_.mocap.clear();
}

std::vector<std::string> RecordingSegments(const std::string& dir) {
  std::vector<std::string> out;
  if (!fs::is_directory(dir)) return out;
  static const std::regex kSegment("segment_[0-9]{6}");
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.is_directory() && std::regex_match(e.path().filename().string(), kSegment))
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool IsRecording(const std::string& dir) {
  return !fs::exists(fs::path(dir) / "dataset.yaml") && !RecordingSegments(dir).empty();
}

namespace {

template <typename Sample>
void Append(const std::vector<Sample>& from, const std::string& segment, const char* file,
            std::vector<Sample>* to) {
  if (!from.empty() && !to->empty() && from.front().t_ns < to->back().t_ns)
    throw DatasetError(segment + "/" + file, 1, "t_ns", "goes back in time from the previous segment");
  to->insert(to->end(), from.begin(), from.end());
}

}  // namespace

Dataset ReadRecording(const std::string& dir) {
  const std::vector<std::string> segments = RecordingSegments(dir);
  if (segments.empty()) throw DatasetError(dir, 0, "", "no segment_NNNNNN folder: not a recording");
  Dataset out;
  for (size_t k = 0; k < segments.size(); ++k) {
    Dataset d;
    try {
      d = ReadDataset(segments[k]);
    } catch (const DatasetError& e) {
      throw DatasetError(fs::path(segments[k]).filename().string() + "/" + e.file(), e.line(), e.field(),
                         e.reason());
    }
    const std::string name = fs::path(segments[k]).filename().string();
    if (k == 0) {
      out.info = d.info;
      out.calibration = d.calibration;
      out.markers = d.markers;
      out.joint_names = d.joint_names;
      out.foot_names = d.foot_names;
    } else if (d.joint_names != out.joint_names || d.foot_names != out.foot_names) {
      throw DatasetError(name + "/joints.csv", 1, "", "other joint or foot columns than the first segment");
    }
    Append(d.joints, name, "joints.csv", &out.joints);
    Append(d.imu, name, "imu.csv", &out.imu);
    Append(d.feet, name, "feet.csv", &out.feet);
    Append(d.mocap, name, "mocap.csv", &out.mocap);
  }
  return out;
}

}  // namespace freedog
