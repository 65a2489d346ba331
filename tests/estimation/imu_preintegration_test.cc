#include "estimation/imu_preintegration.h"

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "estimation/imu_factor.h"
#include "estimation/state_blocks.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

// A smooth analytic trajectory: position and rotation vector are sums of sines, so the
// body rate and specific force are known in closed form at any time.
struct TrueState {
  Eigen::Matrix3d R;
  Eigen::Vector3d p, v, a;
  Eigen::Vector3d omega_b;  // body rate
  Eigen::Vector3d f_b;      // specific force R^T (a - g)
};

TrueState Truth(double t) {
  TrueState s;
  s.p << 0.5 * std::sin(2 * t) + 0.3 * t, 0.4 * std::cos(1.5 * t), 0.1 * std::sin(3 * t);
  s.v << std::cos(2 * t) + 0.3, -0.6 * std::sin(1.5 * t), 0.3 * std::cos(3 * t);
  s.a << -2 * std::sin(2 * t), -0.9 * std::cos(1.5 * t), -0.9 * std::sin(3 * t);
  const Eigen::Vector3d phi(0.3 * std::sin(1.3 * t), 0.2 * (std::cos(2 * t) - 1.0) + 0.1,
                            0.5 * t + 0.1 * std::sin(t));
  const Eigen::Vector3d phi_dot(0.39 * std::cos(1.3 * t), -0.4 * std::sin(2 * t), 0.5 + 0.1 * std::cos(t));
  s.R = ExpSO3<double>(phi);
  // d/dt Exp(phi) = Exp(phi) [Jr(phi) phi_dot]x, the right-Jacobian definition.
  s.omega_b = RightJacobianSO3<double>(phi) * phi_dot;
  s.f_b = s.R.transpose() * (s.a - GravityW());
  return s;
}

const Eigen::Vector3d kGyroBias(0.01, -0.02, 0.005);
const Eigen::Vector3d kAccelBias(0.05, -0.03, 0.1);

// Noise-free measurements over [0, duration] at `rate_hz`, each interval fed with the true
// rate and specific force at its midpoint time plus the constant biases above.
ImuPreintegration IntegrateTruth(double rate_hz, double duration, const Eigen::Vector3d& bg,
                                 const Eigen::Vector3d& ba) {
  ImuPreintegration pre(bg, ba, ImuNoiseOptions());
  const int n = static_cast<int>(std::lround(rate_hz * duration));
  const double dt = duration / n;
  for (int k = 0; k < n; ++k) {
    const TrueState s = Truth((k + 0.5) * dt);
    pre.Integrate(dt, s.omega_b + kGyroBias, s.f_b + kAccelBias);
  }
  return pre;
}

struct PredictionError {
  double rotation, velocity, position;
};

PredictionError PredictError(const ImuPreintegration& pre, double duration) {
  const TrueState s0 = Truth(0.0), s1 = Truth(duration);
  Rigid3d T_j;
  Eigen::Vector3d v_j;
  pre.Predict(Rigid3d(s0.R, s0.p), s0.v, kGyroBias, kAccelBias, &T_j, &v_j);
  return {LogSO3<double>(Eigen::Matrix3d(s1.R.transpose() * T_j.Rotation())).norm(), (v_j - s1.v).norm(),
          (T_j.t - s1.p).norm()};
}

TEST(ImuPreintegrationTest, NoiseFreePredictionMatchesAnalyticTrajectory) {
  const ImuPreintegration pre = IntegrateTruth(1000.0, 1.0, kGyroBias, kAccelBias);
  EXPECT_EQ(pre.num_samples(), 1000u);
  EXPECT_NEAR(pre.sum_dt(), 1.0, 1e-12);  // sum of 1000 x 1 ms up to rounding
  const PredictionError e = PredictError(pre, 1.0);
  std::printf("1 kHz prediction error: rotation %.3e rad, velocity %.3e m/s, position %.3e m\n", e.rotation,
              e.velocity, e.position);
  // The midpoint step is second order: the global error is O(dt^2) times the trajectory's
  // third derivatives (~1-10 here), i.e. ~1e-6 at 1 ms; the bounds leave a factor ~10.
  EXPECT_LT(e.rotation, 1e-6);
  EXPECT_LT(e.velocity, 1e-5);
  EXPECT_LT(e.position, 1e-5);

  // Halving the rate must multiply the error by ~4 (second-order scheme, not first order
  // like Forster's Euler step, which would give ~2); 3 to 5 allows the O(dt^3) remainder.
  const PredictionError e2 = PredictError(IntegrateTruth(500.0, 1.0, kGyroBias, kAccelBias), 1.0);
  std::printf("500 Hz / 1 kHz error ratio: rotation %.2f, velocity %.2f, position %.2f\n",
              e2.rotation / e.rotation, e2.velocity / e.velocity, e2.position / e.position);
  EXPECT_GT(e2.velocity / e.velocity, 3.0);
  EXPECT_LT(e2.velocity / e.velocity, 5.0);
  EXPECT_GT(e2.position / e.position, 3.0);
  EXPECT_LT(e2.position / e.position, 5.0);
}

