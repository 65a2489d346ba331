// The estimator process apart from its sockets: a replay's messages give exactly
// freedog-bench's trajectory, and bad input (duplicates, stamps going backwards, garbage, a
// future schema version, NaN, lost messages) is rejected and counted by reason while the
// estimate stays what the clean stream gives.
#include "online/estimator_process.h"
#include "online/wire_eigen.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "datasets/calibration.h"
#include "datasets/dataset_error.h"
#include "datasets/recording.h"
#include "datasets/replay.h"
#include "freedog.pb.h"
#include "tests/online/short_walk.h"

namespace freedog {
namespace {

std::unique_ptr<EstimatorProcess> Process() {
  return std::make_unique<EstimatorProcess>([] { return MakeEstimator("fused_leg_imu", UnlimitedBudget()); },
                                            DatasetEstimatorSetup(ShortWalk(), "short_walk", Robot()));
}

std::vector<wire::State> States(EstimatorProcess* process, const std::vector<std::string>& messages) {
  std::vector<wire::State> states;
  for (const std::string& bytes : messages) {
    for (const std::string& out : process->Handle(bytes.data(), bytes.size(), MonotonicNowNs())) {
      wire::OutputMessage message;
      EXPECT_TRUE(message.ParseFromString(out));
      EXPECT_TRUE(message.has_state());
      states.push_back(message.state());
    }
  }
  return states;
}

TEST(EstimatorProcess, AReplayGivesFreedogBenchsTrajectoryBitForBit) {
  std::unique_ptr<EstimatorProcess> process = Process();
  const std::vector<wire::State> states = States(process.get(), Encoded(ShortWalk()));
  ExpectBenchTrajectory(states);
  EXPECT_TRUE(process->finished());
  EXPECT_EQ(process->lost(), 0u);
  EXPECT_TRUE(process->rejected().empty());
  EXPECT_EQ(process->received().at("imu"), ShortWalk().imu.size());
  EXPECT_EQ(process->received().at("joints"), ShortWalk().joints.size());
  // The state carries the node's velocity (the crawl's ~1.5 cm/s forward) and the feet.
  // The covariance rides on the states where the estimator computed it (every 10th node).
  size_t with_covariance = 0;
  for (const wire::State& s : states) {
    if (s.covariance_size() == 0) continue;
    ASSERT_EQ(s.covariance_size(), 36);
    ++with_covariance;
    EXPECT_GT(s.covariance(0), 0.0);
    // Row-major and symmetric (to the round-off of the marginal's inversion).
    EXPECT_NEAR(s.covariance(1), s.covariance(6), 1e-6 * std::sqrt(s.covariance(0) * s.covariance(7)));
  }
  EXPECT_EQ(with_covariance, process->estimator().pose_covariances()->size());
  EXPECT_GE(with_covariance, 15u);  // 17.5 s at one a second
  const wire::State& last = states.back();
  EXPECT_EQ(last.contact_size(), 4);
  EXPECT_LT(std::abs(last.v_w_b().x()), 0.1);
  wire::OutputMessage health;
  ASSERT_TRUE(health.ParseFromString(process->HealthMessage(MonotonicNowNs())));
  EXPECT_TRUE(health.health().finished());
  EXPECT_EQ(health.health().states(), states.size());
}

TEST(EstimatorProcess, BadInputIsCountedByReasonAndChangesNothing) {
  std::vector<std::string> clean = Encoded(ShortWalk());
  std::vector<std::string> faulty;
  size_t duplicates = 0, backwards = 0, garbage = 0, future = 0, non_finite = 0;
  for (size_t i = 0; i < clean.size(); ++i) {
    if (i == 1000 || i == 2000) continue;  // lost in transport: the sequence numbers jump
    faulty.push_back(clean[i]);
    if (i + 1 == clean.size()) break;  // the end of stream last
    if (i % 97 == 50) {
      faulty.push_back(clean[i]);  // delivered twice
      ++duplicates;
    }
    if (i % 89 == 30 && i >= 10) {
      faulty.push_back(clean[i - 8]);  // an old one again: its stream's stamp goes back
      ++backwards;
    }
    if (i % 211 == 7) {
      faulty.push_back(clean[i].substr(0, clean[i].size() / 2));
      ++garbage;
    }
    if (i % 307 == 11) {
      wire::SensorMessage m;
      m.ParseFromString(clean[i]);
      m.mutable_header()->set_schema_version(9);
      faulty.push_back(m.SerializeAsString());
      ++future;
    }
    if (i % 401 == 13) {
      wire::SensorMessage m;
      m.ParseFromString(clean[i]);
      if (m.has_joints()) {
        m.mutable_joints()->set_q(0, std::nan(""));
        faulty.push_back(m.SerializeAsString());
        ++non_finite;
      }
    }
  }
  std::unique_ptr<EstimatorProcess> process = Process();
  const std::vector<wire::State> states = States(process.get(), faulty);
  const auto& r = process->rejected();
  const auto count = [&](const char* key) { return r.count(key) ? r.at(key) : 0u; };
  // A re-sent message repeats its stream's last stamp (a duplicate) only when it came right
  // after its first delivery; otherwise its stamp is behind (out of order).
  EXPECT_EQ(count("duplicate") + count("out_of_order"), duplicates + backwards);
  EXPECT_GE(count("duplicate"), duplicates);
  EXPECT_EQ(count("malformed"), garbage);
  EXPECT_EQ(count("unknown_version"), future);
  EXPECT_EQ(count("non_finite"), non_finite);
  EXPECT_GT(duplicates * backwards * garbage * future * non_finite, 0u);
  EXPECT_EQ(process->lost(), 2u);
  // The two lost messages are the only difference from the clean run: the estimate ends
  // within a millimetre of it (they are one IMU or joint sample each out of 7000).
  const std::vector<StampedPose>& bench = BenchTrajectory();
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back().t_ns(), bench.back().t_ns);
  EXPECT_LT((ToEigen(states.back().p_w_b()) - bench.back().p).norm(), 1e-3);
}

TEST(EstimatorProcess, AResetStartsAgainFromAKnownPose) {
  // Half the walk, then a reset at the true pose of the 800th joint sample (8 s) and the
  // walk from there: the same states as a process that started there, and an estimate that
  // ends as close to the truth as one started at the beginning does (within 2 cm on this
  // 26-cm walk, where the full run ends 0.2-0.5 cm off).
  const int64_t t_reset = ShortWalk().joints[800].t_ns;
  std::unique_ptr<EstimatorProcess> process = Process();
  const std::vector<std::string> all = Encoded(ShortWalk());
  for (size_t i = 0; i < all.size() / 2; ++i) process->Handle(all[i].data(), all[i].size(), 0);
  process->Reset(t_reset, TruePoseAt(t_reset));
  EXPECT_EQ(process->resets(), 1u);
  // A sample from before the reset is refused with its reason.
  process->Handle(all[10].data(), all[10].size(), 0);
  EXPECT_EQ(process->rejected().at("before_reset"), 1u);
  std::vector<wire::State> states;
  for (const std::string& bytes : Encoded(ShortWalk(), t_reset)) {
    for (const std::string& out : process->Handle(bytes.data(), bytes.size(), 0)) {
      wire::OutputMessage message;
      ASSERT_TRUE(message.ParseFromString(out));
      states.push_back(message.state());
      states.back().clear_input_sent_ns();
      states.back().clear_input_received_ns();
    }
  }
  const std::vector<wire::State> fresh = ProcessStates(Encoded(ShortWalk(), t_reset), t_reset);
  ASSERT_EQ(states.size(), fresh.size());
  ASSERT_FALSE(states.empty());
  EXPECT_GE(states.front().t_ns(), t_reset);
  for (size_t i = 0; i < states.size(); ++i) ExpectSameState(states[i], fresh[i], i);
  const Rigid3d end = TruePoseAt(states.back().t_ns());
  EXPECT_LT((ToEigen(states.back().p_w_b()) - end.t).norm(), 0.02);
}

TEST(EstimatorProcess, ALoadedCalibrationIsCheckedAndTakesEffectAtTheNextReset) {
  // A bad file is refused with its line and field, and nothing changes; a good one becomes
  // the setup of the next reset, not of the running estimate.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("freedog_process_calibration_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  Calibration changed = ShortWalk().calibration;
  changed.noise["gyro_noise_density"] = 3.3e-4;
  WriteCalibrationYaml(changed, (dir / "good.yaml").string());
  std::ofstream(dir / "bad.yaml") << "imu:\n  T_b_i:\n    translation: [0, 0]\n";
  std::unique_ptr<EstimatorProcess> process = Process();
  try {
    process->LoadCalibration((dir / "bad.yaml").string());
    ADD_FAILURE() << "a bad calibration was taken";
  } catch (const DatasetError& e) {
    EXPECT_GT(e.line(), 0) << e.what();
    EXPECT_FALSE(e.field().empty()) << e.what();
  }
  EXPECT_EQ(process->setup().calibration.noise.count("gyro_noise_density") ? 1 : 0,
            ShortWalk().calibration.noise.count("gyro_noise_density"));
  process->LoadCalibration((dir / "good.yaml").string());
  EXPECT_EQ(process->setup().calibration.noise.at("gyro_noise_density"), 3.3e-4);
  const int64_t t = ShortWalk().joints[100].t_ns;
  process->Reset(t, TruePoseAt(t));
  EXPECT_EQ(process->setup().calibration.noise.at("gyro_noise_density"), 3.3e-4);
  wire::OutputMessage health;
  ASSERT_TRUE(health.ParseFromString(process->HealthMessage(MonotonicNowNs())));
  EXPECT_EQ(health.health().calibrations_loaded(), 1u);
  std::filesystem::remove_all(dir);
}

TEST(EstimatorProcess, ARecordingReplaysToTheSameStates) {
  // What the process records (every sample that passed its checks) replayed through a new
  // process gives the first one's states exactly: recording loses nothing, adds nothing, and
  // keeps every number (the dataset writer's shortest round-trip digits).
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("freedog_process_recording_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::unique_ptr<EstimatorProcess> first = Process();
  first->SetRecorder(std::make_unique<RecordingWriter>(dir.string(), ShortWalk(), 3.0));
  const std::vector<wire::State> original = States(first.get(), Encoded(ShortWalk()));
  EXPECT_EQ(first->recorder()->segments_written(), 6u);  // 17.5 s in 3-s segments
  EXPECT_EQ(first->recorder()->segments_failed(), 0u);
  const Dataset recording = ReadRecording(dir.string());
  EXPECT_EQ(recording.joints.size(), ShortWalk().joints.size());
  std::unique_ptr<EstimatorProcess> second = Process();
  const std::vector<wire::State> replayed = States(second.get(), Encoded(recording));
  ASSERT_EQ(replayed.size(), original.size());
  for (size_t i = 0; i < original.size(); ++i) {
    // The states without their transport fields (input send and receive times).
    wire::State a = original[i], b = replayed[i];
    a.clear_input_sent_ns();
    a.clear_input_received_ns();
    b.clear_input_sent_ns();
    b.clear_input_received_ns();
    ExpectSameState(a, b, i);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace freedog
