// freedog-estimator: the online estimator process. It subscribes to sensor messages
// (online/proto/freedog.proto: SensorMessage) on one socket, publishes the fused state and a
// health message at 1 Hz (OutputMessage) on another, and answers commands (Command / Reply:
// status) on a third; ZeroMQ over tcp:// or ipc://, Protocol Buffers on the wire
// (docs/architecture.md, "The online process").
//
//   freedog-estimator --setup DIR [--estimator fused_leg_imu] [--set key=value ...]
//       [--sensors ENDPOINT] [--output ENDPOINT] [--command ENDPOINT] [--exit-on-end]
//
// --setup DIR takes the setup of a recorded run (its calibration.yaml, the robot's joint and
// foot order, the known start from its reference), which is what freedog-replay then plays.
// All three sockets are bound here; senders and subscribers connect.
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <zmq.hpp>

#include "datasets/dataset.h"
#include "datasets/options_io.h"
#include "datasets/robot_order.h"
#include "estimation/estimator_registry.h"
#include "estimation/evaluation/benchmark_run.h"
#include "estimation/fused_leg_imu_estimator.h"
#include "freedog.pb.h"
#include "kinematics/robot_model.h"
#include "online/estimator_process.h"
#include "online/live_view.h"
#include "online/sensor_codec.h"
#include "online/wire_eigen.h"

