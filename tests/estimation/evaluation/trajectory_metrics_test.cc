// Trajectory metrics against examples computed by hand. Tolerances are round-off level
// (1e-12) unless stated: every expected figure here is exact arithmetic.
#include "estimation/evaluation/trajectory_metrics.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "kinematics/rotation.h"

namespace freedog {
namespace {

constexpr double kTol = 1e-12;

StampedPose Pose(double t_s, double x, double y, double z, double yaw = 0.0) {
  StampedPose p;
  p.t_ns = static_cast<int64_t>(std::llround(t_s * 1e9));
  p.p = Eigen::Vector3d(x, y, z);
  p.q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return p;
}

// Straight line along x at `speed` m/s, sampled at `rate` Hz for `duration` s.
std::vector<StampedPose> Line(double speed, double rate, double duration) {
  std::vector<StampedPose> poses;
  const int n = static_cast<int>(std::lround(duration * rate));
  for (int i = 0; i <= n; ++i) poses.push_back(Pose(i / rate, speed * i / rate, 0, 0));
  return poses;
}

TEST(AssociatePosesTest, InterpolatesTheReferenceAndDropsWhatItCannotCover) {
  const std::vector<StampedPose> reference = {Pose(0, 0, 0, 0), Pose(1, 1, 0, 0, 0.2), Pose(2, 2, 0, 0),
                                              Pose(5, 5, 0, 0)};
  const std::vector<StampedPose> estimate = {Pose(-0.5, 0, 0, 0), Pose(0.5, 7, 0, 0), Pose(1, 1, 0, 0),
                                             Pose(3, 3, 0, 0), Pose(6, 6, 0, 0)};
  AssociationOptions options;
  options.max_reference_gap_s = 1.5;  // bridges the 1 s spacing, not the 3 s gap at 2..5 s
  const std::vector<PosePair> pairs = AssociatePoses(estimate, reference, options);
  // -0.5 s precedes the reference, 3 s lies in the 3 s gap, 6 s is past its end.
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].t_ns, 500000000);
  EXPECT_NEAR(pairs[0].reference.t.x(), 0.5, kTol);  // halfway between 0 and 1 m
  // Slerp halfway between yaw 0 and 0.2 rad.
  EXPECT_NEAR(2.0 * std::atan2(pairs[0].reference.q.z(), pairs[0].reference.q.w()), 0.1, kTol);
  EXPECT_NEAR(pairs[0].estimate.t.x(), 7.0, kTol);
  EXPECT_EQ(pairs[1].t_ns, 1000000000);
  EXPECT_NEAR(pairs[1].reference.t.x(), 1.0, kTol);
}

TEST(AssociatePosesTest, RejectsUnsortedInputAndBadOptions) {
  const std::vector<StampedPose> sorted = {Pose(0, 0, 0, 0), Pose(1, 1, 0, 0)};
  const std::vector<StampedPose> unsorted = {Pose(1, 0, 0, 0), Pose(0, 1, 0, 0)};
  EXPECT_THROW(AssociatePoses(unsorted, sorted), std::invalid_argument);
  EXPECT_THROW(AssociatePoses(sorted, unsorted), std::invalid_argument);
  AssociationOptions bad;
  bad.max_reference_gap_s = 0.0;
  EXPECT_THROW(AssociatePoses(sorted, sorted, bad), std::invalid_argument);
}

TEST(ErrorStatisticsTest, MatchesHandComputation) {
  // errors 3, 4: mean 3.5, rmse sqrt((9 + 16) / 2), population std 0.5, median 3.5.
  const ErrorStatistics s = ComputeStatistics({4.0, 3.0});
  EXPECT_EQ(s.count, 2u);
  EXPECT_NEAR(s.mean, 3.5, kTol);
  EXPECT_NEAR(s.rmse, std::sqrt(12.5), kTol);
  EXPECT_NEAR(s.std, 0.5, kTol);
  EXPECT_NEAR(s.median, 3.5, kTol);
  EXPECT_EQ(s.min, 3.0);
  EXPECT_EQ(s.max, 4.0);
  EXPECT_NEAR(ComputeStatistics({1.0, 5.0, 2.0}).median, 2.0, kTol);
}

TEST(AbsoluteErrorTest, ConstantOffsetUnalignedAndAligned) {
  const std::vector<StampedPose> reference = Line(0.1, 10, 8);
  std::vector<StampedPose> estimate = reference;
  for (auto& p : estimate) p.p += Eigen::Vector3d(0.03, -0.04, 0.0);  // 5 cm off everywhere
  const std::vector<PosePair> pairs = AssociatePoses(estimate, reference);
  ASSERT_EQ(pairs.size(), reference.size());

  const AbsoluteError none = ComputeAbsoluteError(pairs, Alignment::kNone);
  EXPECT_NEAR(none.translation.rmse, 0.05, kTol);
  EXPECT_NEAR(none.translation.max, 0.05, kTol);
  EXPECT_NEAR(none.rotation.max, 0.0, kTol);
  // Rigid alignment (and first-pose alignment) remove a constant offset entirely.
  EXPECT_NEAR(ComputeAbsoluteError(pairs, Alignment::kSE3).translation.rmse, 0.0, 1e-10);
  EXPECT_NEAR(ComputeAbsoluteError(pairs, Alignment::kFirstPose).translation.max, 0.0, kTol);
}