TEST(ImuPreintegrationTest, FactorResidualVanishesAtTrueStates) {
  auto pre = std::make_shared<ImuPreintegration>(IntegrateTruth(1000.0, 1.0, kGyroBias, kAccelBias));
  const TrueState s0 = Truth(0.0), s1 = Truth(1.0);
  double pose_i[7], pose_j[7], sb_i[9], sb_j[9];
  SetPoseBlock(Rigid3d(s0.R, s0.p), pose_i);
  SetPoseBlock(Rigid3d(s1.R, s1.p), pose_j);
  Eigen::Map<Eigen::Matrix<double, 9, 1>>(sb_i) << s0.v, kGyroBias, kAccelBias;
  Eigen::Map<Eigen::Matrix<double, 9, 1>>(sb_j) << s1.v, kGyroBias, kAccelBias;

  const Eigen::Matrix<double, 15, 1> raw = ImuResidual(*pre, pose_i, sb_i, pose_j, sb_j);
  std::unique_ptr<ceres::CostFunction> cost(MakeImuFactor(pre));
  const double* blocks[] = {pose_i, sb_i, pose_j, sb_j};
  Eigen::Matrix<double, 15, 1> whitened;
  ASSERT_TRUE(cost->Evaluate(blocks, whitened.data(), nullptr));
  std::printf(
      "residual at truth: raw |r_p| %.3e m, |r_phi| %.3e rad, |r_v| %.3e m/s; "
      "whitened |r| %.3e\n",
      raw.segment<3>(kImuDp).norm(), raw.segment<3>(kImuDphi).norm(), raw.segment<3>(kImuDv).norm(),
      whitened.norm());
  // Same integration error as the prediction above (~1e-6), with the same margin.
  EXPECT_LT(raw.segment<3>(kImuDp).norm(), 1e-5);
  EXPECT_LT(raw.segment<3>(kImuDphi).norm(), 1e-6);
  EXPECT_LT(raw.segment<3>(kImuDv).norm(), 1e-5);
  EXPECT_EQ(raw.tail<6>().norm(), 0.0);  // equal biases at i and j
  // The noise sigmas after 1 s are ~1e-3, so the whitened residual is ~1e-6 / 1e-3; far
  // below the chi-square scale 1 of a consistent factor.
  EXPECT_LT(whitened.norm(), 1e-2);
}

// Largest error of the first-order corrected deltas against re-integration.
double CorrectionError(const ImuPreintegration& pre, const Eigen::Vector3d& bg, const Eigen::Vector3d& ba,
                       double* first_order_change) {
  ImuPreintegration rep = pre;
  rep.Repropagate(bg, ba);
  const double e_phi = QuaternionLog<double>(pre.CorrectedDeltaQ(bg).conjugate() * rep.delta_q()).norm();
  const double e_v = (pre.CorrectedDeltaV(bg, ba) - rep.delta_v()).norm();
  const double e_p = (pre.CorrectedDeltaP(bg, ba) - rep.delta_p()).norm();
  *first_order_change = (pre.CorrectedDeltaV(bg, ba) - pre.delta_v()).norm();
  return std::max({e_phi, e_v, e_p});
}

