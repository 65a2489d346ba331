#ifndef FREEDOG_DATASETS_SIM_FOOT_FORCE_MODEL_H_
#define FREEDOG_DATASETS_SIM_FOOT_FORCE_MODEL_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "datasets/random_stream.h"

namespace freedog {

// LittleDog's foot force sensors: single-axis, at the base of each foot, along the lower
// leg; their values depend on the contact angle, drift and are very noisy (thesis §1.2).
// The reading of foot k is
//     f_k = g_k (F_k . u_k) + o_k(t) + n,   n ~ N(0, noise_sigma^2)
// where F_k is the ground reaction force on the foot, u_k the unit vector from the foot
// centre up the lower leg (so a loaded foot reads positive and the reading falls with the
// cosine of the contact angle), g_k a per-foot gain error and o_k an offset that starts
// random and random-walks (drift).
struct FootForceOptions {
  // White noise per sample [N]. The robot weighs about 28 N, so a stance foot carries
  // 7-10 N; 0.8 N is "very noisy" without drowning the contact signal.
  double noise_sigma_n = 0.8;
  // Standard deviation of the initial offset per foot [N].
  double offset_sigma_n = 0.5;
  // Offset drift, random walk density [N/sqrt(s)].
  double drift_random_walk = 0.05;
  // Standard deviation of the per-foot gain error (gain = 1 + N(0, sigma^2)).
  double gain_sigma = 0.1;

  bool IsValid(std::string* error) const;
};

class FootForceModel {
 public:
  FootForceModel(const FootForceOptions& options, int num_feet, uint64_t seed);

  // One reading of every foot. force_w[k]: ground reaction force on foot k in W [N];
  // axis_w[k]: unit vector from foot k's centre toward its knee in W; dt_s: time since the
  // previous reading (drives the drift).
  Eigen::VectorXd Measure(const std::vector<Eigen::Vector3d>& force_w,
                          const std::vector<Eigen::Vector3d>& axis_w, double dt_s);

  const Eigen::VectorXd& gain() const { return gain_; }
  const Eigen::VectorXd& offset_n() const { return offset_; }

 private:
  FootForceOptions options_;
  RandomStream rng_;
  Eigen::VectorXd gain_;
  Eigen::VectorXd offset_;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_FOOT_FORCE_MODEL_H_
