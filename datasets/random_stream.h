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
// SplitMix64's finaliser (Steele, Lea and Flood 2014): spreads nearby seeds and hashes over
// the whole 64-bit range; also the stateless hash of the renderer's procedural textures
// (inline: it runs per texture lookup).
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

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
