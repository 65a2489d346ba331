#include "datasets/sim/imu_model.h"
#include "kinematics/gravity.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace freedog {
namespace {

double StdDev(const std::vector<double>& v) {
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= v.size();
  double var = 0.0;
  for (double x : v) var += (x - mean) * (x - mean);
  return std::sqrt(var / (v.size() - 1));
}

TEST(SimImuModel, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(ImuOptions().IsValid(&error)) << error;
  ImuOptions bad;
  bad.rate_hz = 0.0;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("rate_hz"), std::string::npos);
}

TEST(SimImuModel, WhiteNoiseMatchesDensity) {
  ImuOptions options;
  options.gyro_bias_random_walk = 0.0;
  options.accel_bias_random_walk = 0.0;
  ImuModel imu(options, 11);
  const Eigen::Vector3d g0 = imu.gyro_bias(), a0 = imu.accel_bias();
  std::vector<double> gyro, accel;
  const Eigen::Vector3d f(0.0, 0.0, kGravity);
  for (int i = 0; i < 20000; ++i) {
    const ImuSample s =
        imu.Measure(i * 10000000LL, Eigen::Vector3d::Zero(), f, Eigen::Quaterniond::Identity());
    for (int k = 0; k < 3; ++k) gyro.push_back(s.gyro[k] - g0[k]);
    for (int k = 0; k < 3; ++k) accel.push_back(s.accel[k] - f[k] - a0[k]);
  }
  // 60000 samples: the sample standard deviation is within ~0.6 % (1 sigma).
  EXPECT_NEAR(StdDev(gyro), options.gyro_noise_density * 10.0, 0.03 * 1.7e-2);
  EXPECT_NEAR(StdDev(accel), options.accel_noise_density * 10.0, 0.03 * 2e-2);
}

TEST(SimImuModel, BiasesStartAtTheirSigmaAndRandomWalk) {
  ImuOptions options;
  // Initial biases over many seeds.
  std::vector<double> g, a;
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    ImuModel imu(options, seed);
    for (int k = 0; k < 3; ++k) g.push_back(imu.gyro_bias()[k]);
    for (int k = 0; k < 3; ++k) a.push_back(imu.accel_bias()[k]);
  }
  EXPECT_NEAR(StdDev(g), options.gyro_bias_sigma, 0.05 * options.gyro_bias_sigma);
  EXPECT_NEAR(StdDev(a), options.accel_bias_sigma, 0.05 * options.accel_bias_sigma);

  // Random walk: after T seconds the bias has moved by sigma_rw sqrt(T) per axis.
  options.gyro_bias_random_walk = 1e-3;
  options.accel_bias_random_walk = 2e-3;
  const int steps = 1000;  // 10 s at 100 Hz
  std::vector<double> dg, da;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    ImuModel imu(options, seed);
    const Eigen::Vector3d g0 = imu.gyro_bias(), a0 = imu.accel_bias();
    for (int i = 0; i <= steps; ++i)
      imu.Measure(i * 10000000LL, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                  Eigen::Quaterniond::Identity());
    for (int k = 0; k < 3; ++k) dg.push_back(imu.gyro_bias()[k] - g0[k]);
    for (int k = 0; k < 3; ++k) da.push_back(imu.accel_bias()[k] - a0[k]);
  }
  const double t = steps * 0.01;
  EXPECT_NEAR(StdDev(dg), 1e-3 * std::sqrt(t), 0.1 * 1e-3 * std::sqrt(t));
  EXPECT_NEAR(StdDev(da), 2e-3 * std::sqrt(t), 0.1 * 2e-3 * std::sqrt(t));
}

TEST(SimImuModel, OrientationEstimateDriftsSlowly) {
  ImuOptions options;
  const double t = 55.0;  // the walk_straight trial
  std::vector<double> yaw, tilt;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    ImuModel imu(options, seed);
    const Eigen::Quaterniond q_true(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
    ImuSample s;
    for (int i = 0; i <= 5500; ++i)
      s = imu.Measure(i * 10000000LL, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), q_true);
    ASSERT_TRUE(s.orientation.has_value());
    const Eigen::Vector3d e = imu.orientation_error();
    yaw.push_back(e[2]);
    tilt.push_back(e[0]);
    tilt.push_back(e[1]);
    // The sample's quaternion is the true one with exactly that error applied.
    const Eigen::Quaterniond expected =
        Eigen::Quaterniond(Eigen::AngleAxisd(e[2], Eigen::Vector3d::UnitZ())) * q_true *
        Eigen::Quaterniond(Eigen::AngleAxisd(Eigen::Vector3d(e[0], e[1], 0).norm(),
                                             Eigen::Vector3d(e[0], e[1], 0).normalized()));
    EXPECT_NEAR(s.orientation->angularDistance(expected), 0.0, 1e-9);
  }
  EXPECT_NEAR(StdDev(yaw), options.orientation_yaw_random_walk * std::sqrt(t),
              0.12 * options.orientation_yaw_random_walk * std::sqrt(t));
  EXPECT_NEAR(StdDev(tilt), options.orientation_tilt_sigma, 0.1 * options.orientation_tilt_sigma);
}

TEST(SimImuModel, SameSeedSameSamples) {
  ImuModel a(ImuOptions(), 5), b(ImuOptions(), 5);
  for (int i = 0; i < 100; ++i) {
    const ImuSample sa =
        a.Measure(i, Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones(), Eigen::Quaterniond::Identity());
    const ImuSample sb =
        b.Measure(i, Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones(), Eigen::Quaterniond::Identity());
    EXPECT_EQ(sa.gyro, sb.gyro);
    EXPECT_EQ(sa.accel, sb.accel);
    EXPECT_EQ(sa.orientation->coeffs(), sb.orientation->coeffs());
  }
}

}  // namespace
}  // namespace freedog
