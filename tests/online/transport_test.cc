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
#include <iostream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "datasets/dataset.h"
#include "datasets/recording.h"
#include "freedog.pb.h"
#include "online/sensor_codec.h"
#include "tests/online/short_walk.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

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

  fs::path root_;
  std::string sensors_, output_, command_;
};

TEST_F(TransportTest, ASubscriberReceivesFreedogBenchsTrajectoryThroughTheProcesses) {
  const std::string walk = (root_ / "walk").string();
  const std::string endpoints = " --sensors " + sensors_ + " --output " + output_ + " --command " + command_;
  ASSERT_EQ(std::system((std::string(FREEDOG_ESTIMATOR_BIN) + " --setup " + walk +
                         " --set window.max_solver_time_s=1e9 --exit-on-end" + endpoints + " > " +
                         (root_ / "estimator.log").string() + " 2>&1 &")
                            .c_str()),
            0);
  zmq::context_t context(1);
  zmq::socket_t subscriber(context, zmq::socket_type::sub);
  subscriber.set(zmq::sockopt::subscribe, "");
  subscriber.set(zmq::sockopt::rcvhwm, 100000);
  subscriber.set(zmq::sockopt::rcvtimeo, 20000);
  subscriber.connect(output_);
  ASSERT_TRUE(WaitForSubscriber(context, std::chrono::seconds(30))) << "the estimator did not come up";
  // 16 s of walk at 4x real time.
  ASSERT_EQ(std::system((std::string(FREEDOG_REPLAY_BIN) + " " + walk + " --rate 4 --to " + sensors_ + " > " +
                         (root_ / "replay.log").string() + " 2>&1 &")
                            .c_str()),
            0);
  std::vector<wire::State> states;
  std::vector<double> latency_ms;
  wire::Health final_health;
  for (;;) {
    zmq::message_t message;
    ASSERT_TRUE(subscriber.recv(message, zmq::recv_flags::none)) << "no message for 20 s";
    const int64_t received = MonotonicNowNs();
    wire::OutputMessage out;
    ASSERT_TRUE(out.ParseFromArray(message.data(), static_cast<int>(message.size())));
    if (out.has_state()) {
      states.push_back(out.state());
      latency_ms.push_back(1e-6 * static_cast<double>(received - out.state().input_sent_ns()));
    } else if (out.has_health() && out.health().finished()) {
      final_health = out.health();
      break;
    }
  }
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
  const std::string walk = (root_ / "walk").string();
  const std::string recording = (root_ / "recording").string();
  const std::string endpoints = " --sensors " + sensors_ + " --output " + output_ + " --command " + command_;
  const std::string pid_file = (root_ / "estimator.pid").string();
  ASSERT_EQ(std::system((std::string(FREEDOG_ESTIMATOR_BIN) + " --setup " + walk + " --record " + recording +
                         " --segment 2" + endpoints + " > " + (root_ / "estimator.log").string() +
                         " 2>&1 & echo $! > " + pid_file)
                            .c_str()),
            0);
  zmq::context_t context(1);
  zmq::socket_t subscriber(context, zmq::socket_type::sub);
  subscriber.set(zmq::sockopt::subscribe, "");
  subscriber.connect(output_);
  ASSERT_TRUE(WaitForSubscriber(context, std::chrono::seconds(30))) << "the estimator did not come up";
  const std::string replay_pid = (root_ / "replay.pid").string();
  ASSERT_EQ(std::system((std::string(FREEDOG_REPLAY_BIN) + " " + walk + " --rate 2 --to " + sensors_ + " > " +
                         (root_ / "replay.log").string() + " 2>&1 & echo $! > " + replay_pid)
                            .c_str()),
            0);
  std::this_thread::sleep_for(std::chrono::seconds(4));
  ASSERT_EQ(std::system(("kill -9 $(cat " + pid_file + ")").c_str()), 0);
  // The robot's stream stops too (else the first replay would go on into the restarted one).
  ASSERT_EQ(std::system(("kill -9 $(cat " + replay_pid + ")").c_str()), 0);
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
  ASSERT_EQ(
      std::system((std::string(FREEDOG_ESTIMATOR_BIN) + " --setup " + walk + " --exit-on-end" + endpoints +
                   " --set window.max_solver_time_s=1e9 > " + (root_ / "restarted.log").string() + " 2>&1 &")
                      .c_str()),
      0);
  zmq::socket_t again(context, zmq::socket_type::sub);
  again.set(zmq::sockopt::subscribe, "");
  again.set(zmq::sockopt::rcvhwm, 100000);
  again.set(zmq::sockopt::rcvtimeo, 20000);
  again.connect(output_);
  ASSERT_TRUE(WaitForSubscriber(context, std::chrono::seconds(30)))
      << "the restarted estimator did not come up";
  {
    zmq::socket_t request(context, zmq::socket_type::req);
    request.set(zmq::sockopt::rcvtimeo, 10000);
    request.connect(command_);
    wire::Command command;
    command.mutable_header()->set_schema_version(kWireSchemaVersion);
    const Rigid3d pose = TruePoseAt(t_resume);
    wire::Command::Reset* reset = command.mutable_reset();
    reset->set_t_ns(t_resume);
    reset->mutable_p_w_b()->set_x(pose.t.x());
    reset->mutable_p_w_b()->set_y(pose.t.y());
    reset->mutable_p_w_b()->set_z(pose.t.z());
    reset->mutable_q_w_b()->set_w(pose.q.w());
    reset->mutable_q_w_b()->set_x(pose.q.x());
    reset->mutable_q_w_b()->set_y(pose.q.y());
    reset->mutable_q_w_b()->set_z(pose.q.z());
    request.send(zmq::buffer(command.SerializeAsString()), zmq::send_flags::none);
    zmq::message_t answer;
    ASSERT_TRUE(request.recv(answer, zmq::recv_flags::none)) << "no reply to the reset";
    wire::Reply reply;
    ASSERT_TRUE(reply.ParseFromArray(answer.data(), static_cast<int>(answer.size())));
    ASSERT_TRUE(reply.ok()) << reply.error();
  }
  ASSERT_EQ(std::system((std::string(FREEDOG_REPLAY_BIN) + " " + walk + " --rate 0 --from " +
                         std::to_string(t_resume) + " --to " + sensors_ + " > " +
                         (root_ / "replay2.log").string() + " 2>&1")
                            .c_str()),
            0);
  std::vector<wire::State> resumed;
  for (;;) {
    zmq::message_t message;
    ASSERT_TRUE(again.recv(message, zmq::recv_flags::none)) << "no message for 20 s";
    wire::OutputMessage out;
    ASSERT_TRUE(out.ParseFromArray(message.data(), static_cast<int>(message.size())));
    if (out.has_state()) {
      resumed.push_back(out.state());
      resumed.back().clear_input_sent_ns();
      resumed.back().clear_input_received_ns();
    } else if (out.has_health() && out.health().finished()) {
      EXPECT_EQ(out.health().resets(), 1u);
      EXPECT_EQ(out.health().lost(), 0u);
      EXPECT_TRUE(out.health().rejected().empty()) << out.health().DebugString();
      break;
    }
  }
  const std::vector<wire::State> expected = ProcessStates(Encoded(ShortWalk(), t_resume), t_resume);
  ASSERT_EQ(resumed.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i)
    ASSERT_EQ(resumed[i].SerializeAsString(), expected[i].SerializeAsString()) << i;
}

}  // namespace
}  // namespace freedog
