// Simulator throughput: the walk_straight scenario (40 crawl steps, 56 s) from MJCF
// generation to a complete dataset, without a camera and with the usb (15 fps) and firewire
// (30 fps) cameras rendering 640x480 images in the loop. Reports the real-time factor
// (simulated seconds per wall-clock second; targets: >= 20x without a camera, >= 2x with
// the 30 fps camera), the render and PNG-encoding cost per frame and the peak RSS. Runs on
// one core: OpenCV's thread pool (used by the renderer) is limited to one thread.
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "datasets/sim/mujoco_robot.h"
#include "datasets/sim/render/camera_renderer.h"
#include "datasets/sim/sim_camera.h"
#include "datasets/sim/sim_scene.h"
#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

double PeakRssMegabytes() {
  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // ru_maxrss is in kilobytes on Linux
}

void RunWalk(benchmark::State& state, const std::string& camera) {
  cv::setNumThreads(1);
  const RobotModel robot = RobotModel::LittleDog();
  SimScenarioOptions options = ScenarioPreset("walk_straight");
  SetCameraPreset(&options, camera, nullptr);
  // Images go to PNG files as freedog-sim writes them (the decoded frames of a 56 s walk
  // would not fit in memory).
  const std::filesystem::path frames =
      std::filesystem::temp_directory_path() / ("freedog_bench_sim_" + std::to_string(::getpid()));
  SimOutputOptions output;
  double sim_s = 0.0, wall_s = 0.0, render_s = 0.0, write_s = 0.0;
  int rendered = 0, stale = 0;
  for (auto _ : state) {
    if (camera != "none") {
      std::filesystem::remove_all(frames);
      std::filesystem::create_directories(frames);
      output.frame_dir = frames.string();
    }
    const SimResult result = RunSimulation(robot, options, 0, {}, output);
    benchmark::DoNotOptimize(result.dataset.joints.data());
    sim_s += result.summary.sim_time_s;
    wall_s += result.summary.wall_time_s;
    render_s += result.summary.render_time_s;
    write_s += result.summary.image_write_time_s;
    rendered += result.summary.camera_frames - result.summary.stale_frames;
    stale = result.summary.stale_frames;
    state.counters["distance_m"] = result.summary.distance_m;
  }
  std::filesystem::remove_all(frames);
  state.counters["real_time_factor"] = wall_s > 0.0 ? sim_s / wall_s : 0.0;
  if (rendered > 0) {
    state.counters["render_ms_per_frame"] = 1e3 * render_s / rendered;
    state.counters["png_ms_per_frame"] = 1e3 * write_s / rendered;
    state.counters["stale_frames"] = stale;
  }
  state.counters["peak_rss_MB"] = PeakRssMegabytes();
}

void BM_WalkStraight(benchmark::State& state) { RunWalk(state, "none"); }
BENCHMARK(BM_WalkStraight)->Unit(benchmark::kSecond)->Iterations(3);

void BM_WalkStraightUsbCamera(benchmark::State& state) { RunWalk(state, "usb"); }
BENCHMARK(BM_WalkStraightUsbCamera)->Unit(benchmark::kSecond)->Iterations(1);

void BM_WalkStraightFirewireCamera(benchmark::State& state) { RunWalk(state, "firewire"); }
BENCHMARK(BM_WalkStraightFirewireCamera)->Unit(benchmark::kSecond)->Iterations(1);

// One 640x480 frame of each scene kind (supersampling 1, one thread), from the camera pose
// at the start: separates the renderer's cost from the rest of the loop.
void BM_RenderFrame(benchmark::State& state) {
  cv::setNumThreads(1);
  static const char* kinds[] = {"ground", "chessboard", "obstacles", "line"};
  SimSceneOptions scene_options;
  scene_options.kind = kinds[state.range(0)];
  const bool plain = state.range(1) != 0;
  const RobotModel robot = RobotModel::LittleDog();
  const Rigid3d T_w_c = Rigid3d::FromTranslation(Eigen::Vector3d(0, 0, 0.1503)) * robot.T_b_c();
  RenderScene scene = MakeSimScene(scene_options, T_w_c, 0);
  if (plain) scene.ground.noise_amplitude = 0.0;  // untextured: the texture's share
  CameraRendererOptions renderer_options;
  renderer_options.supersampling = 1;
  const CameraRenderer renderer(SimCamera::IntrinsicsFor(640, 480), renderer_options);
  PhotometricOptions photometric;
  photometric.noise_sigma = 1.5;
  for (auto _ : state) {
    const cv::Mat image = renderer.Render(scene, T_w_c, photometric);
    benchmark::DoNotOptimize(image.data);
  }
  state.SetLabel(std::string(kinds[state.range(0)]) + (plain ? " untextured" : ""));
}
BENCHMARK(BM_RenderFrame)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({3, 0})
    ->Unit(benchmark::kMillisecond);

// Physics alone (no controller, sensors or dataset): one 1 ms step of the standing robot,
// four feet in contact. The gap to BM_WalkStraight's per-step cost is the price of the rest.
void BM_PhysicsStep(benchmark::State& state) {
  const RobotModel robot = RobotModel::LittleDog();
  MujocoRobot sim(robot);
  sim.SetState(Eigen::Vector3d(0, 0, RobotModel::kNominalFootDepth + robot.leg(0).foot_radius),
               Eigen::Quaterniond::Identity(), robot.NominalStanceJoints());
  for (auto _ : state) sim.Step();
  state.counters["real_time_factor"] =
      benchmark::Counter(sim.timestep_s() * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PhysicsStep)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace freedog

BENCHMARK_MAIN();
