#include "datasets/random_stream.h"

namespace freedog {
namespace {

// FNV-1a: a fixed, platform-independent string hash (std::hash is not guaranteed stable).
uint64_t HashName(const std::string& name) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : name) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace

RandomStream::RandomStream(uint64_t seed, const std::string& stream_name)
    : engine_(SplitMix64(seed ^ SplitMix64(HashName(stream_name)))) {}

double RandomStream::Gaussian(double sigma) {
  if (sigma == 0.0) return 0.0;
  return sigma * normal_(engine_);
}

double RandomStream::Uniform(double lo, double hi) {
  // Built from raw engine output rather than std::uniform_real_distribution so that the
  // sequence does not depend on the standard library's implementation.
  const double u = static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0);
  return lo + (hi - lo) * u;
}

bool RandomStream::Bernoulli(double p) {
  if (p <= 0.0) return false;
  return Uniform(0.0, 1.0) < p;
}

}  // namespace freedog
