// Update cost of the three leg-odometry models (§4.1-4.3) on the 55 s synthetic 40-step crawl
// (spherical feet rolling without slip, 100 Hz). Each iteration initialises the model and
// replays the whole trial; the counters are
//   real_time_factor  trial seconds processed per CPU second of this thread (target >= 1000)
//   update_time       CPU seconds per 100 Hz tick
// (Google Benchmark rates use CPU time, which a shared machine disturbs less than wall time.)
// Read the medians (--benchmark_repetitions=5).
#include <benchmark/benchmark.h>

#include "estimation/odometry/kinodynamic_odometry.h"
#include "estimation/odometry/naive_odometry.h"
#include "estimation/odometry/rolling_contact_odometry.h"
#include "tests/estimation/odometry/synthetic_crawl.h"

namespace freedog {
namespace {

const RobotModel& Robot() {
  static const RobotModel robot = RobotModel::LittleDog();
  return robot;
}

const testing_util::SyntheticTrial& Trial() {
  static const testing_util::SyntheticTrial trial = [] {
    testing_util::SyntheticCrawlOptions options;
    options.roll_amplitude_rad = 0.03;
    options.pitch_amplitude_rad = 0.03;
    options.yaw_amplitude_rad = 0.03;
    return testing_util::MakeSyntheticCrawl(Robot(), options);
  }();
  return trial;
}

std::vector<LegOdometryInput> Inputs() {
  std::vector<LegOdometryInput> inputs;
  for (const auto& tick : Trial().ticks) {
    LegOdometryInput in;
    in.t_ns = tick.t_ns;
    in.q = tick.q;
    in.stance = tick.stance;
    in.q_w_b = tick.T_w_b.q;
    in.has_orientation = true;
    inputs.push_back(in);
  }
  return inputs;
}

template <typename Model, typename Options>
void RunTrial(benchmark::State& state, const Options& options) {
  const std::vector<LegOdometryInput> inputs = Inputs();
  const auto& first = Trial().ticks.front();
  const double trial_s = 1e-9 * static_cast<double>(inputs.back().t_ns - inputs.front().t_ns);
  Model model(Robot(), options);
  for (auto _ : state) {
    model.Initialize(first.t_ns, first.T_w_b, first.q, first.stance);
    for (size_t k = 1; k < inputs.size(); ++k) benchmark::DoNotOptimize(model.Update(inputs[k]));
    benchmark::DoNotOptimize(model.state().T_w_b.t);
  }
  const double iterations = static_cast<double>(state.iterations());
  state.counters["real_time_factor"] = benchmark::Counter(trial_s * iterations, benchmark::Counter::kIsRate);
  state.counters["update_time"] =
      benchmark::Counter(static_cast<double>(inputs.size() - 1) * iterations,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_NaiveOdometry(benchmark::State& state) { RunTrial<NaiveOdometry>(state, NaiveOdometryOptions()); }

void BM_RollingContactOdometry(benchmark::State& state) {
  RunTrial<RollingContactOdometry>(state, RollingContactOdometryOptions());
}

void BM_KinodynamicOdometryEuler(benchmark::State& state) {
  KinodynamicOdometryOptions options;
  options.integrator = KinodynamicOdometryOptions::Integrator::kEuler;
  RunTrial<KinodynamicOdometry>(state, options);
}

void BM_KinodynamicOdometryMidpoint(benchmark::State& state) {
  KinodynamicOdometryOptions options;
  options.integrator = KinodynamicOdometryOptions::Integrator::kMidpoint;
  RunTrial<KinodynamicOdometry>(state, options);
}

BENCHMARK(BM_NaiveOdometry)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RollingContactOdometry)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KinodynamicOdometryEuler)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KinodynamicOdometryMidpoint)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace freedog

BENCHMARK_MAIN();
