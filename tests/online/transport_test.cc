// freedog-estimator and freedog-replay as processes, through ZeroMQ over ipc://: what a
// subscriber receives is freedog-bench's trajectory bit for bit, nothing is lost, and the
// input-to-output latency is measured (replay's send to the subscriber's receive, both on
// the host's monotonic clock). The figures are printed; the latency targets of the online
// process are measured on the full walk at 1x by hand (docs/architecture.md), not here.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "datasets/dataset.h"
#include "datasets/recording.h"
#include "datasets/replay.h"
#include "datasets/sim/sim_scenario_options.h"
#include "datasets/sim/simulation.h"
#include "freedog.pb.h"
#include "online/sensor_codec.h"
#include "online/wire_eigen.h"
#include "tests/online/short_walk.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

// Reads VmRSS of a process [kB] (0 when it is gone).
long ResidentKb(const std::string& pid) {
  std::ifstream status("/proc/" + pid + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return 0;
}

std::string ReadFirstLine(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  return line;
}

class TransportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("freedog_transport_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    WriteDataset(ShortWalk(), (root_ / "walk").string());
    const std::string base = "ipc://" + (root_ / "").string();
    sensors_ = base + "sensors";
    output_ = base + "output";
    command_ = base + "command";
  }
  void TearDown() override { fs::remove_all(root_); }

  // Asks for the status until the estimator answers with at least one output subscriber.
  bool WaitForSubscriber(zmq::context_t& context, std::chrono::seconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      zmq::socket_t request(context, zmq::socket_type::req);
      request.set(zmq::sockopt::linger, 0);
      request.set(zmq::sockopt::rcvtimeo, 500);
      request.connect(command_);
      wire::Command command;
      command.mutable_header()->set_schema_version(kWireSchemaVersion);
      command.mutable_status();
      request.send(zmq::buffer(command.SerializeAsString()), zmq::send_flags::none);
      zmq::message_t answer;
      if (request.recv(answer, zmq::recv_flags::none)) {
        wire::Reply reply;
        if (reply.ParseFromArray(answer.data(), static_cast<int>(answer.size())) && reply.ok() &&
            reply.state_subscribers() >= 1)
          return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  // Starts freedog-estimator on the walk in the background with `args`; returns its pid.
  std::string StartEstimator(const std::string& args, const std::string& log = "estimator",
                             const std::string& dataset = "") {
    const fs::path pid_file = root_ / (log + ".pid");
    const std::string command =
        std::string(FREEDOG_ESTIMATOR_BIN) + " --setup " + (dataset.empty() ? Walk() : dataset) +
        " --live-view-port 0 " + args + " --sensors " + sensors_ + " --output " + output_ + " --command " +
        command_ + " > " + (root_ / (log + ".log")).string() + " 2>&1 & echo $! > " + pid_file.string();
    EXPECT_EQ(std::system(command.c_str()), 0);
    return ReadFirstLine(pid_file);
  }
  // Runs freedog-replay on the walk with `args` to the estimator's sensor socket: waits for
  // it and returns "0" on success, or in the background returns its pid.
  std::string Replay(const std::string& args, bool background, const std::string& log = "replay",
                     const std::string& dataset = "") {
    const fs::path pid_file = root_ / (log + ".pid");
    const std::string command = std::string(FREEDOG_REPLAY_BIN) + " " + (dataset.empty() ? Walk() : dataset) +
                                " " + args + " --to " + sensors_ + " > " + (root_ / (log + ".log")).string() +
                                " 2>&1" + (background ? " & echo $! > " + pid_file.string() : std::string());
    const int status = std::system(command.c_str());
    if (!background) return std::to_string(status);
    EXPECT_EQ(status, 0);
    return ReadFirstLine(pid_file);
  }
  // A subscriber of the estimator's output, connected and counted by the estimator.
  zmq::socket_t Subscribe(zmq::context_t& context) {
    zmq::socket_t subscriber(context, zmq::socket_type::sub);
    subscriber.set(zmq::sockopt::subscribe, "");
    subscriber.set(zmq::sockopt::rcvhwm, 100000);
    subscriber.set(zmq::sockopt::rcvtimeo, 20000);
    subscriber.connect(output_);
    EXPECT_TRUE(WaitForSubscriber(context, std::chrono::seconds(30))) << "the estimator did not come up";
    return subscriber;
  }
  // Receives the output until a health message says finished, handing each state and its
  // receive time [ns, monotonic] to on_state; returns that health (a test failure after 20 s
  // without a message, or a message that does not parse).
  wire::Health ReceiveUntilFinished(zmq::socket_t& subscriber,
                                    const std::function<void(const wire::State&, int64_t)>& on_state) {
    for (;;) {
      zmq::message_t message;
      if (!subscriber.recv(message, zmq::recv_flags::none)) {
        ADD_FAILURE() << "no message for 20 s";
        return wire::Health();
      }
      const int64_t received = MonotonicNowNs();
      wire::OutputMessage out;
      if (!out.ParseFromArray(message.data(), static_cast<int>(message.size()))) {
        ADD_FAILURE() << "not an OutputMessage";
        return wire::Health();
      }
      if (out.has_state()) on_state(out.state(), received);
      if (out.has_health() && out.health().finished()) return out.health();
    }
  }
  std::string Walk() const { return (root_ / "walk").string(); }

  fs::path root_;
  std::string sensors_, output_, command_;
};

TEST_F(TransportTest, ASubscriberReceivesFreedogBenchsTrajectoryThroughTheProcesses) {
  StartEstimator("--set window.max_solver_time_s=1e9 --exit-on-end");
  zmq::context_t context(1);
  zmq::socket_t subscriber = Subscribe(context);
  Replay("--rate 4", true);  // 16 s of walk at 4x real time
  std::vector<wire::State> states;
  std::vector<double> latency_ms;
  const wire::Health final_health =
      ReceiveUntilFinished(subscriber, [&](const wire::State& s, int64_t received) {
        states.push_back(s);
        latency_ms.push_back(1e-6 * static_cast<double>(received - s.input_sent_ns()));
      });
  ExpectBenchTrajectory(states);
  EXPECT_EQ(final_health.lost(), 0u);
  EXPECT_TRUE(final_health.rejected().empty());
  EXPECT_EQ(final_health.states(), BenchTrajectory().size());
  std::sort(latency_ms.begin(), latency_ms.end());
  std::cout << "input-to-output latency at 4x: median " << latency_ms[latency_ms.size() / 2] << " ms, p99 "
            << latency_ms[latency_ms.size() * 99 / 100] << " ms, max " << latency_ms.back() << " ms over "
            << latency_ms.size() << " states\n";
  // Generous: a loaded CI machine, and the solve runs inside the path every tenth tick; the
  // target (2 ms median at 1x) is measured by hand.
  EXPECT_LT(latency_ms[latency_ms.size() / 2], 50.0);
}

TEST_F(TransportTest, AKillLeavesAValidRecordingAndARestartResumesFromAReset) {
  // The estimator records in 2-s segments while the walk plays at 2x; kill -9 after 4 s of
  // wall time (about 8 s of walk): every segment closed before the kill reads back and
  // validates, and holds exactly the walk's first samples, in order. Then a new process,
  // reset where the recording ends, takes the rest of the walk.
  const std::string recording = (root_ / "recording").string();
  const std::string estimator = StartEstimator("--record " + recording + " --segment 2");
  zmq::context_t context(1);
  zmq::socket_t subscriber = Subscribe(context);
  const std::string replay = Replay("--rate 2", true);
  std::this_thread::sleep_for(std::chrono::seconds(4));
  ASSERT_EQ(std::system(("kill -9 " + estimator).c_str()), 0);
  // The robot's stream stops too (else the first replay would go on into the restarted one).
  ASSERT_EQ(std::system(("kill -9 " + replay).c_str()), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const Dataset recorded = ReadRecording(recording);  // throws (fails the test) if invalid
  const Dataset& walk_data = ShortWalk();
  std::cout << "recorded before kill -9: " << RecordingSegments(recording).size() << " segments, "
            << recorded.joints.size() << " of " << walk_data.joints.size() << " joint samples\n";
  // At least two 2-s segments closed in 8 s of walk; the open one (and the rest) lost.
  EXPECT_GE(recorded.joints.size(), 400u);
  EXPECT_LT(recorded.joints.size(), walk_data.joints.size());
  for (size_t i = 0; i < recorded.joints.size(); ++i) {
    ASSERT_EQ(recorded.joints[i].t_ns, walk_data.joints[i].t_ns) << i;
    ASSERT_EQ(recorded.joints[i].q, walk_data.joints[i].q) << i;
  }
  for (size_t i = 0; i < recorded.imu.size(); ++i)
    ASSERT_EQ(recorded.imu[i].gyro, walk_data.imu[i].gyro) << i;

  // Restart, reset at the true pose of the first joint sample the recording lacks, and play
  // the walk from there: the states of a process that started there, bit for bit.
  subscriber.close();
  const int64_t t_resume = walk_data.joints[recorded.joints.size()].t_ns;
  StartEstimator("--exit-on-end --set window.max_solver_time_s=1e9", "restarted");
  zmq::socket_t again = Subscribe(context);
  {
    zmq::socket_t request(context, zmq::socket_type::req);
    request.set(zmq::sockopt::rcvtimeo, 10000);
    request.connect(command_);
    wire::Command command;
    command.mutable_header()->set_schema_version(kWireSchemaVersion);
    const Rigid3d pose = TruePoseAt(t_resume);
    wire::Command::Reset* reset = command.mutable_reset();
    reset->set_t_ns(t_resume);
    FromEigen(pose.t, reset->mutable_p_w_b());
    FromEigen(pose.q, reset->mutable_q_w_b());
    request.send(zmq::buffer(command.SerializeAsString()), zmq::send_flags::none);
    zmq::message_t answer;
    ASSERT_TRUE(request.recv(answer, zmq::recv_flags::none)) << "no reply to the reset";
    wire::Reply reply;
    ASSERT_TRUE(reply.ParseFromArray(answer.data(), static_cast<int>(answer.size())));
    ASSERT_TRUE(reply.ok()) << reply.error();
  }
  ASSERT_EQ(Replay("--rate 10 --from " + std::to_string(t_resume), false, "replay2"), "0");
  std::vector<wire::State> resumed;
  const wire::Health health = ReceiveUntilFinished(again, [&](const wire::State& s, int64_t) {
    resumed.push_back(s);
    resumed.back().clear_input_sent_ns();
    resumed.back().clear_input_received_ns();
  });
  EXPECT_EQ(health.resets(), 1u);
  EXPECT_EQ(health.lost(), 0u);
  EXPECT_TRUE(health.rejected().empty()) << health.DebugString();
  const std::vector<wire::State> expected = ProcessStates(Encoded(ShortWalk(), t_resume), t_resume);
  ASSERT_EQ(resumed.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) ExpectSameState(resumed[i], expected[i], i);
}

TEST_F(TransportTest, EveryBadInputThroughTheSocketIsCountedAndTheProcessStaysUp) {
  // The walk's first 3 s sent by the test through its own socket, with every kind of bad
  // message mixed in at known places, four sequence numbers skipped (lost), and then 2 s of
  // joints and feet without the IMU (a stream that stops). The process must stay up, answer,
  // count each reason exactly, and flag the IMU gap.
  const std::string pid = StartEstimator("");
  zmq::context_t context(1);
  zmq::socket_t sender(context, zmq::socket_type::xpub);
  sender.set(zmq::sockopt::sndhwm, 100000);
  sender.set(zmq::sockopt::rcvtimeo, 20000);
  sender.connect(sensors_);
  zmq::message_t subscription;
  ASSERT_TRUE(sender.recv(subscription, zmq::recv_flags::none)) << "the estimator did not subscribe";
  const auto send = [&](const std::string& bytes) { sender.send(zmq::buffer(bytes), zmq::send_flags::none); };

  std::map<std::string, uint64_t> expected;
  uint64_t sequence = 0, accepted = 0;
  DatasetReplay replay(ShortWalk());
  Measurement m;
  std::string previous;
  int k = 0;
  const int64_t t_dropout = ShortWalk().joints.front().t_ns + 3000000000LL;
  const int64_t t_back = t_dropout + 2000000000LL;
  while (replay.Next(&m) && MeasurementTime(m) < t_back) {
    if (std::holds_alternative<const CameraFrame*>(m)) continue;
    const bool imu = std::holds_alternative<const ImuSample*>(m);
    if (imu && MeasurementTime(m) >= t_dropout) continue;           // the IMU stops
    if (k == 500 || k == 501 || k == 900 || k == 1100) ++sequence;  // lost in transport
    const std::string bytes = EncodeSensorMessage(m, sequence++, MonotonicNowNs());
    send(bytes);
    ++accepted;
    ++k;
    if (k % 150 == 7) {  // truncated
      send(bytes.substr(0, bytes.size() / 3));
      ++expected["malformed"];
    }
    if (k % 170 == 11) {  // garbage
      send(std::string("\x0a\xff\xff\xff\xff\x0f garbage", 14));
      ++expected["malformed"];
    }
    if (k % 190 == 13) {  // a future schema
      wire::SensorMessage future;
      future.ParseFromString(bytes);
      future.mutable_header()->set_schema_version(7);
      future.mutable_header()->set_sequence(sequence - 1);
      send(future.SerializeAsString());
      ++expected["unknown_version"];
    }
    if (k % 210 == 17) {  // nothing in it
      wire::SensorMessage empty;
      empty.mutable_header()->set_schema_version(kWireSchemaVersion);
      empty.mutable_header()->set_sequence(sequence - 1);
      send(empty.SerializeAsString());
      ++expected["no_payload"];
    }
    if (k % 230 == 19 && std::holds_alternative<const JointSample*>(m)) {  // NaN, and a short vector
      JointSample bad = *std::get<const JointSample*>(m);
      bad.q[2] = std::numeric_limits<double>::infinity();
      send(EncodeSensorMessage(&bad, sequence - 1, 0));
      ++expected["non_finite"];
      bad.q = bad.q.head(5).eval();
      send(EncodeSensorMessage(&bad, sequence - 1, 0));
      ++expected["wrong_size"];
    }
    if (k % 250 == 23) {  // the same message twice: a duplicate stamp
      send(bytes);
      ++expected["duplicate"];
    }
    if (k % 270 == 29 && !previous.empty()) {  // time going backwards: an older one again
      send(previous);
      ++expected["out_of_order"];
    }
    if (k % 40 == 0) previous = bytes;
  }
  ASSERT_GT(k, 1100);  // every skip above happened
  // Ask until everything sent was taken off the socket.
  wire::Health health;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  zmq::socket_t request(context, zmq::socket_type::req);
  request.set(zmq::sockopt::rcvtimeo, 5000);
  request.connect(command_);
  for (;;) {
    wire::Command command;
    command.mutable_header()->set_schema_version(kWireSchemaVersion);
    command.mutable_status();
    request.send(zmq::buffer(command.SerializeAsString()), zmq::send_flags::none);
    zmq::message_t answer;
    ASSERT_TRUE(request.recv(answer, zmq::recv_flags::none)) << "the process stopped answering";
    wire::Reply reply;
    ASSERT_TRUE(reply.ParseFromArray(answer.data(), static_cast<int>(answer.size())));
    health = reply.health();
    uint64_t received = 0;
    for (const auto& [stream, n] : health.received()) received += n;
    if (received >= accepted || std::chrono::steady_clock::now() > until) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  uint64_t received = 0;
  for (const auto& [stream, n] : health.received()) received += n;
  EXPECT_EQ(received, accepted);
  for (const auto& [reason, n] : expected) {
    EXPECT_EQ(health.rejected().count(reason) ? health.rejected().at(reason) : 0u, n) << reason;
  }
  EXPECT_EQ(health.lost(), 4u);
  EXPECT_GE(health.estimator_events().at("imu_gaps"), 1u);
  EXPECT_GT(health.states(), 400u);
  // Stops on SIGTERM, cleanly.
  ASSERT_EQ(std::system(("kill -TERM " + pid).c_str()), 0);
  for (int i = 0; i < 50 && ResidentKb(pid) > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(ResidentKb(pid), 0) << "still running after SIGTERM";
}

TEST_F(TransportTest, AFloodIsCutAtTheQueueAndTheStateKeepsFlowing) {
  // The first 8 s of the walk sent as fast as the replay goes (~100x what the estimator
  // sustains) into a 500-message queue, then the rest at 4x: ZeroMQ drops what does not fit
  // (counted as lost), the process's memory stays bounded, and once the flood is over every
  // state comes, with the latency of normal running.
  const std::string pid = StartEstimator("--queue 500 --exit-on-end");
  zmq::context_t context(1);
  zmq::socket_t subscriber = Subscribe(context);
  const long rss_before = ResidentKb(pid);
  const int64_t t_split = ShortWalk().joints.front().t_ns + 8000000000LL;
  ASSERT_EQ(Replay("--rate 0 --hwm 500 --no-end --until " + std::to_string(t_split), false, "flood"), "0");
  const long rss_flood = ResidentKb(pid);
  // The same sender's stream goes on (its sequence numbers continue), so what the flood cost
  // at its end shows as a jump too.
  size_t flood_messages = 0;
  {
    DatasetReplay replay(ShortWalk());
    Measurement m;
    while (replay.Next(&m)) flood_messages += MeasurementTime(m) < t_split ? 1 : 0;
  }
  Replay("--rate 4 --from " + std::to_string(t_split) + " --first-sequence " + std::to_string(flood_messages),
         true);
  std::vector<double> latency_after_ms;
  size_t states_after = 0;
  const wire::Health final_health =
      ReceiveUntilFinished(subscriber, [&](const wire::State& s, int64_t received) {
        if (s.t_ns() < t_split) return;
        ++states_after;
        if (s.t_ns() >= t_split + 2000000000LL)
          latency_after_ms.push_back(1e-6 * static_cast<double>(received - s.input_sent_ns()));
      });
  size_t joints_after = 0;
  for (const JointSample& j : ShortWalk().joints) joints_after += j.t_ns >= t_split ? 1 : 0;
  std::sort(latency_after_ms.begin(), latency_after_ms.end());
  ASSERT_FALSE(latency_after_ms.empty());
  std::cout << "flood: " << final_health.lost() << " messages lost of the first 8 s, resident " << rss_before
            << " kB before, " << rss_flood << " kB after the flood; after it " << states_after
            << " states of " << joints_after << " joint ticks, latency median "
            << latency_after_ms[latency_after_ms.size() / 2] << " ms\n";
  EXPECT_GT(final_health.lost(), 1000u);         // most of 3400 messages sent within milliseconds
  EXPECT_LT(rss_flood, rss_before + 50 * 1024);  // the queue is 500 messages of ~200 bytes
  EXPECT_EQ(states_after, joints_after);
  EXPECT_LT(latency_after_ms[latency_after_ms.size() / 2], 20.0);
}

TEST_F(TransportTest, CameraImagesOverTheWireGiveFreedogBenchsMarkerEstimate) {
  // The camera path: a 22-s marker walk (the preset's wiggle, then 12 s of trot past box 0)
  // replayed at 4x with every frame's PNG on the wire, in arrival order; the process runs
  // fused_leg_imu_markers and must publish freedog-bench's trajectory of the same dataset.
  // Not to the bit here: the same measurements, images and order go in, but the window's
  // blocks sit at other addresses in another process, and orderings keyed by them change the
  // order of floating-point sums (two freedog-bench runs agree to the bit; the process and
  // the bench first differ by 1e-13 m at 1.1 s, at most 9e-11 m over the run). 1 nm bounds it.
  SimScenarioOptions options = ScenarioPreset("marker_walk");
  options.trot.cycles = 24;
  const std::string dir = (root_ / "markers").string();
  WriteDataset(RunSimulation(Robot(), options, 3).dataset, dir);
  const Dataset d = ReadDataset(dir);
  std::unique_ptr<Estimator> e = MakeEstimator("fused_leg_imu_markers", UnlimitedBudget());
  const std::vector<StampedPose> bench =
      RunBenchmark(d, "markers", Robot(), "fused_leg_imu_markers", *e).trajectory;

  StartEstimator("--estimator fused_leg_imu_markers --set window.max_solver_time_s=1e9 --exit-on-end",
                 "estimator", dir);
  zmq::context_t context(1);
  zmq::socket_t subscriber = Subscribe(context);
  Replay("--rate 4", true, "replay", dir);
  std::vector<wire::State> states;
  const wire::Health final_health =
      ReceiveUntilFinished(subscriber, [&](const wire::State& s, int64_t) { states.push_back(s); });
  EXPECT_EQ(final_health.lost(), 0u);
  EXPECT_EQ(final_health.received().at("camera"), d.frames.size());
  ASSERT_EQ(states.size(), bench.size());
  double worst_m = 0.0, worst_rad = 0.0;
  for (size_t i = 0; i < bench.size(); ++i) {
    ASSERT_EQ(states[i].t_ns(), bench[i].t_ns) << i;
    const Eigen::Vector3d p = ToEigen(states[i].p_w_b());
    const Eigen::Quaterniond q = ToEigen(states[i].q_w_b());
    worst_m = std::max(worst_m, (p - bench[i].p).norm());
    worst_rad = std::max(worst_rad, q.angularDistance(bench[i].q));
  }
  std::cout << "camera path: " << states.size() << " states, " << final_health.received().at("camera")
            << " images; largest difference from freedog-bench " << worst_m << " m, " << worst_rad
            << " rad\n";
  EXPECT_LT(worst_m, 1e-9);
  EXPECT_LT(worst_rad, 1e-9);
}

}  // namespace
}  // namespace freedog
