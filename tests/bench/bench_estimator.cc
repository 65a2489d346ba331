// Per-solve latency of FusedLegImuEstimator on the simulated walk_straight (40 crawl steps,
// seed 0, ~55 s): each iteration initialises the estimator from truth at the first joint
// sample and replays the whole dataset (as freedog-bench does). Counters, from
// solve_times_s() and fused_health() of the last iteration (medians over the repetitions):
//   solve_p50_ms, solve_p99_ms, solve_max_ms  window solve wall time (Ceres + marginalisation)
//   realtime_factor                           dataset seconds per wall second of the run
//   time_limit_hits                           solves stopped by max_solver_time_s
//   solves                                    window solves per run
// Variants: BM_FusedLegImuRun/<linear solver> (window of 10 nodes) and
// BM_FusedLegImuRun/window_nodes:<n> (DENSE_SCHUR). The machine is shared: read the _median
// rows, never single figures.
//
// BM_FusedLegImuMarkersRun: fused_leg_imu_markers on marker_walk seed 0 (63 s, 946 frames,
// simulated once with its images in memory): the markers are detected once up front
// (ColorBandDetector on the decoded frames; detect_ms_p50/_p99 per frame) and handed to the
// estimator through EstimatorSetup::frame_detections, so realtime_factor and the solve
// percentiles are the estimator's own; realtime_with_detection adds the detection time of
// the frames (what one core running both would reach). /surveyed: the map's poses used,
// T_b_c and td estimated from calibration.yaml; /no_camera: the same dataset without the
// camera (fused_leg_imu).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "datasets/replay.h"
#include "datasets/sim/sim_scenario_options.h"
#include "datasets/sim/simulation.h"
#include "estimation/evaluation/benchmark_run.h"
#include "estimation/evaluation/trajectory_metrics.h"
#include "estimation/fused_leg_imu_estimator.h"
#include "vision/camera_model.h"
#include "vision/color_band_detector.h"

