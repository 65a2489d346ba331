// freedog-replay: publishes a recorded dataset as sensor messages (online/proto/freedog.proto)
// at R times real time, in the order a robot delivers them (datasets/replay.h: by stamp,
// camera frames by arrival), so that freedog-estimator is always run through its real
// transport. Camera frames go with their PNG (CameraImage), when they arrive.
//
//   freedog-replay DIR [--rate R] [--to ENDPOINT] [--from T_NS] [--until T_NS] [--no-end] [--wait S]
//
// DIR is a dataset or a recording freedog-estimator wrote (--record).
// It connects to the estimator's sensor socket and waits (up to --wait seconds) until the
// estimator has subscribed, so that no message is lost to ZeroMQ's subscription handshake;
// it ends with an end-of-stream message.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <zmq.hpp>

#include "datasets/dataset.h"
#include "datasets/recording.h"
#include "datasets/replay.h"
#include "datasets/robot_order.h"
#include "kinematics/robot_model.h"
#include "online/sensor_codec.h"

using namespace freedog;

namespace {

// The PNG of a dataset frame: its file's bytes, or its pixels encoded.
std::string PngBytes(const FrameImage& image) {
  if (!image.source_png.empty()) {
    std::ifstream in(image.source_png, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::vector<uint8_t> encoded;
  if (image.pixels.empty() || !cv::imencode(".png", image.pixels, encoded)) return std::string();
  return std::string(encoded.begin(), encoded.end());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"freedog-replay: publish a recorded dataset to freedog-estimator at R x real time"};
  std::string dir, to = "ipc:///tmp/freedog-sensors";
  double rate = 1.0, wait_s = 10.0;
  int64_t from_ns = 0, until_ns = INT64_MAX;
  bool no_end = false;
  int hwm = 100000;
  uint64_t first_sequence = 0;
  app.add_option("dataset", dir, "dataset folder")->required()->check(CLI::ExistingDirectory);
  app.add_option(
         "--rate", rate,
         "times real time (0: as fast as it sends, a flood: the estimator's queue drops what does not fit)")
      ->capture_default_str();
  app.add_option("--to", to, "the estimator's sensor endpoint (connected)")->capture_default_str();
  app.add_option("--from", from_ns, "skip the samples stamped before this time [ns] (after a reset there)");
  app.add_option("--until", until_ns, "stop before the samples stamped at or after this time [ns]");
  app.add_option(
         "--hwm", hwm,
         "messages queued for the estimator at most, beyond which ZeroMQ drops them (a robot's sensor "
         "publisher never blocks); the default keeps a replay whole")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  app.add_option("--first-sequence", first_sequence,
                 "sequence number of the first message (to continue another sender's stream)");
  app.add_flag("--no-end", no_end, "do not send the end of stream (another sender goes on)");
  app.add_option("--wait", wait_s, "seconds to wait for the estimator to subscribe")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (!(rate >= 0.0)) {
    std::fprintf(stderr, "freedog-replay: --rate must be >= 0\n");
    return 2;
  }
  try {
    // A dataset, or a recording of freedog-estimator (--record): its segments joined.
    Dataset dataset = IsRecording(dir) ? ReadRecording(dir) : ReadDataset(dir);
    MapToRobotOrder(RobotModel::LittleDog(), &dataset);
    zmq::context_t context(1);
    zmq::socket_t socket(context, zmq::socket_type::xpub);
    socket.set(zmq::sockopt::sndhwm, hwm);
    socket.set(zmq::sockopt::sndbuf, std::max(4096, std::min(hwm, 1 << 20) * 256));  // the kernel's share
    socket.set(zmq::sockopt::linger, 10000);  // what is queued at the end still goes out
    socket.connect(to);
    // The estimator's subscription arrives as a message on an XPUB socket.
    socket.set(zmq::sockopt::rcvtimeo, static_cast<int>(wait_s * 1000));
    zmq::message_t subscription;
    if (!socket.recv(subscription, zmq::recv_flags::none)) {
      std::fprintf(stderr, "freedog-replay: no estimator subscribed at %s within %.0f s\n", to.c_str(),
                   wait_s);
      return 1;
    }
    DatasetReplay replay(dataset);
    Measurement m;
    uint64_t sequence = first_sequence, skipped_frames = 0;
    bool have_start = false;
    int64_t t0_data = 0;
    const auto t0_wall = std::chrono::steady_clock::now();
    int64_t next_report = 0;
    while (replay.Next(&m)) {
      const int64_t t = MeasurementTime(m);
      if (t < from_ns) continue;
      if (t >= until_ns) break;
      if (!have_start) t0_data = t, have_start = true;
      if (rate > 0.0) {
        std::this_thread::sleep_until(t0_wall +
                                      std::chrono::nanoseconds(static_cast<int64_t>((t - t0_data) / rate)));
      }
      std::string bytes;
      if (const CameraFrame* const* frame = std::get_if<const CameraFrame*>(&m)) {
        // The frame's PNG as stored (a simulated dataset in memory is encoded here).
        const size_t k = static_cast<size_t>(*frame - dataset.frames.data());
        std::string png;
        if (k < dataset.frame_images.size()) png = PngBytes(dataset.frame_images[k]);
        if (png.empty()) {
          ++skipped_frames;
          continue;
        }
        bytes = EncodeCameraImage(**frame, png, sequence++, MonotonicNowNs());
      } else {
        bytes = EncodeSensorMessage(m, sequence++, MonotonicNowNs());
      }
      socket.send(zmq::buffer(bytes), zmq::send_flags::none);
      if (t - t0_data >= next_report) {
        std::fprintf(stderr, "\rfreedog-replay: %.1f s of %s", 1e-9 * static_cast<double>(t - t0_data),
                     dir.c_str());
        next_report += 5000000000LL;
      }
    }
    if (!no_end)
      socket.send(zmq::buffer(EncodeEndOfStream(sequence++, MonotonicNowNs())), zmq::send_flags::none);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_wall).count();
    std::fprintf(stderr,
                 "\rfreedog-replay: %llu messages in %.2f s (%llu camera frames without an image skipped)\n",
                 static_cast<unsigned long long>(sequence - first_sequence), wall,
                 static_cast<unsigned long long>(skipped_frames));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "freedog-replay: %s\n", e.what());
    return 1;
  }
}
