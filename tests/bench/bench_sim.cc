// Simulator throughput: the walk_straight scenario (40 crawl steps, 56 s, no camera) from
// MJCF generation to a complete in-memory dataset. Reports the real-time factor (simulated
// seconds per wall-clock second; target >= 20x on one core) and the process's peak RSS.
#include <sys/resource.h>

#include <benchmark/benchmark.h>

#include "datasets/sim/mujoco_robot.h"
#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

double PeakRssMegabytes() {
  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // ru_maxrss is in kilobytes on Linux
}

void BM_WalkStraight(benchmark::State& state) {
  const RobotModel robot = RobotModel::LittleDog();
  SimScenarioOptions options = ScenarioPreset("walk_straight");
  options.camera = "none";
  double sim_s = 0.0, wall_s = 0.0;
  for (auto _ : state) {
    const SimResult result = RunSimulation(robot, options, 0);
    benchmark::DoNotOptimize(result.dataset.joints.data());
    sim_s += result.summary.sim_time_s;
    wall_s += result.summary.wall_time_s;
    state.counters["distance_m"] = result.summary.distance_m;
  }
  state.counters["real_time_factor"] = wall_s > 0.0 ? sim_s / wall_s : 0.0;
  state.counters["peak_rss_MB"] = PeakRssMegabytes();
}
BENCHMARK(BM_WalkStraight)->Unit(benchmark::kSecond)->Iterations(3);

// Physics alone (no controller, sensors or dataset): one 1 ms step of the standing robot,
// four feet in contact. The gap to BM_WalkStraight's per-step cost is the price of the rest.
void BM_PhysicsStep(benchmark::State& state) {
  const RobotModel robot = RobotModel::LittleDog();
  MujocoRobot sim(robot);
  sim.SetState(Eigen::Vector3d(0, 0, RobotModel::kNominalFootDepth + robot.leg(0).foot_radius),
               Eigen::Quaterniond::Identity(), robot.NominalStanceJoints());
  for (auto _ : state) sim.Step();
  state.counters["real_time_factor"] = benchmark::Counter(
      sim.timestep_s() * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PhysicsStep)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace freedog

BENCHMARK_MAIN();
