#ifndef FREEDOG_DATASETS_SIM_MOCAP_MODEL_H_
#define FREEDOG_DATASETS_SIM_MOCAP_MODEL_H_

#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datasets/measurements.h"
#include "datasets/random_stream.h"

namespace freedog {

// Motion capture of the body: object poses at about 120 Hz with sub-millimetre accuracy
// (docs/littledog.md, "Control and sensing"). Each sample is the true T_w_b perturbed by
// independent white noise in position and orientation (right-multiplied rotation error).
struct MocapOptions {
  // Output rate [Hz].
  double rate_hz = 120.0;
  // Position noise per axis [m]: "sub-millimetre".
  double position_sigma_m = 3e-4;
  // Orientation noise per axis [rad] (about 0.06 degree: markers ~0.2 m apart at 0.2 mm).
  double orientation_sigma_rad = 1e-3;

  bool IsValid(std::string* error) const;
};

class MocapModel {
 public:
  // `object`: the name the samples carry (kMocapBodyObject for the robot, e.g. "chessboard"
  // for a calibration rig). Each object draws its noise from its own stream.
  MocapModel(const MocapOptions& options, uint64_t seed, const std::string& object = kMocapBodyObject);

  MocapSample Measure(int64_t t_ns, const Eigen::Vector3d& p_w_b, const Eigen::Quaterniond& q_w_b);

 private:
  MocapOptions options_;
  std::string object_;
  RandomStream rng_;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_MOCAP_MODEL_H_