namespace freedog {
namespace {

const RobotModel& Robot() {
  static const RobotModel robot = RobotModel::LittleDog();
  return robot;
}

const Dataset& Walk() {
  static const Dataset dataset = RunSimulation(Robot(), ScenarioPreset("walk_straight"), 0).dataset;
  return dataset;
}

// The known start: the reference (mocap body, else truth) at the first joint sample.
EstimatorSetup SetupFor(const Dataset& d) {
  const std::vector<StampedPose> reference = ReferenceTrajectory(d, nullptr);
  StampedPose first;
  first.t_ns = d.joints.front().t_ns;
  const std::vector<PosePair> start = AssociatePoses({first}, reference, AssociationOptions());
  EstimatorSetup s;
  s.robot = &Robot();
  s.calibration = d.calibration;
  s.joint_names = d.joint_names;
  s.foot_names = d.foot_names;
  if (!start.empty())
    s.initial_pose = {start.front().t_ns, start.front().reference.t, start.front().reference.q};
  return s;
}

const EstimatorSetup& Setup() {
  static const EstimatorSetup setup = SetupFor(Walk());
  return setup;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t k = static_cast<size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1;
  return v[std::min(k, v.size() - 1)];
}

// One run of `estimator` over `d`, Initialize to Finish; its wall time [s].
double TimedRun(FusedLegImuEstimator* estimator, const EstimatorSetup& setup, const Dataset& d) {
  const auto start = std::chrono::steady_clock::now();
  estimator->Initialize(setup);
  DatasetReplay replay(d);
  Measurement m;
  while (replay.Next(&m)) estimator->Add(m);
  estimator->Finish();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  benchmark::DoNotOptimize(estimator->trajectory().back().p);
  return wall_s;
}

void RunFused(benchmark::State& state, const FusedLegImuOptions& options) {
  const Dataset& d = Walk();
  const double dataset_s = 1e-9 * static_cast<double>(d.joints.back().t_ns - d.joints.front().t_ns);
  std::vector<double> solve_times;
  double wall_s = 0.0;
  size_t hits = 0, solves = 0;
  for (auto _ : state) {
    FusedLegImuEstimator estimator(options);
    wall_s = TimedRun(&estimator, Setup(), d);
    solve_times = estimator.solve_times_s();
    hits = estimator.fused_health().solver_time_limit_hits;
    solves = estimator.fused_health().solves;
  }
  state.counters["solve_p50_ms"] = 1e3 * Percentile(solve_times, 0.50);
  state.counters["solve_p99_ms"] = 1e3 * Percentile(solve_times, 0.99);
  state.counters["solve_max_ms"] =
      solve_times.empty() ? std::nan("") : 1e3 * *std::max_element(solve_times.begin(), solve_times.end());
  state.counters["realtime_factor"] = wall_s > 0.0 ? dataset_s / wall_s : 0.0;
  state.counters["time_limit_hits"] = static_cast<double>(hits);
  state.counters["solves"] = static_cast<double>(solves);
}

void BM_FusedLegImuRun(benchmark::State& state, ceres::LinearSolverType solver, int window_nodes) {
  FusedLegImuOptions options;
  options.window.linear_solver = solver;
  options.window.window_nodes = window_nodes;
  RunFused(state, options);
}

constexpr int kDefaultWindow = 10;

// marker_walk seed 0, its detections (per frame, in frame order) and the detection times.
struct MarkerWalk {
  Dataset dataset;
  std::vector<std::vector<MarkerDetection>> detections;
  std::vector<double> detect_s;
};

const MarkerWalk& Markers() {
  static const MarkerWalk walk = [] {
    MarkerWalk w;
    w.dataset = RunSimulation(Robot(), ScenarioPreset("marker_walk"), 0).dataset;
    const ColorBandDetector detector(w.dataset.markers->color_band_library, ColorBandDetectorOptions(),
                                     FromIntrinsics(*w.dataset.calibration.camera));
    for (const FrameImage& image : w.dataset.frame_images) {
      const auto start = std::chrono::steady_clock::now();
      w.detections.push_back(detector.Detect(image.pixels));
      w.detect_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return w;
  }();
  return walk;
}

void BM_FusedLegImuMarkersRun(benchmark::State& state, bool camera) {
  const MarkerWalk& w = Markers();
  const Dataset& d = w.dataset;
  const double dataset_s = 1e-9 * static_cast<double>(d.joints.back().t_ns - d.joints.front().t_ns);
  EstimatorSetup setup = SetupFor(d);
  setup.markers = d.markers;
  setup.frame_detections = [&w, &d](const CameraFrame& frame) {
    return w.detections[static_cast<size_t>(&frame - d.frames.data())];
  };
  FusedLegImuOptions options;
  options.camera.enabled = camera;
  std::vector<double> solve_times;
  double wall_s = 0.0;
  size_t hits = 0, observations = 0;
  for (auto _ : state) {
    FusedLegImuEstimator estimator(options);
    wall_s = TimedRun(&estimator, setup, d);
    solve_times = estimator.solve_times_s();
    hits = estimator.fused_health().solver_time_limit_hits;
    observations = estimator.camera().health().observations;
  }
  double detect_total = 0.0;
  for (double t : w.detect_s) detect_total += t;
  state.counters["solve_p50_ms"] = 1e3 * Percentile(solve_times, 0.50);
  state.counters["solve_p99_ms"] = 1e3 * Percentile(solve_times, 0.99);
  state.counters["realtime_factor"] = wall_s > 0.0 ? dataset_s / wall_s : 0.0;
  state.counters["realtime_with_detection"] = camera ? dataset_s / (wall_s + detect_total) : 0.0;
  state.counters["detect_ms_p50"] = 1e3 * Percentile(w.detect_s, 0.50);
  state.counters["detect_ms_p99"] = 1e3 * Percentile(w.detect_s, 0.99);
  state.counters["time_limit_hits"] = static_cast<double>(hits);
  state.counters["observations"] = static_cast<double>(observations);
}

// One run per repetition (a run replays 56 s of data in 1-5 s), three repetitions, medians
// reported: the whole program takes about 1.5 minutes.
void Settings(benchmark::internal::Benchmark* b) {
  b->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true)->Unit(benchmark::kSecond)->UseRealTime();
}

BENCHMARK_CAPTURE(BM_FusedLegImuRun, DENSE_SCHUR, ceres::DENSE_SCHUR, kDefaultWindow)->Apply(Settings);
BENCHMARK_CAPTURE(BM_FusedLegImuRun, DENSE_QR, ceres::DENSE_QR, kDefaultWindow)->Apply(Settings);
BENCHMARK_CAPTURE(BM_FusedLegImuRun, DENSE_NORMAL_CHOLESKY, ceres::DENSE_NORMAL_CHOLESKY, kDefaultWindow)
    ->Apply(Settings);
BENCHMARK_CAPTURE(BM_FusedLegImuRun, SPARSE_NORMAL_CHOLESKY, ceres::SPARSE_NORMAL_CHOLESKY, kDefaultWindow)
    ->Apply(Settings);
BENCHMARK_CAPTURE(BM_FusedLegImuRun, SPARSE_SCHUR, ceres::SPARSE_SCHUR, kDefaultWindow)->Apply(Settings);
BENCHMARK_CAPTURE(BM_FusedLegImuRun, window_nodes : 5, ceres::DENSE_SCHUR, 5)->Apply(Settings);
BENCHMARK_CAPTURE(BM_FusedLegImuRun, window_nodes : 10, ceres::DENSE_SCHUR, 10)->Apply(Settings);
BENCHMARK_CAPTURE(BM_FusedLegImuRun, window_nodes : 20, ceres::DENSE_SCHUR, 20)->Apply(Settings);
BENCHMARK_CAPTURE(BM_FusedLegImuMarkersRun, surveyed, true)->Apply(Settings);
BENCHMARK_CAPTURE(BM_FusedLegImuMarkersRun, no_camera, false)->Apply(Settings);

}  // namespace
}  // namespace freedog

BENCHMARK_MAIN();
