// The run the online tests replay: 12 crawl steps of walk_straight, seed 0 (about 16 s),
// without mocap (the reference is truth/body.csv), and what freedog-bench's fused_leg_imu
// makes of it with the solver's time budget lifted (the budget makes a run depend on the
// machine's speed; lifted, the process must reproduce the benchmark exactly).
#ifndef FREEDOG_TESTS_ONLINE_SHORT_WALK_H_
#define FREEDOG_TESTS_ONLINE_SHORT_WALK_H_

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "datasets/replay.h"
#include "datasets/sim/sim_scenario_options.h"
#include "datasets/sim/simulation.h"
#include "estimation/estimator_registry.h"
#include "estimation/evaluation/benchmark_run.h"
#include "freedog.pb.h"
#include "kinematics/robot_model.h"
#include "online/estimator_process.h"

namespace freedog {

inline const RobotModel& Robot() {
  static const RobotModel robot = RobotModel::LittleDog();
  return robot;
}

inline const Dataset& ShortWalk() {
  static const Dataset dataset = [] {
    SimScenarioOptions options = ScenarioPreset("walk_straight");
    options.gait.steps = 12;
    Dataset d = RunSimulation(Robot(), options, 0).dataset;
    d.mocap.clear();
    return d;
  }();
  return dataset;
}

inline OptionSettings UnlimitedBudget() { return {SettingFromText("window.max_solver_time_s=1e9", "test")}; }

inline const std::vector<StampedPose>& BenchTrajectory() {
  static const std::vector<StampedPose> trajectory = [] {
    std::unique_ptr<Estimator> e = MakeEstimator("fused_leg_imu", UnlimitedBudget());
    return RunBenchmark(ShortWalk(), "short_walk", Robot(), "fused_leg_imu", *e).trajectory;
  }();
  return trajectory;
}

// The true body pose at a joint sample's time (truth/body.csv holds every such stamp).
inline Rigid3d TruePoseAt(int64_t t_ns) {
  for (const BodyStateSample& b : ShortWalk().truth.body) {
    if (b.t_ns == t_ns) return Rigid3d(b.q_w_b, b.p_w_b);
  }
  ADD_FAILURE() << "no truth sample at " << t_ns;
  return Rigid3d();
}

// Every measurement of `d` stamped at or after from_ns, encoded in replay order with
// consecutive sequence numbers, and the end of stream.
inline std::vector<std::string> Encoded(const Dataset& d, int64_t from_ns = INT64_MIN) {
  std::vector<std::string> out;
  DatasetReplay replay(d);
  Measurement m;
  uint64_t sequence = 0;
  while (replay.Next(&m)) {
    if (MeasurementTime(m) >= from_ns) out.push_back(EncodeSensorMessage(m, sequence++, 0));
  }
  out.push_back(EncodeEndOfStream(sequence, 0));
  return out;
}

// The states a process publishes for `messages` (without their transport fields, the
// input's send and receive times), after a reset at (t_ns, truth) when reset_ns is set.
inline std::vector<wire::State> ProcessStates(const std::vector<std::string>& messages,
                                              std::optional<int64_t> reset_ns = std::nullopt) {
  EstimatorProcess process([] { return MakeEstimator("fused_leg_imu", UnlimitedBudget()); },
                           DatasetEstimatorSetup(ShortWalk(), "short_walk", Robot()));
  if (reset_ns) process.Reset(*reset_ns, TruePoseAt(*reset_ns));
  std::vector<wire::State> states;
  for (const std::string& bytes : messages) {
    for (const std::string& out : process.Handle(bytes.data(), bytes.size(), 0)) {
      wire::OutputMessage message;
      EXPECT_TRUE(message.ParseFromString(out));
      states.push_back(message.state());
      states.back().clear_input_sent_ns();
      states.back().clear_input_received_ns();
    }
  }
  return states;
}

// Two runs' states alike: every field to the bit but the covariance, which ceres::Covariance
// computes to round-off that depends on where the window's blocks were allocated (a reset
// process and a fresh one differ there at round-off), compared to 1e-9 relative.
inline void ExpectSameState(const wire::State& a, const wire::State& b, size_t i) {
  wire::State x = a, y = b;
  x.clear_covariance();
  y.clear_covariance();
  ASSERT_EQ(x.SerializeAsString(), y.SerializeAsString()) << "state " << i;
  ASSERT_EQ(a.covariance_size(), b.covariance_size()) << "state " << i;
  for (int k = 0; k < a.covariance_size(); ++k) {
    const double scale = std::sqrt(std::abs(a.covariance(7 * (k / 6)) * a.covariance(7 * (k % 6))));
    ASSERT_NEAR(a.covariance(k), b.covariance(k), 1e-9 * scale) << "state " << i << " entry " << k;
  }
}

// The states a process published against BenchTrajectory(): the same poses bit for bit (the
// same measurements in the same order through the same code).
inline void ExpectBenchTrajectory(const std::vector<wire::State>& states) {
  const std::vector<StampedPose>& bench = BenchTrajectory();
  ASSERT_EQ(states.size(), bench.size());
  for (size_t i = 0; i < bench.size(); ++i) {
    ASSERT_EQ(states[i].t_ns(), bench[i].t_ns) << i;
    ASSERT_EQ(states[i].p_w_b().x(), bench[i].p.x()) << i;
    ASSERT_EQ(states[i].p_w_b().y(), bench[i].p.y()) << i;
    ASSERT_EQ(states[i].p_w_b().z(), bench[i].p.z()) << i;
    ASSERT_EQ(states[i].q_w_b().w(), bench[i].q.w()) << i;
    ASSERT_EQ(states[i].q_w_b().x(), bench[i].q.x()) << i;
    ASSERT_EQ(states[i].q_w_b().y(), bench[i].q.y()) << i;
    ASSERT_EQ(states[i].q_w_b().z(), bench[i].q.z()) << i;
  }
}

}  // namespace freedog

#endif  // FREEDOG_TESTS_ONLINE_SHORT_WALK_H_
