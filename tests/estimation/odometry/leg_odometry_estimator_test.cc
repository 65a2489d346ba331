// The leg-odometry estimators on simulated data (MuJoCo physics, sensor noise, backlash,
// foot rolling and slip), through the same runner as freedog-bench, and their handling of
// faulty input.
#include "estimation/odometry/leg_odometry_estimator.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "datasets/sim/sim_scenario_options.h"
#include "datasets/sim/simulation.h"
#include "estimation/estimator_registry.h"
#include "estimation/evaluation/benchmark_run.h"
#include "tests/estimation/short_runs.h"

namespace freedog {
namespace {

BenchmarkRecord RunOnShortWalk(const std::string& estimator_name) {
  const RobotModel robot = RobotModel::LittleDog();
  std::unique_ptr<Estimator> estimator = MakeEstimator(estimator_name);
  return RunBenchmark(ShortWalk(), "short_walk", robot, estimator_name, *estimator).record;
}

TEST(LegOdometryEstimatorTest, ContactsFromForceAndKinematicsMatchTheTruth) {
  // The target: >= 95 % precision and recall per leg against the simulator's
  // contacts (a crawl unloads a stance foot before lifting it, which costs recall).
  const BenchmarkRecord r = RunOnShortWalk("rolling");
  ASSERT_EQ(r.contact_precision.size(), 4u);
  EXPECT_GE(r.contact_min_precision, 0.95);
  EXPECT_GE(r.contact_min_recall, 0.95);
}

TEST(LegOdometryEstimatorTest, EveryModelTracksTheShortWalk) {
  // Bounds: the 40-step figures (naive ~11 cm, rolling ~4 cm, kinodynamic ~11 cm on seed 0)
  // scaled to 8 steps, with a factor of two for the seed: the models must work, not win.
  const std::map<std::string, double> bound_m = {{"naive", 0.05},
                                                 {"rolling", 0.02},
                                                 {"rolling_mocap", 0.02},
                                                 {"kinodynamic_euler", 0.05},
                                                 {"kinodynamic", 0.05}};
  for (const auto& [name, bound] : bound_m) {
    const BenchmarkRecord r = RunOnShortWalk(name);
    EXPECT_TRUE(std::isfinite(r.final_error_m)) << name;
    EXPECT_LT(r.final_error_m, bound) << name;
    EXPECT_GT(r.displacement_m, 0.1) << name;  // it did walk
  }
}

TEST(LegOdometryEstimatorTest, FaultyJointSamplesAreCountedNotFatal) {
  Dataset faulty = ShortWalk();
  // A NaN sample and a sample stamped before its predecessor (out of order).
  faulty.joints[300].q[4] = std::nan("");
  faulty.joints[500].t_ns = faulty.joints[499].t_ns - 5'000'000;
  const RobotModel robot = RobotModel::LittleDog();
  std::unique_ptr<Estimator> estimator = MakeEstimator("naive");
  const BenchmarkRun run = RunBenchmark(faulty, "faulty", robot, "naive", *estimator);
  EXPECT_GE(run.record.health.rejected, 1u);  // the out-of-order sample
  EXPECT_GE(run.record.health.degraded, 1u);  // the NaN tick held the pose
  EXPECT_FALSE(run.record.health.notes.empty());
  EXPECT_LT(run.record.final_error_m, 0.05);  // and it carried on tracking
}

TEST(EstimatorRegistryTest, KnowsTheThesisModelsAndRefusesUnknownNames) {
  const std::vector<std::string> names = EstimatorNames();
  for (const char* expected : {"naive", "rolling", "rolling_mocap", "kinodynamic_euler", "kinodynamic"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  EXPECT_THROW(MakeEstimator("no_such_estimator"), std::invalid_argument);
}

}  // namespace
}  // namespace freedog
