// The extrinsic calibration of estimation/calibration/extrinsic_calibration.h: the mocap
// interpolation, the thesis' RANSAC averaging (§5.2.2) on synthetic estimates with outliers,
// and a short simulated wiggle_extrinsic run on which the baseline and our AX = XB recover
// the true T_b_c.
#include "estimation/calibration/extrinsic_calibration.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "kinematics/rotation.h"
#include "tests/estimation/calibration/short_wiggle.h"

namespace freedog {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Eigen::Vector3d Gaussian3(std::mt19937_64& rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  return Eigen::Vector3d(n(rng), n(rng), n(rng));
}

Rigid3d Perturb(std::mt19937_64& rng, const Rigid3d& T, double rotation_sigma, double translation_sigma) {
  return Rigid3d(QuaternionExp<double>(Gaussian3(rng, rotation_sigma)) * T.q,
                 T.t + Gaussian3(rng, translation_sigma));
}

const Rigid3d kTruth(Eigen::Quaterniond(0.3408, -0.6099, 0.6167, -0.3628).normalized(),
                     Eigen::Vector3d(-0.0647, 0.0025, 0.1642));

TEST(InterpolateMocapPose, LerpsAndSlerpsBetweenBracketingSamples) {
  std::vector<MocapSample> samples(2);
  samples[0].t_ns = 1000;
  samples[0].p = Eigen::Vector3d(0.0, 0.0, 0.0);
  samples[1].t_ns = 3000;
  samples[1].p = Eigen::Vector3d(2.0, 0.0, 0.0);
  samples[1].q = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  Rigid3d T;
  ASSERT_TRUE(InterpolateMocapPose(samples, 1500, 5000, &T));
  EXPECT_NEAR(T.t.x(), 0.5, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(T.q).angle(), 0.05, 1e-12);
  ASSERT_TRUE(InterpolateMocapPose(samples, 3000, 5000, &T));
  EXPECT_NEAR(T.t.x(), 2.0, 1e-12);
  EXPECT_FALSE(InterpolateMocapPose(samples, 999, 5000, &T));   // before the first sample
  EXPECT_FALSE(InterpolateMocapPose(samples, 3001, 5000, &T));  // after the last
  EXPECT_FALSE(InterpolateMocapPose(samples, 2000, 1000, &T));  // a gap longer than allowed
}

// 30 estimates with 2 mm / 0.2° noise per axis and 15 outliers 3–10 cm and 5–20° off (a third
// of the frames, below the 60 % RANSAC tolerates at a 40 % inlier minimum). The mean of 30
// has 2/√30 = 0.37 mm per axis (0.63 mm in norm, typically) and 0.037° per axis: 1.5 mm and
// 0.15° are about 2.5σ of the norm, and no outlier may be an inlier.
TEST(RansacAverageTransforms, RecoversTheMeanDespiteOutliers) {
  std::mt19937_64 rng(5);
  std::vector<Rigid3d> estimates;
  for (int i = 0; i < 30; ++i) estimates.push_back(Perturb(rng, kTruth, 0.2 * kDeg, 0.002));
  std::uniform_real_distribution<double> distance(0.03, 0.10), angle(5 * kDeg, 20 * kDeg);
  for (int i = 0; i < 15; ++i) {
    const Eigen::Vector3d direction = Gaussian3(rng, 1.0).normalized();
    const Eigen::Vector3d axis = Gaussian3(rng, 1.0).normalized();
    estimates.push_back(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(angle(rng), axis)) * kTruth.q,
                                kTruth.t + distance(rng) * direction));
  }
  std::shuffle(estimates.begin(), estimates.end(), rng);
  const ExtrinsicRansacResult r = RansacAverageTransforms(estimates);
  double dt = 0.0, dr = 0.0;
  TransformError(r.T_b_c, kTruth, &dt, &dr);
  EXPECT_LT(dt, 0.0015);
  EXPECT_LT(dr, 0.15 * kDeg);
  EXPECT_GE(r.inliers.size(), 28u);
  EXPECT_LE(r.inliers.size(), 30u);
  for (int i : r.inliers) {
    double di = 0.0, ri = 0.0;
    TransformError(estimates[i], kTruth, &di, &ri);
    EXPECT_LT(ri, 3 * kDeg) << "outlier " << i << " taken as an inlier";
  }
  EXPECT_GT(r.translation_rms_m, 0.001);  // the inliers' own scatter, ~2 mm·√3
  EXPECT_LT(r.translation_rms_m, 0.006);
  // Deterministic per seed.
  const ExtrinsicRansacResult again = RansacAverageTransforms(estimates);
  EXPECT_EQ(again.T_b_c.t, r.T_b_c.t);
}

