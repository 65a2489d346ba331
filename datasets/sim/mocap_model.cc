#include "datasets/sim/mocap_model.h"

#include <cmath>

namespace freedog {

bool MocapOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "MocapOptions: " + what;
    return false;
  };
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0 || rate_hz > 1000.0)
    return fail("rate_hz must be in (0, 1000] (the physics runs at 1 kHz)");
  if (!std::isfinite(position_sigma_m) || position_sigma_m < 0.0)
    return fail("position_sigma_m must be >= 0");
  if (!std::isfinite(orientation_sigma_rad) || orientation_sigma_rad < 0.0)
    return fail("orientation_sigma_rad must be >= 0");
  return true;
}

MocapModel::MocapModel(const MocapOptions& options, uint64_t seed, const std::string& object)
    : options_(options),
      object_(object),
      // The body keeps the stream name it always had, so its noise does not change.
      rng_(seed, object == kMocapBodyObject ? std::string("mocap") : "mocap_" + object) {}

MocapSample MocapModel::Measure(int64_t t_ns, const Eigen::Vector3d& p_w_b, const Eigen::Quaterniond& q_w_b) {
  MocapSample sample;
  sample.t_ns = t_ns;
  sample.object = object_;
  for (int k = 0; k < 3; ++k) sample.p[k] = p_w_b[k] + rng_.Gaussian(options_.position_sigma_m);
  Eigen::Vector3d e;
  for (int k = 0; k < 3; ++k) e[k] = rng_.Gaussian(options_.orientation_sigma_rad);
  const double angle = e.norm();
  Eigen::Quaterniond q = q_w_b;
  if (angle > 0.0) q = q_w_b * Eigen::Quaterniond(Eigen::AngleAxisd(angle, e / angle));
  q.normalize();
  if (q.w() < 0.0) q.coeffs() *= -1.0;
  sample.q = q;
  return sample;
}

}  // namespace freedog
