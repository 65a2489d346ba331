// Cost of one Marginalizer::Marginalize on the window-sized problem of
// tests/estimation/marginalization_test_problems.h: 42 tangent dims (3 poses, 2 speed-bias
// blocks, 2 footholds; relative-pose factors, a dense IMU-like factor, a dense old prior and
// six Huber foothold factors), eliminating the oldest pose and speed-bias (15 dims) and
// keeping 27. Each iteration linearises every residual, forms H and b, takes the Schur
// complement and the square root of the prior (the problem itself is built once).
// Measured 2026-12-17 (Release, a 2-core machine shared with other builds, load average
// 4.5-5.6; --benchmark_repetitions=5, two runs): median 63-67 us CPU per Marginalize; the
// wall-time median went from 64 to 137 us with the other builds' load, so read CPU time.
// Read the _median rows, never single figures.
#include <memory>

#include <benchmark/benchmark.h>

#include "estimation/marginalization.h"
#include "tests/estimation/marginalization_test_problems.h"

namespace freedog {
namespace {

void BM_Marginalize42(benchmark::State& state) {
  marginalization_test::WindowProblem w;
  std::shared_ptr<const MarginalizationPrior> prior;
  for (auto _ : state) {
    prior = w.marg.Marginalize(w.gone);
    benchmark::DoNotOptimize(prior.get());
  }
  state.counters["kept_dims"] = prior->tangent_size();
  state.counters["rank"] = prior->rank();
}
BENCHMARK(BM_Marginalize42)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace freedog

BENCHMARK_MAIN();