// The rotation mean is a proper rotation mean, not a component average: estimates spread
// ±30° about one axis average back to the centre exactly.
TEST(RansacAverageTransforms, RotationMeanOfSymmetricSpreadIsTheCentre) {
  std::vector<Rigid3d> estimates;
  for (double a : {-30.0, -10.0, 0.0, 10.0, 30.0}) {
    estimates.push_back(Rigid3d(
        kTruth.q * Eigen::Quaterniond(Eigen::AngleAxisd(a * kDeg, Eigen::Vector3d::UnitY())), kTruth.t));
  }
  const ExtrinsicRansacResult r = RansacAverageTransforms(estimates);
  double dt = 0.0, dr = 0.0;
  TransformError(r.T_b_c, kTruth, &dt, &dr);
  EXPECT_LT(dr, 1e-9);
  EXPECT_EQ(r.inliers.size(), 5u);
  EXPECT_EQ(r.hypotheses, 10);  // all C(5, 3) triples
}

TEST(RansacAverageTransforms, RefusesTooFewFramesAndNoConsensus) {
  EXPECT_THROW(RansacAverageTransforms({kTruth, kTruth}), ExtrinsicCalibrationError);
  std::vector<Rigid3d> scattered;
  for (int i = 0; i < 10; ++i)
    scattered.push_back(Rigid3d(kTruth.q, kTruth.t + Eigen::Vector3d(0.05 * i, 0, 0)));
  try {
    RansacAverageTransforms(scattered);
    FAIL() << "expected no consensus";
  } catch (const ExtrinsicCalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("no consensus"), std::string::npos) << e.what();
  }
}

// The short wiggle (short_wiggle.h; with the sim's default nominal intrinsics, 2 % focal
// error, both methods are off by 13–21 mm and 2.4°, with a 20 ms td error our AX = XB by 2.2°).
// Measured on seed 0: baseline 0.12 mm / 0.018°, ours AX = XB 2.5 mm / 0.21° (its 1σ 7.1 mm
// / 0.18°: the ±0.1 rad wiggle of 4 s barely determines a hand-eye rotation-translation
// coupling). Tolerances: baseline 1 mm / 0.1°, ours 7 mm / 0.6° (≈ 1σ in translation, 3σ in
// rotation), loose enough for other renderer/OpenCV builds, tight enough to catch a frame
// convention error (the mount is 5 mm / 2° from the described one, a wrong td or board
// frame gives cm and degrees).
TEST(ExtrinsicCalibration, ShortSimulatedWiggleRecoversTheMount) {
  const SimResult& sim = ShortWiggle();
  const Dataset& dataset = sim.dataset;
  ASSERT_TRUE(dataset.truth.calibration && dataset.truth.calibration->T_b_c);
  const Rigid3d truth(dataset.truth.calibration->T_b_c->rotation,
                      dataset.truth.calibration->T_b_c->translation);

  ExtrinsicFrameStats stats;
  const std::vector<ExtrinsicFrame> frames = CollectExtrinsicFrames(dataset, ExtrinsicFrameOptions(), &stats);
  EXPECT_EQ(stats.frames, static_cast<int>(dataset.frames.size()));
  EXPECT_GE(stats.usable, 60);
  std::vector<Rigid3d> per_frame, T_w_b, T_c_board;
  for (const ExtrinsicFrame& f : frames) {
    EXPECT_LT(f.reprojection_rms_px, 0.5);
    per_frame.push_back(f.T_b_c());
    T_w_b.push_back(f.T_w_b);
    T_c_board.push_back(f.T_c_board);
  }
  double dt = 0.0, dr = 0.0;
  const ExtrinsicRansacResult baseline = RansacAverageTransforms(per_frame);
  TransformError(baseline.T_b_c, truth, &dt, &dr);
  EXPECT_LT(dt, 0.001) << "baseline";
  EXPECT_LT(dr, 0.1 * kDeg) << "baseline";
  EXPECT_GE(baseline.inliers.size(), 0.9 * per_frame.size());

  const HandEyeResult ours = CalibrateHandEyeAXXB(T_w_b, T_c_board);
  TransformError(ours.X, truth, &dt, &dr);
  EXPECT_LT(dt, 0.007) << "ours AX=XB";
  EXPECT_LT(dr, 0.6 * kDeg) << "ours AX=XB";
  EXPECT_TRUE(ours.covariance_ok);

  // OpenCV's methods run on the same pairs; Park (= Horaud here) is within a few mm.
  const std::vector<ExtrinsicMethodResult> opencv = OpenCvHandEyeT_b_c(T_w_b, T_c_board);
  ASSERT_EQ(opencv.size(), 7u);
  ASSERT_TRUE(opencv[1].ok) << opencv[1].error;
  TransformError(opencv[1].T_b_c, truth, &dt, &dr);
  EXPECT_LT(dt, 0.007) << opencv[1].method;
}

}  // namespace
}  // namespace freedog
