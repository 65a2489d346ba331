// Short simulated runs shared by the estimator tests (each simulated once per test binary),
// and the loop that drives an estimator through a dataset.
#ifndef FREEDOG_TESTS_ESTIMATION_SHORT_RUNS_H_
#define FREEDOG_TESTS_ESTIMATION_SHORT_RUNS_H_

#include <functional>

#include "datasets/dataset.h"
#include "datasets/replay.h"
#include "datasets/sim/sim_scenario_options.h"
#include "datasets/sim/simulation.h"
#include "estimation/estimator.h"
#include "kinematics/robot_model.h"

namespace freedog {

// 8 crawl steps (two gait cycles, 11 s, about 16 cm) of walk_straight, seed 3: short enough
// for a unit test, long enough for every foot to swing twice. The robot of seed 3 differs
// from the description the estimators use (datasets/sim/robot_variation.h).
inline const Dataset& ShortWalk() {
  static const Dataset dataset = [] {
    SimScenarioOptions options = ScenarioPreset("walk_straight");
    options.gait.steps = 8;
    return RunSimulation(RobotModel::LittleDog(), options, 3).dataset;
  }();
  return dataset;
}

// 8 trot cycles (4 s), seed 3: two diagonal feet in stance at a time.
inline const Dataset& ShortTrot() {
  static const Dataset dataset = [] {
    SimScenarioOptions options = ScenarioPreset("trot_straight");
    options.trot.cycles = 8;
    return RunSimulation(RobotModel::LittleDog(), options, 3).dataset;
  }();
  return dataset;
}

// The same runs on the nominal robot (physics.variation=0: the robot the estimators assume),
// for the figures the fused estimator only meets there so far.
inline const Dataset& ShortWalkNominalRobot() {
  static const Dataset dataset = [] {
    SimScenarioOptions options = ScenarioPreset("walk_straight");
    options.gait.steps = 8;
    options.variation.scale = 0.0;
    return RunSimulation(RobotModel::LittleDog(), options, 3).dataset;
  }();
  return dataset;
}

inline const Dataset& ShortTrotNominalRobot() {
  static const Dataset dataset = [] {
    SimScenarioOptions options = ScenarioPreset("trot_straight");
    options.trot.cycles = 8;
    options.variation.scale = 0.0;
    return RunSimulation(RobotModel::LittleDog(), options, 3).dataset;
  }();
  return dataset;
}

// Drives `estimator` through `ds` from its true start (truth/body.csv's first pose), calling
// after_each (if any) after every measurement.
inline void RunThrough(const Dataset& ds, Estimator* estimator,
                       const std::function<void()>& after_each = nullptr) {
  static const RobotModel robot = RobotModel::LittleDog();
  EstimatorSetup setup;
  setup.robot = &robot;
  setup.calibration = ds.calibration;
  setup.joint_names = ds.joint_names;
  setup.foot_names = ds.foot_names;
  setup.initial_pose = {ds.truth.body.front().t_ns, ds.truth.body.front().p_w_b, ds.truth.body.front().q_w_b};
  estimator->Initialize(setup);
  DatasetReplay replay(ds);
  Measurement m;
  while (replay.Next(&m)) {
    estimator->Add(m);
    if (after_each) after_each();
  }
  estimator->Finish();
}

}  // namespace freedog

#endif  // FREEDOG_TESTS_ESTIMATION_SHORT_RUNS_H_
