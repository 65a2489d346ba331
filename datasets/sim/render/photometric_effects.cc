#include "datasets/sim/render/photometric_effects.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "datasets/random_stream.h"

namespace freedog {

bool PhotometricOptions::IsValid(std::string* error) const {
  if (!(gain > 0.0) || !std::isfinite(gain)) {
    if (error) *error = "PhotometricOptions.gain must be positive";
    return false;
  }
  if (!white_balance_bgr.allFinite() || !(white_balance_bgr.minCoeff() > 0.0)) {
    if (error) *error = "PhotometricOptions.white_balance_bgr must be positive";
    return false;
  }
  if (!(noise_sigma >= 0.0) || !std::isfinite(noise_sigma)) {
    if (error) *error = "PhotometricOptions.noise_sigma must be non-negative";
    return false;
  }
  if (!(gamma > 0.0) || !std::isfinite(gamma)) {
    if (error) *error = "PhotometricOptions.gamma must be positive";
    return false;
  }
  return true;
}

namespace {

// Acklam's rational approximation of the standard normal quantile (relative error 1.2e-9),
// polished by one Halley step on erfc: exact to double precision for the table below.
double NormalQuantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (p > 1.0 - 0.02425) {
    return -NormalQuantile(1.0 - p);
  } else {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  }
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2.0 * M_PI) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

// Standard normal deviates by inverse-CDF lookup: a 16-bit uniform (sign bit + 15 bits)
// picks the quantile at the midpoint of one of 65536 equiprobable cells. cv::RNG's per-pixel
// ziggurat took ~3 ms of a 640x480 frame; this takes a quarter of a 64-bit hash per sample.
// The distribution is N(0, 1) discretised to 65536 levels (steps of < 1e-4 sigma near 0) and
// truncated at 4.17 sigma (probability 3e-5 beyond): invisible after 8-bit rounding.
struct NormalTable {
  static constexpr int kBits = 15;
  float z[1 << kBits];  // quantiles of the upper half, cell midpoints
  NormalTable() {
    const int n = 1 << kBits;
    for (int i = 0; i < n; ++i) z[i] = static_cast<float>(NormalQuantile(0.5 + 0.5 * (i + 0.5) / n));
  }
  // The sign bit goes straight into the float (a branch on it mispredicts every other time).
  float operator()(uint32_t bits16) const {
    const float v = z[bits16 & ((1u << kBits) - 1)];
    uint32_t u;
    std::memcpy(&u, &v, 4);
    u ^= (bits16 >> kBits & 1u) << 31;
    float r;
    std::memcpy(&r, &u, 4);
    return r;
  }
};

// Round to nearest, ties to even, like cvRound in convertTo (v within int range). The SSE
// conversion inline: std::nearbyint is a libm call per value.
inline int RoundToInt(float v) {
#if defined(__SSE2__)
  return _mm_cvtss_si32(_mm_set_ss(v));
#else
  return static_cast<int>(std::nearbyint(v));
#endif
}

}  // namespace

cv::Mat ApplyPhotometricEffects(const cv::Mat& linear_bgr, const PhotometricOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (linear_bgr.type() != CV_32FC3)
    throw std::invalid_argument("ApplyPhotometricEffects: expected CV_32FC3");
  static const NormalTable normal;
  // One pass over the image (gain, noise, clipping, gamma, rounding) instead of five OpenCV
  // passes with a noise image in between.
  const float gain[3] = {static_cast<float>(options.gain * options.white_balance_bgr(0)),
                         static_cast<float>(options.gain * options.white_balance_bgr(1)),
                         static_cast<float>(options.gain * options.white_balance_bgr(2))};
  const float sigma = static_cast<float>(options.noise_sigma);
  const bool with_noise = options.noise_sigma > 0.0;
  const bool with_gamma = options.gamma != 1.0;
  const double inv_gamma = 1.0 / options.gamma;
  // Noise stream: SplitMix64 of a counter from the seed, four 16-bit uniforms per hash,
  // generated a row at a time so that both loops stay branch-free.
  uint64_t counter = SplitMix64(options.noise_seed ^ 0x6e6f697365ull);
  cv::Mat out(linear_bgr.size(), CV_8UC3);
  const int n = linear_bgr.cols * 3;
  std::vector<float> noise(with_noise ? n + 3 : 0, 0.0f);
  for (int v = 0; v < linear_bgr.rows; ++v) {
    if (with_noise) {
      for (int k = 0; k < n; k += 4) {
        const uint64_t r = SplitMix64(counter++);
        noise[k] = sigma * normal(static_cast<uint32_t>(r & 0xFFFF));
        noise[k + 1] = sigma * normal(static_cast<uint32_t>((r >> 16) & 0xFFFF));
        noise[k + 2] = sigma * normal(static_cast<uint32_t>((r >> 32) & 0xFFFF));
        noise[k + 3] = sigma * normal(static_cast<uint32_t>(r >> 48));
      }
    }
    const float* in = linear_bgr.ptr<float>(v);
    const float* z = noise.data();
    uint8_t* o = out.ptr<uint8_t>(v);
    for (int u = 0; u < n; u += 3) {
      for (int c = 0; c < 3; ++c) {
        float x = in[u + c] * gain[c];
        if (with_noise) x += z[u + c];
        x = std::min(std::max(x, 0.0f), 255.0f);
        if (with_gamma) x = static_cast<float>(255.0 * std::pow(x / 255.0, inv_gamma));
        o[u + c] = static_cast<uint8_t>(RoundToInt(x));
      }
    }
  }
  return out;
}

}  // namespace freedog
