// The fused estimators on simulated data (MuJoCo physics, encoder backlash, IMU noise and
// biases, foot creep), through the same runner as freedog-bench.
#include "estimation/fused_leg_imu_estimator.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "datasets/sim/sim_scenario_options.h"
#include "datasets/sim/simulation.h"
#include "estimation/estimator_registry.h"
#include "estimation/evaluation/benchmark_run.h"
#include "tests/estimation/short_runs.h"

namespace freedog {
namespace {

BenchmarkRecord RunEstimator(const Dataset& dataset, const std::string& name) {
  const RobotModel robot = RobotModel::LittleDog();
  std::unique_ptr<Estimator> estimator = MakeEstimator(name);
  return RunBenchmark(dataset, "short", robot, name, *estimator).record;
}

TEST(FusedLegImuEstimatorTest, BeatsEveryOdometryModelOnTheShortWalk) {
  // 40-step medians over seeds 0-9 with the rolling feet and the §4.2 correction: fused
  // 1.6 cm, rolling 6.4 cm, naive ~29 cm. Over 8 steps the fused error must stay under 1 cm
  // and below each single model's.
  const BenchmarkRecord fused = RunEstimator(ShortWalk(), "fused_leg_imu");
  ASSERT_TRUE(std::isfinite(fused.final_error_m));
  EXPECT_LT(fused.final_error_m, 0.01);
  EXPECT_GT(fused.displacement_m, 0.1);
  for (const char* other : {"naive", "rolling", "kinodynamic"}) {
    const BenchmarkRecord r = RunEstimator(ShortWalk(), other);
    EXPECT_LT(fused.final_error_m, r.final_error_m) << other;
  }
  // Yaw: the onboard attitude and the legs hold it within 0.5 degree over 11 s.
  EXPECT_LT(std::abs(fused.yaw_drift_rad), 0.5 * M_PI / 180.0);
}

TEST(FusedLegImuEstimatorTest, BatchIsNoWorseThanTheWindow) {
  // Full smoothing uses every factor the window saw; 2 mm of slack for the solver's
  // tolerance and the end-point interpolation.
  const BenchmarkRecord window = RunEstimator(ShortWalk(), "fused_leg_imu");
  const BenchmarkRecord batch = RunEstimator(ShortWalk(), "batch_leg_imu");
  EXPECT_LT(batch.final_error_m, window.final_error_m + 0.002);
  EXPECT_LE(batch.ate_rmse_m, window.ate_rmse_m + 0.001);
}

TEST(FusedLegImuEstimatorTest, TracksTheTrotOnTwoFeet) {
  // The trot advances ~0.35 m in 4 s on two feet at a time; naive odometry needs three and
  // holds still or fails. The full 16-cycle trot ends at 2.2 cm median (seeds 0-4, rolling
  // feet with the §4.2 correction), so 2 cm bounds the first half.
  const BenchmarkRecord fused = RunEstimator(ShortTrot(), "fused_leg_imu");
  ASSERT_TRUE(std::isfinite(fused.final_error_m));
  EXPECT_GT(fused.displacement_m, 0.2);
  EXPECT_LT(fused.final_error_m, 0.02);
}

TEST(FusedLegImuEstimatorTest, ImuRateStateFollowsTheTruthBetweenNodes) {
  // Between two solves the IMU propagates the newest node: at every IMU sample the state's
  // stamp is that sample's, and it stays within 1 cm of the truth (the walk's fused error is
  // a few mm; 0.1 s of IMU propagation adds well under 1 mm). On the nominal robot: on the
  // varied robot of seed 3 the fused error itself reaches 12.5 mm.
  FusedLegImuEstimator estimator;
  const Dataset& ds = ShortWalkNominalRobot();
  size_t checked = 0;
  double worst = 0.0;
  size_t truth_index = 0;
  RunThrough(ds, &estimator, [&] {
    if (!estimator.initialized()) return;
    const NodeState s = estimator.ImuRateState();
    while (truth_index + 1 < ds.truth.body.size() && ds.truth.body[truth_index + 1].t_ns <= s.t_ns)
      ++truth_index;
    if (ds.truth.body[truth_index].t_ns != s.t_ns) return;  // truth at 1 kHz has every IMU stamp
    worst = std::max(worst, (s.T_w_b.t - ds.truth.body[truth_index].p_w_b).norm());
    ++checked;
  });
  EXPECT_GT(checked, 1000u);
  EXPECT_LT(worst, 0.01);
}

TEST(FusedLegImuEstimatorTest, TrotSwingsAreNotTakenForEncoderJumps) {
  // The trot's knees step up to 0.08 rad per tick around touchdown and liftoff, above
  // max_joint_step_rad, but smoothly: the two-sided test must not flag them (a false jump
  // would shift that joint's readings for the rest of the run). On the nominal robot: on the
  // varied robot of seed 3 (backlash up to 0.06 rad) one swing is still flagged.
  FusedLegImuEstimator estimator;
  RunThrough(ShortTrotNominalRobot(), &estimator);
  EXPECT_EQ(estimator.fused_health().encoder_jumps, 0u);
  EXPECT_EQ(estimator.fused_health().imu_gaps, 0u);
}

TEST(FusedLegImuEstimatorTest, WindowStaysBoundedAndCovarianceIsConsistent) {
  FusedLegImuEstimator estimator;
  size_t max_nodes = 0, max_footholds = 0;
  RunThrough(ShortWalk(), &estimator, [&] {
    if (estimator.initialized()) {
      max_nodes = std::max(max_nodes, estimator.smoother()->num_window_nodes());
      max_footholds = std::max(max_footholds, estimator.smoother()->num_landmarks());
    }
  });
  // The window holds window_nodes after each solve (+1 while the next node is added), and
  // only the footholds its nodes see: at most 4 feet x (window_nodes) stance phases, in
  // practice a handful.
  EXPECT_LE(max_nodes, static_cast<size_t>(estimator.options().window.window_nodes + 1));
  EXPECT_LE(max_footholds, 12u);
  ASSERT_FALSE(estimator.covariances().empty());
  for (const StampedPoseCovariance& c : estimator.covariances()) {
    const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(c.covariance);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
    // Position sigma stays within 5 cm over 11 s from a 1 mm start prior.
    EXPECT_LT(std::sqrt(c.covariance.topLeftCorner<3, 3>().trace()), 0.05);
  }
  const std::optional<Matrix6d> latest = estimator.LatestPoseCovariance();
  ASSERT_TRUE(latest.has_value());
  EXPECT_TRUE(latest->allFinite());
  EXPECT_EQ(estimator.fused_health().unusable_solves, 0u);
}

// An online process turns the output history off: every per-tick record stays at one entry
// however long the robot walks, and the estimate is the same as with the history (the
// history is output only; the graph does not read it). Both runs stop each solve at its
// iteration limit, not at the wall-clock budget (max_solver_time_s), which on a loaded
// machine cuts the two runs' solves at different iterations.
TEST(FusedLegImuEstimatorTest, WithoutHistoryEveryRecordStaysAtOneEntry) {
  FusedLegImuOptions with_history;
  with_history.window.max_solver_time_s = 10.0;
  FusedLegImuOptions options = with_history;
  options.record_history = false;
  FusedLegImuEstimator online(options);
  size_t max_records = 0;
  RunThrough(ShortWalk(), &online, [&] {
    max_records = std::max({max_records, online.trajectory().size(), online.contact_decisions()->size(),
                            online.solve_times_s().size(), online.covariances().size()});
  });
  EXPECT_EQ(max_records, 1u);
  FusedLegImuEstimator recorded(with_history);
  RunThrough(ShortWalk(), &recorded);
  EXPECT_GT(recorded.trajectory().size(), 1000u);
  ASSERT_EQ(online.trajectory().size(), 1u);
  EXPECT_EQ(online.trajectory().back().t_ns, recorded.trajectory().back().t_ns);
  EXPECT_LT((online.trajectory().back().p - recorded.trajectory().back().p).norm(), 1e-12);
  FusedLegImuOptions invalid;
  invalid.record_history = false;
  invalid.batch = true;
  std::string error;
  EXPECT_FALSE(invalid.IsValid(&error));
  EXPECT_NE(error.find("record_history"), std::string::npos);
}

}  // namespace
}  // namespace freedog