TEST(ImuPreintegrationTest, BiasJacobiansMatchRepropagation) {
  const Eigen::Vector3d bg0(0.003, -0.004, 0.002), ba0(0.02, 0.01, -0.03);
  const ImuPreintegration pre = IntegrateTruth(200.0, 1.0, bg0, ba0);

  // Central differences of Repropagate, column by column.
  const double h = 1e-6;
  double max_rel = 0.0;
  for (int c = 0; c < 6; ++c) {
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    d[c] = h;
    ImuPreintegration plus = pre, minus = pre;
    plus.Repropagate(bg0 + d.head<3>(), ba0 + d.tail<3>());
    minus.Repropagate(bg0 - d.head<3>(), ba0 - d.tail<3>());
    const Eigen::Vector3d num_phi = QuaternionLog<double>(pre.delta_q().conjugate() * plus.delta_q()) -
                                    QuaternionLog<double>(pre.delta_q().conjugate() * minus.delta_q());
    const Eigen::Vector3d num_v = plus.delta_v() - minus.delta_v();
    const Eigen::Vector3d num_p = plus.delta_p() - minus.delta_p();
    const Eigen::Vector3d ana_phi = c < 3 ? Eigen::Vector3d(pre.dR_dbg().col(c)) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d ana_v = c < 3 ? pre.dv_dbg().col(c) : pre.dv_dba().col(c - 3);
    const Eigen::Vector3d ana_p = c < 3 ? pre.dp_dbg().col(c) : pre.dp_dba().col(c - 3);
    const auto rel = [&](const Eigen::Vector3d& num, const Eigen::Vector3d& ana) {
      return (num / (2 * h) - ana).norm() / std::max(ana.norm(), 1e-3);
    };
    max_rel = std::max({max_rel, rel(num_phi, ana_phi), rel(num_v, ana_v), rel(num_p, ana_p)});
  }
  std::printf("bias Jacobians vs central differences of Repropagate: max rel error %.3e\n", max_rel);
  // Central differences with h = 1e-6 are good to ~1e-8 (rounding eps/h, truncation h^2);
  // an error in the Jacobian recursion would show at O(1).
  EXPECT_LT(max_rel, 1e-6);

  // Second order: halving the perturbation divides the first-order residual error by 4.
  const Eigen::Vector3d dbg(4e-3, -2e-3, 6e-3), dba(4e-2, -6e-2, 2e-2);
  double change1, change2;
  const double e1 = CorrectionError(pre, bg0 + dbg, ba0 + dba, &change1);
  const double e2 = CorrectionError(pre, bg0 + 0.5 * dbg, ba0 + 0.5 * dba, &change2);
  std::printf(
      "first-order correction error: %.3e (full step, change %.3e), %.3e (half), "
      "ratio %.3f\n",
      e1, change1, e2, e2 / e1);
  // Quadratic remainder: ratio 1/4 up to the O(d^3) term; a wrong Jacobian would leave a
  // linear error and a ratio near 1/2.
  EXPECT_GT(e2 / e1, 0.22);
  EXPECT_LT(e2 / e1, 0.28);
  // And the remainder is small against the correction itself (|d| ~ 1e-2 relative).
  EXPECT_LT(e1, 1e-2 * change1);
}

