// Camera-model throughput: projection (value, analytic Jacobians) and the iterative
// unprojection, on a 640x480 camera with realistic barrel distortion. Compare runs as ratios
// (e.g. Unproject / Project), the absolute figures depend on the shared machine.
#include <vector>

#include <benchmark/benchmark.h>

#include "vision/camera_model.h"

namespace {

freedog::PinholeRadtand Camera() {
  freedog::PinholeRadtand c;
  c.fx = 522.4, c.fy = 519.7, c.cx = 323.1, c.cy = 237.6;
  c.k1 = -0.25, c.k2 = 0.08, c.p1 = 6e-4, c.p2 = -4e-4;
  return c;
}

std::vector<Eigen::Vector3d> Points() {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 1024; ++i) points.emplace_back(0.6 * ((i % 32) / 31.0 - 0.5), 0.45 * ((i / 32) / 31.0 - 0.5), 1.0);
  return points;
}

void BM_Project(benchmark::State& state) {
  const freedog::PinholeRadtand camera = Camera();
  const std::vector<Eigen::Vector3d> points = Points();
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : points) benchmark::DoNotOptimize(freedog::Project(camera, p));
  }
  state.SetItemsProcessed(state.iterations() * points.size());
}
BENCHMARK(BM_Project);

void BM_ProjectWithJacobians(benchmark::State& state) {
  const freedog::PinholeRadtand camera = Camera();
  const std::vector<Eigen::Vector3d> points = Points();
  Eigen::Matrix<double, 2, 3> J_p;
  Eigen::Matrix<double, 2, 9> J_k;
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : points) {
      benchmark::DoNotOptimize(freedog::ProjectWithJacobians(camera, p, &J_p, &J_k));
    }
  }
  state.SetItemsProcessed(state.iterations() * points.size());
}
BENCHMARK(BM_ProjectWithJacobians);

void BM_Unproject(benchmark::State& state) {
  const freedog::PinholeRadtand camera = Camera();
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& p : Points()) pixels.push_back(freedog::Project(camera, p));
  Eigen::Vector3d ray;
  for (auto _ : state) {
    for (const Eigen::Vector2d& px : pixels) benchmark::DoNotOptimize(freedog::Unproject(camera, px, &ray));
  }
  state.SetItemsProcessed(state.iterations() * pixels.size());
}
BENCHMARK(BM_Unproject);

}  // namespace

BENCHMARK_MAIN();
