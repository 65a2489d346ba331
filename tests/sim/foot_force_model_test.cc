#include "datasets/sim/foot_force_model.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace freedog {
namespace {

TEST(SimFootForceModel, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(FootForceOptions().IsValid(&error)) << error;
  FootForceOptions bad;
  bad.noise_sigma_n = -1.0;
  EXPECT_FALSE(bad.IsValid(&error));
}

TEST(SimFootForceModel, ReadsTheForceAlongTheLegWithGainOffsetAndNoise) {
  FootForceOptions options;
  options.drift_random_walk = 0.0;
  FootForceModel model(options, 4, 9);
  // A 10 N vertical load on a leg tilted 30 degrees reads 10 cos 30 (times the gain).
  const std::vector<Eigen::Vector3d> force(4, Eigen::Vector3d(0, 0, 10.0));
  const double c = std::cos(M_PI / 6.0);
  const std::vector<Eigen::Vector3d> axis(4, Eigen::Vector3d(std::sin(M_PI / 6.0), 0, c));
  const int n = 20000;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(4), sum2 = Eigen::VectorXd::Zero(4);
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd f = model.Measure(force, axis, 0.01);
    const Eigen::VectorXd e = f - (10.0 * c * model.gain() + model.offset_n());
    sum += e;
    sum2 += e.cwiseProduct(e);
  }
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(sum[k] / n, 0.0, 0.03);
    EXPECT_NEAR(std::sqrt(sum2[k] / n), options.noise_sigma_n, 0.03 * options.noise_sigma_n);
  }
}

TEST(SimFootForceModel, OffsetDriftsAsARandomWalk) {
  FootForceOptions options;
  options.drift_random_walk = 0.2;
  const double t = 25.0;
  double var = 0.0;
  int count = 0;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    FootForceModel model(options, 4, seed);
    const Eigen::VectorXd o0 = model.offset_n();
    const std::vector<Eigen::Vector3d> zero(4, Eigen::Vector3d::Zero());
    for (int i = 0; i < 2500; ++i) model.Measure(zero, zero, 0.01);
    const Eigen::VectorXd d = model.offset_n() - o0;
    var += d.squaredNorm();
    count += 4;
  }
  EXPECT_NEAR(std::sqrt(var / count), 0.2 * std::sqrt(t), 0.1 * 0.2 * std::sqrt(t));
}

}  // namespace
}  // namespace freedog
