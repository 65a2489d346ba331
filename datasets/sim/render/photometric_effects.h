// The camera's per-frame sensor effects on a rendered linear image: exposure gain, white
// balance, sensor noise, clipping, gamma and 8-bit quantisation, in that order (what a real
// camera does to the light the renderer computes).
#ifndef FREEDOG_DATASETS_SIM_RENDER_PHOTOMETRIC_EFFECTS_H_
#define FREEDOG_DATASETS_SIM_RENDER_PHOTOMETRIC_EFFECTS_H_

#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace freedog {

// Per-frame sensor effects, applied in this order to the linear image: gain and white
// balance, additive Gaussian noise, clipping to [0, 255], gamma encoding, rounding to 8 bit.
// The defaults give the ideal linear image (no effect).
struct PhotometricOptions {
  // Exposure / analogue gain multiplying all channels (auto-exposure drifts like this).
  double gain = 1.0;
  // Per-channel gains in B, G, R order (a camera's white balance is never exact).
  Eigen::Vector3d white_balance_bgr = Eigen::Vector3d::Ones();
  // Standard deviation of the additive sensor noise [8-bit grey levels]; 0 = none. Typical
  // small CMOS sensors: 1–3.
  double noise_sigma = 0.0;
  // Seed of the noise; give each frame its own seed so that frames differ but a dataset is
  // reproducible.
  uint64_t noise_seed = 0;
  // Display gamma: out = 255 (v / 255)^(1 / gamma). 1 = linear (off); 2.2 mimics sRGB.
  double gamma = 1.0;

  bool IsValid(std::string* error) const;
};

// Applies PhotometricOptions to a linear CV_32FC3 image; returns CV_8UC3.
cv::Mat ApplyPhotometricEffects(const cv::Mat& linear_bgr, const PhotometricOptions& options);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_RENDER_PHOTOMETRIC_EFFECTS_H_
