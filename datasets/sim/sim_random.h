#ifndef FREEDOG_DATASETS_SIM_SIM_RANDOM_H_
#define FREEDOG_DATASETS_SIM_SIM_RANDOM_H_

#include <cstdint>
#include <random>
#include <string>

namespace freedog {

// A seeded random stream for one simulated component. Every sensor model draws from its
// own stream, derived from the scenario seed and the component's name, so that changing
// one model's options (or adding a model) leaves the other models' noise untouched and the
// same seed always gives the same dataset.
class SimRandom {
 public:
  SimRandom(uint64_t seed, const std::string& stream_name);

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

#endif  // FREEDOG_DATASETS_SIM_SIM_RANDOM_H_
