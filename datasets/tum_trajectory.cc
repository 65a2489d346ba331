#include "datasets/tum_trajectory.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "datasets/dataset_error.h"
#include "datasets/number_format.h"

namespace freedog {
namespace {

constexpr const char* kFieldNames[8] = {"t", "x", "y", "z", "qx", "qy", "qz", "qw"};

// "1.500000000" for 1500000000 ns; handles negative times (before the dataset start).
std::string FormatSeconds(int64_t t_ns) {
  const bool negative = t_ns < 0;
  // Work on the unsigned magnitude so INT64_MIN does not overflow.
  const uint64_t magnitude =
      negative ? uint64_t(0) - static_cast<uint64_t>(t_ns) : static_cast<uint64_t>(t_ns);
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "%s%llu.%09llu", negative ? "-" : "",
                static_cast<unsigned long long>(magnitude / 1000000000ull),
                static_cast<unsigned long long>(magnitude % 1000000000ull));
  return buffer;
}

// Exact decimal seconds to nanoseconds when the text has <= 9 decimals; otherwise (or
// for exponent notation) through double, rounded to the nearest nanosecond.
bool ParseSeconds(const std::string& text, int64_t* t_ns) {
  double seconds = 0.0;
  if (!ParseFiniteDouble(text, &seconds)) return false;
  const size_t dot = text.find('.');
  const bool plain = text.find_first_of("eE") == std::string::npos;
  if (plain && (dot == std::string::npos || text.size() - dot - 1 <= 9)) {
    std::string integer = dot == std::string::npos ? text : text.substr(0, dot);
    std::string fraction = dot == std::string::npos ? "" : text.substr(dot + 1);
    bool negative = false;
    if (!integer.empty() && (integer[0] == '-' || integer[0] == '+')) {
      negative = integer[0] == '-';
      integer.erase(0, 1);
    }
    fraction.resize(9, '0');
    int64_t whole = 0, frac = 0;
    if (integer.empty()) integer = "0";
    if (!ParseInt64(integer, &whole) || !ParseInt64(fraction, &frac)) return false;
    if (whole > 9223372035) return false;  // would overflow int64 nanoseconds
    const int64_t magnitude = whole * 1000000000 + frac;
    *t_ns = negative ? -magnitude : magnitude;
    return true;
  }
  if (std::abs(seconds) > 9.2e9) return false;
  *t_ns = static_cast<int64_t>(std::llround(seconds * 1e9));
  return true;
}

}  // namespace

void WriteTumTrajectory(const std::vector<StampedPose>& poses, const std::string& path) {
  std::string text = "# t x y z qx qy qz qw\n";
  for (size_t i = 0; i < poses.size(); ++i) {
    const StampedPose& pose = poses[i];
    if (i > 0 && pose.t_ns <= poses[i - 1].t_ns) {
      throw DatasetError(path, static_cast<int>(i + 2), "t", "time does not increase");
    }
    text += FormatSeconds(pose.t_ns);
    for (double v : {pose.p.x(), pose.p.y(), pose.p.z(), pose.q.x(), pose.q.y(), pose.q.z(), pose.q.w()}) {
      text += ' ';
      text += FormatDouble(v);
    }
    text += '\n';
  }
  std::ofstream stream(path, std::ios::binary);
  stream << text;
  stream.close();
  if (!stream) throw DatasetError(path, 0, "", "cannot write file");
}

std::vector<StampedPose> ReadTumTrajectory(const std::string& path, double quaternion_norm_tolerance) {
  std::ifstream stream(path);
  if (!stream) throw DatasetError(path, 0, "", "cannot open file");
  std::vector<StampedPose> poses;
  std::string line_text;
  int line = 0;
  while (std::getline(stream, line_text)) {
    ++line;
    if (!line_text.empty() && line_text.back() == '\r') line_text.pop_back();
    const size_t first = line_text.find_first_not_of(" \t");
    if (first == std::string::npos || line_text[first] == '#') continue;

    std::vector<std::string> fields;
    std::istringstream words(line_text);
    for (std::string word; words >> word;) fields.push_back(word);
    if (fields.size() != 8) {
      throw DatasetError(path, line, "",
                         "expected 8 fields 't x y z qx qy qz qw', got " + std::to_string(fields.size()));
    }
    StampedPose pose;
    if (!ParseSeconds(fields[0], &pose.t_ns)) {
      throw DatasetError(path, line, "t", "not a finite time in seconds: '" + fields[0] + "'");
    }
    double v[8];
    for (int k = 1; k < 8; ++k) {
      if (!ParseDouble(fields[k], &v[k])) {
        throw DatasetError(path, line, kFieldNames[k], "not a number: '" + fields[k] + "'");
      }
      if (!std::isfinite(v[k])) {
        throw DatasetError(path, line, kFieldNames[k], "NaN or infinite value: '" + fields[k] + "'");
      }
    }
    pose.p = Eigen::Vector3d(v[1], v[2], v[3]);
    pose.q = Eigen::Quaterniond(v[7], v[4], v[5], v[6]);
    if (std::abs(pose.q.norm() - 1.0) > quaternion_norm_tolerance) {
      throw DatasetError(path, line, "qx", "quaternion is not unit");
    }
    if (!poses.empty() && pose.t_ns <= poses.back().t_ns) {
      throw DatasetError(path, line, "t", "time does not increase");
    }
    poses.push_back(pose);
  }
  if (stream.bad()) throw DatasetError(path, line, "", "read error");
  return poses;
}

}  // namespace freedog