TEST(AbsoluteErrorTest, Se3AlignmentRecoversAKnownRigidTransform) {
  // A curved reference (so the alignment is well posed) seen from a rotated, shifted world.
  std::vector<StampedPose> reference;
  for (int i = 0; i <= 50; ++i) {
    const double s = 0.1 * i;
    reference.push_back(Pose(s, std::cos(s), std::sin(s), 0.1 * s, s));
  }
  const Rigid3d T_est_ref(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
                          Eigen::Vector3d(0.5, -1.0, 2.0));
  std::vector<StampedPose> estimate;
  for (const StampedPose& r : reference) {
    const Rigid3d moved = T_est_ref * Rigid3d(r.q, r.p);
    estimate.push_back({r.t_ns, moved.t, moved.q});
  }
  const AbsoluteError ate = ComputeAbsoluteError(AssociatePoses(estimate, reference), Alignment::kSE3);
  EXPECT_NEAR(ate.translation.rmse, 0.0, 1e-9);
  EXPECT_NEAR(ate.rotation.max, 0.0, 1e-9);
  const Rigid3d T_ref_est = T_est_ref.Inverse();
  EXPECT_NEAR((ate.T_ref_est.t - T_ref_est.t).norm(), 0.0, 1e-9);
  EXPECT_NEAR(ate.T_ref_est.q.angularDistance(T_ref_est.q), 0.0, 1e-9);
}

TEST(RelativeErrorTest, ScaleErrorGivesTenPercentPerDistanceAndPerTime) {
  // The estimate moves 1.1 m for every true metre: 0.1 m error per metre travelled.
  const std::vector<StampedPose> reference = Line(0.1, 10, 20);
  const std::vector<StampedPose> estimate = Line(0.11, 10, 20);
  const std::vector<PosePair> pairs = AssociatePoses(estimate, reference);

  const RelativeError per_distance = ComputeRelativeError(pairs, RelativeDelta::kDistance, 0.5);
  ASSERT_GT(per_distance.translation.count, 0u);
  EXPECT_NEAR(per_distance.translation_pct, 10.0, 1e-8);
  EXPECT_NEAR(per_distance.translation.mean, 0.05, 1e-9);  // 10 % of 0.5 m

  const RelativeError per_time = ComputeRelativeError(pairs, RelativeDelta::kTime, 1.0);
  // 1 s at 0.1 m/s true vs 0.11 m/s estimated: 0.01 m per pair; poses at 0 .. 19 s have a
  // partner 1 s later: 191 pairs.
  EXPECT_EQ(per_time.translation.count, 191u);
  EXPECT_NEAR(per_time.translation.max, 0.01, 1e-9);
  EXPECT_NEAR(per_time.translation.min, 0.01, 1e-9);
  EXPECT_THROW(ComputeRelativeError(pairs, RelativeDelta::kTime, 0.0), std::invalid_argument);
}

TEST(DriftTest, ThesisStyleFinalErrorAndPercentOfDistance) {
  // 0.8 m straight in 55 s (the §4.4 trial) with the estimate ending 6 cm short and yawed
  // by 0.05 rad: 6 / 80 = 7.5 % drift.
  std::vector<StampedPose> reference = Line(0.8 / 55.0, 10, 55);
  std::vector<StampedPose> estimate = reference;
  for (size_t i = 0; i < estimate.size(); ++i) {
    const double s = static_cast<double>(i) / (estimate.size() - 1);
    estimate[i].p.x() -= 0.06 * s;
    estimate[i].q = Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * s, Eigen::Vector3d::UnitZ()));
  }
  const DriftSummary d = ComputeDrift(AssociatePoses(estimate, reference));
  EXPECT_NEAR(d.distance_m, 0.8, 1e-9);
  EXPECT_NEAR(d.displacement_m, 0.8, 1e-9);
  EXPECT_NEAR(d.drift_pct_of_displacement, 7.5, 1e-7);
  EXPECT_NEAR(d.duration_s, 55.0, 1e-9);
  EXPECT_NEAR(d.final_error_m, 0.06, 1e-9);
  EXPECT_NEAR(d.max_error_m, 0.06, 1e-9);
  EXPECT_NEAR(d.drift_pct, 7.5, 1e-7);
  EXPECT_NEAR(d.final_yaw_error_rad, 0.05, 1e-9);
  EXPECT_THROW(ComputeDrift({}), std::invalid_argument);
}

TEST(PathLengthTest, NoiseDoesNotInflateTheDistance) {
  // 0.8 m straight in 55 s sampled at 120 Hz with 0.3 mm mocap noise: summing every step
  // would report metres; 1 cm chords report the true length within 1 % (the lateral noise
  // still lengthens each chord a little).
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.0003);
  std::vector<Eigen::Vector3d> points;
  const int n = 55 * 120;
  double naive_sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    points.emplace_back(0.8 * i / n + noise(rng), noise(rng), noise(rng));
    if (i) naive_sum += (points[i] - points[i - 1]).norm();
  }
  EXPECT_GT(naive_sum, 3.0);  // the inflation this guards against
  EXPECT_NEAR(PathLength(points), 0.8, 0.008);
  const std::vector<double> along = DistanceAlongPath(points);
  for (size_t i = 1; i < along.size(); ++i) ASSERT_GE(along[i], along[i - 1]);
  // A noise-free quarter circle of radius 0.5 m: 1 cm chords lose < 0.01 %.
  std::vector<Eigen::Vector3d> arc;
  for (int i = 0; i <= 10000; ++i) {
    const double a = 0.5 * M_PI * i / 10000;
    arc.emplace_back(0.5 * std::cos(a), 0.5 * std::sin(a), 0.0);
  }
  EXPECT_NEAR(PathLength(arc), 0.25 * M_PI, 1e-4 * 0.25 * M_PI);
}

}  // namespace
}  // namespace freedog
