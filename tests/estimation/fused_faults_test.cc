// FusedLegImuEstimator against the sensor faults of datasets/fault_injection.h, on a short
// simulated walk_straight: every fault must be flagged in fused_health(), never fatal, and cost
// little accuracy against the clean run. The measured figures are printed (and recorded as test
// properties) so that they can be quoted.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "datasets/fault_injection.h"
#include "datasets/sim/sim_scenario_options.h"
#include "datasets/sim/simulation.h"
#include "estimation/evaluation/benchmark_run.h"
#include "estimation/fused_leg_imu_estimator.h"

namespace freedog {
namespace {

// 12 crawl steps of walk_straight (about 16 s, 25 cm), seed 0: long enough for a 2 s IMU
// dropout starting at 8 s and an encoder jump at 10 s to fall into the walk, short enough to
// run seven times in a unit test. Mocap is dropped so that the reference is truth/body.csv;
// the fused estimator does not use mocap.
const Dataset& Walk() {
  static const Dataset dataset = [] {
    SimScenarioOptions options = ScenarioPreset("walk_straight");
    options.gait.steps = 12;
    Dataset d = RunSimulation(RobotModel::LittleDog(), options, 0).dataset;
    d.mocap.clear();
    return d;
  }();
  return dataset;
}

// The faults of the brief, one at a time or all together.
FaultInjectionOptions Dropout() {
  FaultInjectionOptions o;
  o.imu_dropout_start_s = 8.0;
  o.imu_dropout_duration_s = 2.0;
  return o;
}
FaultInjectionOptions Duplicates() {
  FaultInjectionOptions o;
  o.duplicate_every_n = 50;
  return o;
}
FaultInjectionOptions Swaps() {
  FaultInjectionOptions o;
  o.swap_every_n = 70;
  return o;
}
int KneeJoint() {
  for (size_t j = 0; j < Walk().joint_names.size(); ++j) {
    if (Walk().joint_names[j] == "fl_k") return static_cast<int>(j);
  }
  ADD_FAILURE() << "no joint fl_k in the dataset";
  return 2;
}
FaultInjectionOptions EncoderJump() {
  FaultInjectionOptions o;
  o.encoder_jump_time_s = 10.0;
  o.encoder_jump_joint = KneeJoint();
  o.encoder_jump_rad = 0.1;
  return o;
}
FaultInjectionOptions NanSamples() {
  FaultInjectionOptions o;
  o.nan_every_n = 200;
  return o;
}
FaultInjectionOptions AllFaults() {
  FaultInjectionOptions o = EncoderJump();
  o.imu_dropout_start_s = 8.0;
  o.imu_dropout_duration_s = 2.0;
  o.duplicate_every_n = 50;
  o.swap_every_n = 70;
  o.nan_every_n = 200;
  return o;
}

struct Outcome {
  FaultInjectionReport injected;
  BenchmarkRecord record;
  FusedLegImuHealth health;
  bool threw = false;
  std::string what;
  bool finite = true;  // every trajectory pose finite
};

// Runs the estimator (default options) on the walk with `faults`, once per name.
const Outcome& RunFaulty(const std::string& name, const FaultInjectionOptions& faults) {
  static std::map<std::string, Outcome> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  Outcome out;
  Dataset dataset = Walk();
  out.injected = InjectFaults(faults, &dataset);
  const RobotModel robot = RobotModel::LittleDog();
  FusedLegImuEstimator estimator;
  try {
    const BenchmarkRun run = RunBenchmark(dataset, name, robot, "fused_leg_imu", estimator);
    out.record = run.record;
    for (const StampedPose& p : run.trajectory) {
      if (!p.p.allFinite() || !p.q.coeffs().allFinite()) out.finite = false;
    }
  } catch (const std::exception& e) {
    out.threw = true;
    out.what = e.what();
  }
  out.health = estimator.fused_health();
  const FusedLegImuHealth& h = out.health;
  std::cout << "[fused_faults] " << name << ": final error " << 100.0 * out.record.final_error_m
            << " cm, max " << 100.0 * out.record.max_error_m << " cm, ATE " << 100.0 * out.record.ate_rmse_m
            << " cm over " << out.record.distance_m << " m in " << out.record.duration_s
            << " s; injected: " << out.injected.Describe() << "; health: imu_duplicates " << h.imu_duplicates
            << ", imu_out_of_order " << h.imu_out_of_order << ", imu_non_finite " << h.imu_non_finite
            << ", imu_gaps " << h.imu_gaps << ", joint_rejected " << h.joint_rejected << ", encoder_jumps "
            << h.encoder_jumps << ", slips_released " << h.slips_released << ", solves " << h.solves
            << ", solver_time_limit_hits " << h.solver_time_limit_hits << ", unusable_solves "
            << h.unusable_solves << "; wall " << out.record.wall_s << " s" << std::endl;
  ::testing::Test::RecordProperty(name + "_final_error_m", std::to_string(out.record.final_error_m));
  return cache.emplace(name, out).first->second;
}

const Outcome& Clean() { return RunFaulty("clean", FaultInjectionOptions()); }

// Common checks: no throw, finite trajectory, final error within the bound of the clean run.
// Bound: clean + 2 cm. Measured (seed 0, 12 steps, 0.39 m in 17.5 s): clean 0.25 cm;
// dropout +0.17 cm, duplicates, swaps and NaNs < 0.1 cm, encoder jumps (subtracted once
// detected) nothing, all faults together +0.16 cm. Without the jump correction a 0.3 rad
// jump cost +1.4 cm: a persistent offset corrupts every later foothold of that leg, which a fresh
// foothold cannot absorb. 2 cm is about twice the worst case (5 % of the distance walked);
// a fault that really corrupted the window (a NaN reaching the solver, the dropout
// integrating garbage) costs far more.
constexpr double kExtraErrorBoundM = 0.02;

void ExpectTracks(const Outcome& faulty) {
  ASSERT_FALSE(Clean().threw) << Clean().what;
  EXPECT_FALSE(faulty.threw) << faulty.what;
  EXPECT_TRUE(faulty.finite);
  EXPECT_TRUE(std::isfinite(faulty.record.final_error_m));
  EXPECT_LT(faulty.record.final_error_m, Clean().record.final_error_m + kExtraErrorBoundM)
      << "clean " << Clean().record.final_error_m << " m";
  EXPECT_GT(faulty.record.displacement_m, 0.15);  // it did walk
}

TEST(FusedFaultsTest, CleanRunTracksAndFlagsNothing) {
  const Outcome& clean = Clean();
  ASSERT_FALSE(clean.threw) << clean.what;
  EXPECT_TRUE(clean.finite);
  EXPECT_LT(clean.record.final_error_m, 0.05);
  EXPECT_EQ(clean.health.imu_duplicates, 0u);
  EXPECT_EQ(clean.health.imu_out_of_order, 0u);
  EXPECT_EQ(clean.health.imu_non_finite, 0u);
  EXPECT_EQ(clean.health.imu_gaps, 0u);
  EXPECT_EQ(clean.health.joint_rejected, 0u);
  EXPECT_EQ(clean.health.encoder_jumps, 0u);
}

TEST(FusedFaultsTest, ImuDropoutIsBridgedAndFlaggedAsAGap) {
  const Outcome& o = RunFaulty("imu_dropout", Dropout());
  EXPECT_GT(o.injected.imu_removed, 0u);
  EXPECT_GT(o.health.imu_gaps, 0u);
  ExpectTracks(o);
}

TEST(FusedFaultsTest, DuplicateMessagesAreFlagged) {
  const Outcome& o = RunFaulty("duplicates", Duplicates());
  EXPECT_GT(o.injected.duplicated, 0u);
  EXPECT_GT(o.health.imu_duplicates, 0u);
  EXPECT_GT(o.health.joint_rejected, 0u);  // the repeated joint stamps
  ExpectTracks(o);
}

TEST(FusedFaultsTest, OutOfOrderMessagesAreFlagged) {
  const Outcome& o = RunFaulty("swaps", Swaps());
  EXPECT_GT(o.injected.swapped, 0u);
  EXPECT_GT(o.health.imu_out_of_order, 0u);
  EXPECT_GT(o.health.joint_rejected, 0u);  // the joint sample behind its swapped successor
  ExpectTracks(o);
}

// The largest per-tick change of any joint in the clean walk [rad]: what an encoder-jump
// threshold must stay above.
double MaxCleanJointStep() {
  double max_step = 0.0;
  for (size_t i = 1; i < Walk().joints.size(); ++i) {
    max_step = std::max(max_step, (Walk().joints[i].q - Walk().joints[i - 1].q).cwiseAbs().maxCoeff());
  }
  return max_step;
}

TEST(FusedFaultsTest, EncoderJumpIsFlaggedAndAbsorbed) {
  const Outcome& o = RunFaulty("encoder_jump", EncoderJump());
  EXPECT_TRUE(o.injected.encoder_jump);
  // Needs FusedLegImuOptions::max_joint_step_rad (0.07 rad, checked on stance legs) below the
  // 0.1 rad jump; the clean walk's largest per-tick step is printed for choosing it.
  std::cout << "[fused_faults] clean walk: largest per-tick joint step " << MaxCleanJointStep()
            << " rad; max_joint_step_rad " << FusedLegImuOptions().max_joint_step_rad << " rad" << std::endl;
  EXPECT_GT(o.health.encoder_jumps, 0u)
      << "a 0.1 rad jump is below max_joint_step_rad = " << FusedLegImuOptions().max_joint_step_rad;
  ExpectTracks(o);
  // The jump is subtracted once detected: the run ends within 1 mm of the clean one.
  EXPECT_LT(o.record.final_error_m, Clean().record.final_error_m + 0.001);
}

TEST(FusedFaultsTest, EncoderJumpAboveTheThresholdIsFlaggedAndAbsorbed) {
  FaultInjectionOptions faults = EncoderJump();
  faults.encoder_jump_rad = 0.3;  // a larger jump: flagged and subtracted alike
  const Outcome& o = RunFaulty("encoder_jump_0.3rad", faults);
  EXPECT_GT(o.health.encoder_jumps, 0u);
  ExpectTracks(o);
  EXPECT_LT(o.record.final_error_m, Clean().record.final_error_m + 0.001);
}

TEST(FusedFaultsTest, NanImuSamplesAreFlagged) {
  const Outcome& o = RunFaulty("nan_imu", NanSamples());
  EXPECT_GT(o.injected.nan_samples, 0u);
  EXPECT_GT(o.health.imu_non_finite, 0u);
  ExpectTracks(o);
}

TEST(FusedFaultsTest, AllFaultsTogetherAreFlaggedAndTracked) {
  const Outcome& o = RunFaulty("all_faults", AllFaults());
  EXPECT_GT(o.health.imu_gaps, 0u);
  EXPECT_GT(o.health.imu_duplicates, 0u);
  EXPECT_GT(o.health.imu_out_of_order, 0u);
  EXPECT_GT(o.health.imu_non_finite, 0u);
  EXPECT_GT(o.health.joint_rejected, 0u);
  EXPECT_GT(o.health.encoder_jumps, 0u);
  ExpectTracks(o);
}

}  // namespace
}  // namespace freedog
