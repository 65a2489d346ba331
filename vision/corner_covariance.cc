#include "vision/corner_covariance.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace freedog {
namespace {

// The rounding of 8-bit pixels: uniform over one grey level.
constexpr double kQuantisationSigma = 0.2887;

}  // namespace

bool CornerCovarianceOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (half_window_px < 1 || half_window_px > 32) return fail("half_window_px must be in [1, 32]");
  if (!(no_information_sigma_px > 0.0) || !std::isfinite(no_information_sigma_px))
    return fail("no_information_sigma_px must be > 0");
  if (!(image_noise_sigma >= 0.0) || !std::isfinite(image_noise_sigma))
    return fail("image_noise_sigma must be >= 0 (0: estimated)");
  if (!(min_structure_snr > 0.0) || !std::isfinite(min_structure_snr))
    return fail("min_structure_snr must be > 0");
  return true;
}

ForstnerCorner LocateForstnerCorner(const cv::Mat& image, const Eigen::Vector2d& corner,
                                    const CornerCovarianceOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("CornerCovarianceOptions: " + error);
  if (image.type() != CV_8UC1 && image.type() != CV_8UC3)
    throw std::invalid_argument("CornerCovariance: expected an 8-bit grey or BGR image, got type " +
                                std::to_string(image.type()));
  const double max_variance = options.no_information_sigma_px * options.no_information_sigma_px;
  ForstnerCorner none;
  none.covariance = max_variance * Eigen::Matrix2d::Identity();
  if (!corner.allFinite()) return none;
  const int h = options.half_window_px;
  const int u0 = static_cast<int>(std::lround(corner.x())), v0 = static_cast<int>(std::lround(corner.y()));
  // The window and its one-pixel rim for the central differences must be inside the image.
  if (u0 - h - 1 < 0 || v0 - h - 1 < 0 || u0 + h + 1 >= image.cols || v0 + h + 1 >= image.rows) return none;
  const int channels = image.channels();
  const auto at = [&](int u, int v, int ch) {
    return static_cast<double>(image.ptr<uint8_t>(v)[channels * u + ch]);
  };
  // One pass for the gradients (kept for the residuals), in window coordinates about (u0, v0).
  const int side = 2 * h + 1;
  std::vector<Eigen::Vector2d> g;
  std::vector<Eigen::Vector2d> q;
  std::vector<double> laplace;  // |M * I| for the noise estimate
  g.reserve(static_cast<size_t>(side * side * channels));
  q.reserve(g.capacity());
  laplace.reserve(g.capacity());
  Eigen::Matrix2d N = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (int dv = -h; dv <= h; ++dv) {
    for (int du = -h; du <= h; ++du) {
      const int u = u0 + du, v = v0 + dv;
      for (int ch = 0; ch < channels; ++ch) {
        const Eigen::Vector2d grad(0.5 * (at(u + 1, v, ch) - at(u - 1, v, ch)),
                                   0.5 * (at(u, v + 1, ch) - at(u, v - 1, ch)));
        const Eigen::Matrix2d ggT = grad * grad.transpose();
        const Eigen::Vector2d p(du, dv);
        N += ggT;
        b += ggT * p;
        g.push_back(grad);
        q.push_back(p);
        // Immerkær's mask M = [1 -2 1]ᵀ [1 -2 1]: blind to straight edges and to linear
        // shading, 6 σ_n of response to white noise.
        double m = 0.0;
        for (int j = -1; j <= 1; ++j) {
          for (int i = -1; i <= 1; ++i)
            m += (i == 0 ? -2.0 : 1.0) * (j == 0 ? -2.0 : 1.0) * at(u + i, v + j, ch);
        }
        laplace.push_back(std::abs(m));
      }
    }
  }
  // The image noise: given, or the median |M * I| / (6 * 0.6745) (robust to the corner's
  // vertex, where M responds to the image itself), no less than 8-bit quantisation's.
  double sigma_n = options.image_noise_sigma;
  if (!(sigma_n > 0.0)) {
    std::nth_element(laplace.begin(), laplace.begin() + laplace.size() / 2, laplace.end());
    sigma_n = std::max(laplace[laplace.size() / 2] / (6.0 * 0.6745), kQuantisationSigma);
  }
  const double n = static_cast<double>(g.size());
  const double gradient_variance = 0.5 * sigma_n * sigma_n;  // per component, central differences
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(N);
  // Significance: noise alone gives N ≈ n σ_g² I. No direction above it: no structure; one
  // (an edge): the covariance below, capped along the edge, and no corner.
  const double noise_energy = options.min_structure_snr * n * gradient_variance;
  if (!(eig.eigenvalues()(1) >= noise_energy) || !(eig.eigenvalues()(0) > 1e-12 * eig.eigenvalues()(1)))
    return none;
  const Eigen::Matrix2d N_inv = N.inverse();
  const Eigen::Vector2d c = N_inv * b;  // Förstner's own corner, window coordinates
  // With gradient noise δg, δc = N⁻¹ Σ g δgᵀ (q − c) (the other term vanishes where the model
  // holds, gᵀ(q − c) = 0), whose covariance is the sandwich below: the noise of a pixel's
  // gradient weighs with its distance from the corner. Along an edge c* wanders off with the
  // noise; the distances are taken from its point in the window.
  const Eigen::Vector2d c_window = c.cwiseMax(-h).cwiseMin(h);
  Eigen::Matrix2d M = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < g.size(); ++i) M += g[i] * g[i].transpose() * (q[i] - c_window).squaredNorm();
  Eigen::Matrix2d covariance = gradient_variance * N_inv * M * N_inv;
  covariance = 0.5 * (covariance + covariance.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> ceig(covariance);
  const Eigen::Vector2d variances = ceig.eigenvalues().cwiseMax(0.0).cwiseMin(max_variance);
  ForstnerCorner out;
  out.corner = c + Eigen::Vector2d(u0, v0);
  out.covariance = ceig.eigenvectors() * variances.asDiagonal() * ceig.eigenvectors().transpose();
  out.noise_sigma = sigma_n;
  out.informative = eig.eigenvalues()(0) >= noise_energy;
  return out;
}

std::vector<Eigen::Matrix2d> CornerCovariances(const cv::Mat& image, const std::vector<cv::Point2f>& corners,
                                               const CornerCovarianceOptions& options) {
  std::vector<Eigen::Matrix2d> out;
  out.reserve(corners.size());
  for (const cv::Point2f& c : corners)
    out.push_back(CornerCovariance(image, Eigen::Vector2d(c.x, c.y), options));
  return out;
}

}  // namespace freedog
