#ifndef FREEDOG_DATASETS_CALIBRATION_H_
#define FREEDOG_DATASETS_CALIBRATION_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vision/camera_intrinsics.h"

namespace freedog {

// A rigid transform as stored in calibration files: translation plus unit quaternion.
// Kept in this form (rather than an Isometry3d) so that files round-trip bit for bit;
// the conversion to a matrix form would not be exactly invertible.
struct StoredTransform {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();

  Eigen::Isometry3d ToIsometry() const;
  static StoredTransform FromIsometry(const Eigen::Isometry3d& T);
};

// calibration.yaml (and truth/calibration.yaml, same schema):
//
//   camera:                      # absent for a camera-less dataset
//     image_width: 64
//     image_height: 48
//     camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
//     distortion_model: plumb_bob
//     distortion_coefficients: {rows: 1, cols: 5, data: [k1, k2, p1, p2, k3]}
//     T_b_c: {translation: [x, y, z], rotation: [qw, qx, qy, qz]}
//     td_s: -0.06
//   imu:                         # optional
//     T_b_i: {translation: [x, y, z], rotation: [qw, qx, qy, qz]}
//   noise:                       # optional, name -> value (SI units, name says which)
//     gyro_noise_density: 1.7e-4
//   sigma:                       # optional: 1σ of calibrated values (freedog-calibrate all)
//     fx: 0.4                    # [px]; fy cx cy likewise, k1 k2 p1 p2 k3 unitless
//     T_b_c_x: 1.8e-4            # [m]; T_b_c_y, T_b_c_z
//     T_b_c_rx: 4.1e-4           # [rad], rotation about B's axes (T = Exp(δ) T̂); _ry, _rz
//     td_s: 3.0e-4               # [s]
//
// The matrix layout is that of OpenCV / ROS camera_calibration YAML files so those tools
// read the intrinsics unchanged.
struct Calibration {
  // Camera cam0. When `camera` is set, T_b_c and td_s are set as well; a camera-less
  // dataset has none of the three.
  std::optional<CameraIntrinsics> camera;
  std::optional<StoredTransform> T_b_c;  // camera frame C -> body frame B
  // Camera time offset [s], convention t_true = t_stamp + td_s: a camera whose stamps
  // are 60 ms later than the exposure has td_s = -0.06.
  std::optional<double> td_s;
  std::optional<StoredTransform> T_b_i;  // IMU frame I -> body frame B
  std::map<std::string, double> noise;   // noise figures, e.g. "accel_noise_density"
  std::map<std::string, double> sigma;   // 1σ of calibrated values, names as above
};

// Sets *value to the noise figure `key` of calibration.yaml when the file states it (else
// leaves it); returns whether it did. The estimators' Options::FromCalibration use it.
bool ReadNoise(const Calibration& calibration, const std::string& key, double* value);

// The time a camera image was really taken, from its stamp and the offset td_s:
// t_true = t_stamp + td_s (docs/architecture.md, "Conventions"). Rounded to the nanosecond.
int64_t CameraTrueTimeNs(int64_t stamp_ns, double td_s);

// Reads/writes the YAML above. `display_name` names the file in DatasetError messages
// (e.g. "calibration.yaml" or "truth/calibration.yaml"). Every key is checked: unknown
// keys, wrong types, non-finite numbers, non-unit quaternions and a malformed camera
// matrix are errors. Writing throws DatasetError on I/O failure.
// `quaternion_norm_tolerance`: how far |q| may be from 1 (files from other tools often
// print quaternions with 6 decimals).
Calibration ReadCalibrationYaml(const std::string& path, const std::string& display_name,
                                double quaternion_norm_tolerance = 1e-3);
void WriteCalibrationYaml(const Calibration& calibration, const std::string& path,
                          const std::string& display_name = "calibration.yaml");

}  // namespace freedog

#endif  // FREEDOG_DATASETS_CALIBRATION_H_