TEST(ImuPreintegrationTest, RepropagateKeepsSamplesAndMovesLinearisationPoint) {
  ImuPreintegration pre = IntegrateTruth(100.0, 0.5, kGyroBias, kAccelBias);
  const Eigen::Vector3d dv = pre.delta_v();
  pre.Repropagate(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_EQ(pre.num_samples(), 50u);  // nothing appended or dropped
  EXPECT_EQ(pre.linearization_gyro_bias(), Eigen::Vector3d::Zero());
  pre.Repropagate(kGyroBias, kAccelBias);
  EXPECT_LT((pre.delta_v() - dv).norm(), 1e-15);  // bit-for-bit same arithmetic back
}

TEST(ImuPreintegrationTest, CovarianceMatchesMonteCarlo) {
  const ImuNoiseOptions noise;
  const double rate = 100.0, duration = 1.0;  // LittleDog's IMU rate
  const int n = static_cast<int>(rate * duration);
  const double dt = 1.0 / rate;
  const ImuPreintegration truth = IntegrateTruth(rate, duration, kGyroBias, kAccelBias);

  std::mt19937 rng(42);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto gauss3 = [&](double sigma) -> Eigen::Vector3d {
    return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * sigma;
  };
  const int kRuns = 2000;
  Eigen::Matrix<double, 15, 15> sum_sq = Eigen::Matrix<double, 15, 15>::Zero();
  Eigen::Matrix<double, 15, 15> reference;
  for (int run = 0; run < kRuns; ++run) {
    ImuPreintegration pre(kGyroBias, kAccelBias, noise);
    Eigen::Vector3d bg = kGyroBias, ba = kAccelBias;
    for (int k = 0; k < n; ++k) {
      const TrueState s = Truth((k + 0.5) * dt);
      // ImuModel's discretisation: white noise sigma / sqrt(dt), the bias walks by
      // sigma sqrt(dt) after each sample.
      pre.Integrate(dt, s.omega_b + bg + gauss3(noise.gyro_noise_density / std::sqrt(dt)),
                    s.f_b + ba + gauss3(noise.accel_noise_density / std::sqrt(dt)));
      bg += gauss3(noise.gyro_bias_random_walk * std::sqrt(dt));
      ba += gauss3(noise.accel_bias_random_walk * std::sqrt(dt));
    }
    // Error = true - estimate, with dR_true = dR_est Exp(dphi) (the convention of covariance()).
    Eigen::Matrix<double, 15, 1> e;
    e.segment<3>(kImuDp) = truth.delta_p() - pre.delta_p();
    e.segment<3>(kImuDphi) = QuaternionLog<double>(pre.delta_q().conjugate() * truth.delta_q());
    e.segment<3>(kImuDv) = truth.delta_v() - pre.delta_v();
    e.segment<3>(kImuDbg) = bg - kGyroBias;
    e.segment<3>(kImuDba) = ba - kAccelBias;
    sum_sq += e * e.transpose();
    if (run == 0) reference = pre.covariance();
  }
  const Eigen::Matrix<double, 15, 15> mc = sum_sq / kRuns;  // zero-mean errors

  double worst_ratio = 1.0, worst_corr = 0.0;
  for (int i = 0; i < 15; ++i) {
    const double ratio = mc(i, i) / reference(i, i);
    if (std::abs(ratio - 1.0) > std::abs(worst_ratio - 1.0)) worst_ratio = ratio;
    // 2000 runs: the sample variance has a relative standard error sqrt(2 / 2000) = 3.2%,
    // so 15% is a 4.7-sigma bound per entry.
    EXPECT_NEAR(ratio, 1.0, 0.15) << "diagonal entry " << i;
    for (int j = 0; j < i; ++j) {
      const double scale = std::sqrt(reference(i, i) * reference(j, j));
      const double corr_error = std::abs(mc(i, j) - reference(i, j)) / scale;
      worst_corr = std::max(worst_corr, corr_error);
      // Correlation coefficients have a standard error <= 1/sqrt(2000) = 0.022; 0.1 is
      // 4.5 sigma, and a sign error in a cross term would give up to 2 |rho|.
      EXPECT_LT(corr_error, 0.1) << "entry (" << i << ", " << j << ")";
    }
  }
  std::printf(
      "Monte Carlo (%d runs): worst diagonal ratio MC / predicted %.3f, worst "
      "correlation error %.3f\n",
      kRuns, worst_ratio, worst_corr);
}

TEST(ImuNoiseOptionsTest, FromCalibrationReadsKeysAndKeepsDefaults) {
  Calibration calibration;
  calibration.noise["gyro_noise_density"] = 1.7e-4;
  calibration.noise["accel_bias_random_walk"] = 3e-3;
  calibration.noise["unrelated_key"] = 7.0;
  const ImuNoiseOptions options = ImuNoiseOptions::FromCalibration(calibration, ImuNoiseOptions());
  const ImuNoiseOptions defaults;
  EXPECT_EQ(options.gyro_noise_density, 1.7e-4);  // copied, not converted
  EXPECT_EQ(options.accel_bias_random_walk, 3e-3);
  EXPECT_EQ(options.accel_noise_density, defaults.accel_noise_density);  // absent: default
  EXPECT_EQ(options.gyro_bias_random_walk, defaults.gyro_bias_random_walk);
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
}

TEST(ImuNoiseOptionsTest, IsValidRejectsNonPositiveAndNonFinite) {
  std::string error;
  EXPECT_TRUE(ImuNoiseOptions().IsValid(&error));
  for (int field = 0; field < 4; ++field) {
    for (double bad : {0.0, -1e-3, std::nan(""), static_cast<double>(INFINITY)}) {
      ImuNoiseOptions o;
      double* fields[] = {&o.gyro_noise_density, &o.accel_noise_density, &o.gyro_bias_random_walk,
                          &o.accel_bias_random_walk};
      *fields[field] = bad;
      error.clear();
      EXPECT_FALSE(o.IsValid(&error)) << "field " << field << " = " << bad;
      EXPECT_FALSE(error.empty());
      EXPECT_THROW(ImuPreintegration(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), o),
                   std::invalid_argument);
    }
  }
}

TEST(ImuPreintegrationTest, IntegrateRejectsBadInput) {
  ImuPreintegration pre(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ImuNoiseOptions());
  EXPECT_THROW(pre.Integrate(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(pre.Integrate(1e-3, Eigen::Vector3d::Constant(NAN), Eigen::Vector3d::Zero()),
               std::invalid_argument);
  EXPECT_EQ(pre.num_samples(), 0u);
}

}  // namespace
}  // namespace freedog
