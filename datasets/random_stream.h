#ifndef FREEDOG_DATASETS_RANDOM_STREAM_H_
#define FREEDOG_DATASETS_RANDOM_STREAM_H_

#include <cstdint>
#include <random>
#include <string>

namespace freedog {

// The project's one source of random numbers: a seeded stream for one component. Every
// simulated sensor model (and every synthetic dataset) draws from its own stream, derived
// from the seed and the component's name, so that changing one model's options (or adding a
// model) leaves the other models' noise untouched and the same seed always gives the same
// dataset, on any platform (the engine's raw bits, not the standard library's distributions,
// make the uniform numbers).
class RandomStream {
 public:
  RandomStream(uint64_t seed, const std::string& stream_name);

  // Standard normal scaled by sigma (sigma 0 gives exactly 0 and draws nothing, so that a
  // disabled noise term does not shift the stream of the others).
  double Gaussian(double sigma);
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi);
  // True with probability p.
  bool Bernoulli(double p);

 private:
  std::mt19937_64 engine_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_RANDOM_STREAM_H_