using namespace freedog;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "freedog-estimator: the online estimator process (ZeroMQ + Protocol Buffers, schema "
      "online/proto/freedog.proto)"};
  std::string setup_dir, estimator_name = "fused_leg_imu";
  std::vector<std::string> settings;
  std::string sensors = "ipc:///tmp/freedog-sensors", output = "ipc:///tmp/freedog-output",
              command = "ipc:///tmp/freedog-command";
  bool exit_on_end = false;
  std::string record_dir;
  int live_view_port = 8765;
  double segment_s = 5.0;
  double health_period_s = 1.0;
  int queue = 2000;
  app.add_option("--setup", setup_dir,
                 "recorded run whose setup to take (calibration, joint order, known start)")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--estimator", estimator_name, "estimator (freedog-bench --help lists them)")
      ->capture_default_str();
  app.add_option("--set", settings,
                 "key=value (repeatable): an option of the estimator (freedog-bench --list-options)");
  app.add_option("--sensors", sensors, "endpoint the sensor messages arrive on (bound)")
      ->capture_default_str();
  app.add_option("--output", output, "endpoint the state and health are published on (bound)")
      ->capture_default_str();
  app.add_option("--command", command, "endpoint of the command socket (bound, request/reply)")
      ->capture_default_str();
  app.add_option("--queue", queue,
                 "sensor messages queued at most (beyond: the newest dropped, counted as lost); "
                 "2000 is 5 s of LittleDog's streams")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  app.add_option("--health-period", health_period_s, "seconds between health messages")
      ->capture_default_str();
  app.add_option("--live-view-port", live_view_port,
                 "TCP port of the Foxglove live view on 127.0.0.1 (0: any free port, -1: no live view); "
                 "open ws://127.0.0.1:PORT in Foxglove")
      ->capture_default_str()
      ->check(CLI::Range(-1, 65535));
  app.add_option("--record", record_dir,
                 "record every accepted sample into this folder, in segments (datasets/recording.h)");
  app.add_option("--segment", segment_s, "seconds of robot time per recorded segment")->capture_default_str();
  app.add_flag("--exit-on-end", exit_on_end, "exit after a sender's end of stream (replays, tests)");
  CLI11_PARSE(app, argc, argv);

  try {
    const RobotModel robot = RobotModel::LittleDog();
    Dataset recorded = ReadDataset(setup_dir);
    MapToRobotOrder(robot, &recorded);
    OptionSettings options;
    for (const std::string& text : settings) options.push_back(SettingFromText(text, "--set " + text));
    const EstimatorSetup setup = DatasetEstimatorSetup(recorded, setup_dir, robot);
    EstimatorProcess process([&] { return MakeEstimator(estimator_name, options); }, setup);
    if (!record_dir.empty()) {
      Dataset header = recorded;
      header.info.scenario = "recording";
      header.info.notes = "recorded by freedog-estimator (setup " + setup_dir + ")";
      process.SetRecorder(std::make_unique<RecordingWriter>(record_dir, header, segment_s));
    }

    std::unique_ptr<LiveView> live_view;
    struct PendingView {
      wire::State state;
      std::optional<JointSample> joints;
      std::optional<Eigen::Matrix<double, 6, 6>> covariance;
    };
    std::vector<PendingView> pending_view;
    if (live_view_port >= 0) {
      live_view = std::make_unique<LiveView>(static_cast<uint16_t>(live_view_port), robot);
      // The live view's work waits until the states of a message are published: it never
      // delays them. Its covariance is the one the estimator computed for that state.
      process.SetStateObserver(
          [&pending_view](const wire::State& state, const JointSample* joints, Estimator* e) {
            PendingView v{state, std::nullopt, std::nullopt};
            if (joints) v.joints = *joints;
            if (const std::vector<StampedPoseCovariance>* c = e->pose_covariances();
                c && !c->empty() && c->back().t_ns == state.t_ns())
              v.covariance = c->back().covariance;
            pending_view.push_back(std::move(v));
          });
    }

    zmq::context_t context(1);
    zmq::socket_t sensor_socket(context, zmq::socket_type::sub);
    zmq::socket_t output_socket(context, zmq::socket_type::xpub);
    zmq::socket_t command_socket(context, zmq::socket_type::rep);
    // The bounded queue: sensor messages wait here (and in the sender's pipe, bounded alike)
    // while a solve runs. Beyond it ZeroMQ drops what comes next (tail drop); the drops show
    // as jumps in the senders' sequence numbers (health: lost). The state output never waits:
    // it is sent without blocking, and a subscriber too slow for it loses states, not the
    // estimator its time.
    sensor_socket.set(zmq::sockopt::rcvhwm, queue);
    // The kernel's socket buffer in proportion (LittleDog's messages are 100-200 bytes), so
    // that the bound is the queue's and not a few thousand more messages in the kernel.
    sensor_socket.set(zmq::sockopt::rcvbuf, std::max(4096, std::min(queue, 1 << 20) * 256));
    sensor_socket.set(zmq::sockopt::subscribe, "");
    // Every subscription and unsubscription reaches us: the status reply counts subscribers.
    output_socket.set(zmq::sockopt::xpub_verboser, 1);
    output_socket.set(zmq::sockopt::sndhwm, 100000);
    sensor_socket.bind(sensors);
    output_socket.bind(output);
    command_socket.bind(command);
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    const std::string view = live_view ? "ws://127.0.0.1:" + std::to_string(live_view->port()) : "off";
    std::fprintf(stderr, "freedog-estimator: %s ready; sensors %s, output %s, command %s, live view %s\n",
                 estimator_name.c_str(), sensors.c_str(), output.c_str(), command.c_str(), view.c_str());

    int subscribers = 0;
    bool final_health_sent = false;
    int64_t next_health_ns = MonotonicNowNs() + static_cast<int64_t>(health_period_s * 1e9);
    const auto publish = [&](const std::string& bytes) {
      output_socket.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
    };
    while (!g_stop) {
      zmq::pollitem_t items[] = {{sensor_socket.handle(), 0, ZMQ_POLLIN, 0},
                                 {command_socket.handle(), 0, ZMQ_POLLIN, 0},
                                 {output_socket.handle(), 0, ZMQ_POLLIN, 0}};
      try {
        zmq::poll(items, 3, std::chrono::milliseconds(50));
      } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) continue;  // a signal: the loop's condition decides
        throw;
      }
      if (items[0].revents & ZMQ_POLLIN) {
        zmq::message_t message;
        // Drain what is queued before the next poll.
        while (sensor_socket.recv(message, zmq::recv_flags::dontwait)) {
          const int64_t received = MonotonicNowNs();
          for (const std::string& out : process.Handle(message.data(), message.size(), received))
            publish(out);
          for (const PendingView& v : pending_view)
            live_view->Publish(v.state, v.joints ? &*v.joints : nullptr, v.covariance);
          pending_view.clear();
          if (process.finished()) break;
        }
      }
      if (items[1].revents & ZMQ_POLLIN) {
        zmq::message_t request;
        if (command_socket.recv(request, zmq::recv_flags::none)) {
          wire::Command cmd;
          wire::Reply reply;
          reply.mutable_header()->set_schema_version(kWireSchemaVersion);
          reply.mutable_header()->set_t_sent_ns(MonotonicNowNs());
          if (!cmd.ParseFromArray(request.data(), static_cast<int>(request.size()))) {
            reply.set_ok(false);
            reply.set_error("not a Command");
          } else if (cmd.header().schema_version() != kWireSchemaVersion) {
            reply.set_ok(false);
            reply.set_error("unknown schema version " + std::to_string(cmd.header().schema_version()));
          } else if (cmd.has_reset()) {
            const wire::Command::Reset& r = cmd.reset();
            const Eigen::Quaterniond q = ToEigen(r.q_w_b());
            const Eigen::Vector3d p = ToEigen(r.p_w_b());
            if (!p.allFinite() || !q.coeffs().allFinite() || !(q.norm() > 0.5 && q.norm() < 2.0)) {
              reply.set_ok(false);
              reply.set_error("reset: the pose must be finite with a unit quaternion");
            } else {
              try {
                process.Reset(r.t_ns(), Rigid3d(q.normalized(), p));
                final_health_sent = false;
                reply.set_ok(true);
                std::fprintf(stderr, "freedog-estimator: reset at %.3f s\n",
                             1e-9 * static_cast<double>(r.t_ns()));
              } catch (const std::exception& e) {
                reply.set_ok(false);
                reply.set_error(std::string("reset: ") + e.what());
              }
            }
          } else if (cmd.has_load_calibration()) {
            try {
              process.LoadCalibration(cmd.load_calibration().path());
              reply.set_ok(true);
              std::fprintf(stderr, "freedog-estimator: calibration %s loaded for the next reset\n",
                           cmd.load_calibration().path().c_str());
            } catch (const std::exception& e) {
              reply.set_ok(false);
              reply.set_error(std::string("load_calibration: ") + e.what());
            }
          } else if (cmd.has_status()) {
            reply.set_ok(true);
            wire::OutputMessage health;
            health.ParseFromString(process.HealthMessage(MonotonicNowNs(), false));
            *reply.mutable_health() = health.health();
          } else {
            reply.set_ok(false);
            reply.set_error("unknown command");
          }
          reply.set_state_subscribers(static_cast<uint32_t>(subscribers));
          if (live_view) {
            reply.set_live_view_port(live_view->port());
            reply.set_live_view_clients(static_cast<uint32_t>(live_view->server().clients()));
            reply.set_live_view_subscriptions(static_cast<uint32_t>(live_view->server().subscriptions()));
          }
          command_socket.send(zmq::buffer(reply.SerializeAsString()), zmq::send_flags::none);
        }
      }
      if (items[2].revents & ZMQ_POLLIN) {
        zmq::message_t event;
        while (output_socket.recv(event, zmq::recv_flags::dontwait)) {
          if (event.size() > 0) subscribers += static_cast<const uint8_t*>(event.data())[0] == 1 ? 1 : -1;
        }
      }
      const int64_t now = MonotonicNowNs();
      if (now >= next_health_ns || (process.finished() && !final_health_sent)) {
        publish(process.HealthMessage(now));
        next_health_ns = now + static_cast<int64_t>(health_period_s * 1e9);
        final_health_sent = process.finished();
      }
      if (process.finished() && exit_on_end) break;
    }
    const auto& rejected = process.rejected();
    uint64_t rejected_total = 0;
    for (const auto& [reason, n] : rejected) rejected_total += n;
    std::fprintf(stderr, "freedog-estimator: %llu states published, %llu messages rejected, %llu lost\n",
                 static_cast<unsigned long long>(process.states_published()),
                 static_cast<unsigned long long>(rejected_total),
                 static_cast<unsigned long long>(process.lost()));
    // Let the last messages leave before the context closes.
    output_socket.set(zmq::sockopt::linger, 1000);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "freedog-estimator: %s\n", e.what());
    return 1;
  }
}
