// fused_leg_imu_markers end to end on a short marker walk: the simulator's frames (in
// memory) through freedog-bench's scoring, with the camera calibration started off the
// truth. The figures of the full 54-s walk are in docs/architecture.md; this is the chain
// working, with bounds loose enough for any seed.
#include <cmath>

#include <gtest/gtest.h>

#include "datasets/sim/sim_scenario_options.h"
#include "datasets/sim/simulation.h"
#include "estimation/estimator_registry.h"
#include "estimation/evaluation/benchmark_run.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

TEST(FusedMarkersTest, ShortMarkerWalkBeatsTheLegsAndMovesTheCalibrationTowardsTheTruth) {
  // 22 s: the preset's 9-s wiggle in front of box 0, then 0.5 s standing and 12 s of trot
  // along the first straight and into the first bend (box 0's markers in view most of the
  // way), with the budget lifted (a test, not a timing).
  SimScenarioOptions options = ScenarioPreset("marker_walk");
  options.trot.cycles = 24;
  const RobotModel robot = RobotModel::LittleDog();
  Dataset d = RunSimulation(robot, options, 3).dataset;
  ASSERT_TRUE(d.markers.has_value());
  ASSERT_TRUE(d.truth.calibration && d.truth.calibration->T_b_c && d.truth.calibration->td_s);
  // The camera calibrated (true intrinsics), its mount 2 cm and 2 degrees off, td 30 ms off.
  const Calibration truth = *d.truth.calibration;
  d.calibration.camera = truth.camera;
  StoredTransform start = *truth.T_b_c;
  start.translation += Eigen::Vector3d(0.012, -0.012, 0.01);
  start.rotation =
      (start.rotation * Eigen::Quaterniond(ExpSO3<double>(Eigen::Vector3d(0.02, -0.02, 0.015)))).normalized();
  d.calibration.T_b_c = start;
  d.calibration.td_s = *truth.td_s + 0.03;
  const double start_error_m = (start.translation - truth.T_b_c->translation).norm();

  OptionSettings lifted = {{"window.max_solver_time_s", YAML::Node(1e9), "test"}};
  auto run = [&](const std::string& name) {
    ConfiguredEstimator e = ConfigureEstimator(name, lifted);
    return RunBenchmark(d, "short_marker_walk", robot, name, *e.estimator).record;
  };
  const BenchmarkRecord legs = run("fused_leg_imu");
  const BenchmarkRecord markers = run("fused_leg_imu_markers");
  ASSERT_TRUE(markers.camera.reported);
  // Measured, seeds 3 / 8: final 3.6 / 3.9 mm against the legs' 19.9 / 18.6; td 0.52 / 0.24
  // ms off; T_b_c 1.1 / 2.6 mm (from 19.7) and 1.3 / 1.8 mrad; markers in view 19.6 / 18.9 s.
  // The markers bound the error the legs accumulate: under 1 cm at the end (the issue's
  // bound for the long walk) and below the legs' own.
  EXPECT_LT(markers.final_error_m, 0.01);
  EXPECT_LT(markers.final_error_m, legs.final_error_m);
  // The calibration moves towards the truth: td to a few ms (it is well excited), T_b_c's
  // translation to under a quarter of its starting error (the wiggle sees every direction
  // of it; twice the worst of the two seeds).
  EXPECT_LT(markers.camera.td_error_s, 0.005);
  EXPECT_LT(markers.camera.T_b_c_position_error_m, 0.25 * start_error_m);
  EXPECT_LT(markers.camera.T_b_c_rotation_error_rad,
            0.5 * std::sqrt(0.02 * 0.02 + 0.02 * 0.02 + 0.015 * 0.015));
  EXPECT_GT(markers.camera.seconds_with_markers, 5.0);
  EXPECT_TRUE(std::isfinite(markers.camera.nees));
}

}  // namespace
}  // namespace freedog
