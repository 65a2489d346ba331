// Short simulated runs shared by the estimator tests (each simulated once per test binary).
#pragma once

#include "datasets/dataset.h"
#include "datasets/sim/sim_scenario_options.h"
#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"

namespace freedog {

// 8 crawl steps (two gait cycles, 11 s, about 16 cm) of walk_straight, seed 3: short enough
// for a unit test, long enough for every foot to swing twice.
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

}  // namespace freedog
