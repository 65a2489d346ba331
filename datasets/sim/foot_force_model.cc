#include "datasets/sim/foot_force_model.h"

#include <algorithm>
#include <cmath>

namespace freedog {

bool FootForceOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "FootForceOptions: " + what;
    return false;
  };
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!nonneg(noise_sigma_n)) return fail("noise_sigma_n must be >= 0");
  if (!nonneg(offset_sigma_n)) return fail("offset_sigma_n must be >= 0");
  if (!nonneg(drift_random_walk)) return fail("drift_random_walk must be >= 0");
  if (!nonneg(gain_sigma) || gain_sigma > 0.5) return fail("gain_sigma must be in [0, 0.5]");
  return true;
}

FootForceModel::FootForceModel(const FootForceOptions& options, int num_feet, uint64_t seed)
    : options_(options), rng_(seed, "foot_force"), gain_(num_feet), offset_(num_feet) {
  for (int k = 0; k < num_feet; ++k) gain_[k] = 1.0 + rng_.Gaussian(options_.gain_sigma);
  for (int k = 0; k < num_feet; ++k) offset_[k] = rng_.Gaussian(options_.offset_sigma_n);
}

Eigen::VectorXd FootForceModel::Measure(const std::vector<Eigen::Vector3d>& force_w,
                                        const std::vector<Eigen::Vector3d>& axis_w, double dt_s) {
  const int n = static_cast<int>(gain_.size());
  Eigen::VectorXd reading(n);
  const double drift = options_.drift_random_walk * std::sqrt(std::max(dt_s, 0.0));
  for (int k = 0; k < n; ++k) {
    offset_[k] += rng_.Gaussian(drift);
    reading[k] = gain_[k] * force_w[k].dot(axis_w[k]) + offset_[k] + rng_.Gaussian(options_.noise_sigma_n);
  }
  return reading;
}

}  // namespace freedog
