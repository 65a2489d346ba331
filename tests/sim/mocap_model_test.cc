#include "datasets/sim/mocap_model.h"

#include <cmath>

#include <gtest/gtest.h>

namespace freedog {
namespace {

TEST(SimMocapModel, DefaultsAreValidAndSubMillimetre) {
  std::string error;
  MocapOptions options;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  EXPECT_LT(options.position_sigma_m, 1e-3);
  options.rate_hz = -1;
  EXPECT_FALSE(options.IsValid(&error));
}

TEST(SimMocapModel, NoiseMatchesOptions) {
  MocapOptions options;
  MocapModel mocap(options, 2);
  const Eigen::Vector3d p(0.4, -0.1, 0.2);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const int n = 20000;
  double sp = 0.0, sq = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const MocapSample s = mocap.Measure(i, p, q);
    EXPECT_EQ(s.object, "body");
    EXPECT_NEAR(s.q.norm(), 1.0, 1e-12);
    mean += s.p - p;
    sp += (s.p - p).squaredNorm();
    const double angle = s.q.angularDistance(q);
    sq += angle * angle;
  }
  EXPECT_LT((mean / n).norm(), 1e-5);
  EXPECT_NEAR(std::sqrt(sp / (3 * n)), options.position_sigma_m, 0.03 * options.position_sigma_m);
  EXPECT_NEAR(std::sqrt(sq / (3 * n)), options.orientation_sigma_rad, 0.03 * options.orientation_sigma_rad);
}

}  // namespace
}  // namespace freedog
