#ifndef FREEDOG_DATASETS_TUM_TRAJECTORY_H_
#define FREEDOG_DATASETS_TUM_TRAJECTORY_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace freedog {

// One pose of a trajectory: T_w_b at time t_ns (the estimators' output, the mocap truth).
struct StampedPose {
  int64_t t_ns = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

// TUM RGB-D trajectory format, read unchanged by evo and the TUM benchmark scripts:
// one pose per line, `t x y z qx qy qz qw`, separated by single spaces, t in seconds.
//
// Writing: t with exactly 9 decimals (so the int64 nanoseconds survive: 1.5 s is written
// "1.500000000"), the other numbers with 17 significant digits (bit-exact round trip).
// A first comment line "# t x y z qx qy qz qw" is written. Throws DatasetError on I/O
// failure or non-increasing time.
void WriteTumTrajectory(const std::vector<StampedPose>& poses, const std::string& path);

// Reading: blank lines and lines starting with '#' are skipped; fields may be separated by
// any run of spaces or tabs; t is decimal seconds and is converted to nanoseconds exactly
// when it has at most 9 decimals (rounded to the nearest nanosecond otherwise). Throws
// DatasetError naming `path`, the 1-based line and the field (t, x, ..., qw) for a wrong
// field count, a non-numeric / NaN / Inf value, a non-unit quaternion (tolerance
// `quaternion_norm_tolerance`) or non-increasing time. Loads nothing partially.
std::vector<StampedPose> ReadTumTrajectory(const std::string& path, double quaternion_norm_tolerance = 1e-3);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_TUM_TRAJECTORY_H_
