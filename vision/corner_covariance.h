// The covariance of an image corner from the image around it: Förstner's operator (W. Förstner,
// E. Gülch, "A fast operator for detection and precise location of distinct points, corners
// and centres of circular features", ISPRS Intercommission Workshop, Interlaken 1987).
//
// Every pixel q of a window about the corner c carries an edge line through q normal to the
// image gradient g(q); the corner is the point closest to them all in least squares,
//   c* = N⁻¹ Σ g gᵀ q,   N = Σ g gᵀ (the structure tensor).
// Noise δg on the gradients moves it by δc = N⁻¹ Σ g δgᵀ (q − c*) (where the model holds,
// gᵀ(q − c*) = 0), so with σ_g² the variance of a gradient component,
//   Σ_c = σ_g² N⁻¹ (Σ g gᵀ |q − c*|²) N⁻¹,
// a pixel's gradient noise weighing with its distance from the corner. σ_g² = σ_n² / 2 for
// central differences, with the image noise σ_n estimated in the window by Immerkær's mask
// (J. Immerkær, "Fast noise variance estimation", CVIU 64(2), 1996), which straight edges do
// not excite. A window whose structure tensor is no stronger than the noise's own (its
// smaller eigenvalue below min_structure_snr times n σ_g², n the pixel-channel terms) holds
// no corner: not informative (and with no significant direction at all, no covariance but
// no_information_sigma_px). Blur and low contrast weaken N and widen Σ_c; a corner on an
// edge alone (the aperture problem) has a near-singular N and a covariance that grows along
// the edge. Colour images use every channel's gradient (Di Zenzo's multi-channel structure
// tensor), so a boundary between two coloured bands of equal brightness still counts.
//
// Σ_c is what the image noise leaves of a corner's position; what a corner model gets wrong
// (anti-aliasing at the vertex, a neighbouring edge in the window) biases c* instead and is
// not in it. The estimator adds its own floor for that (CameraFrontEndOptions).

#ifndef FREEDOG_VISION_CORNER_COVARIANCE_H_
#define FREEDOG_VISION_CORNER_COVARIANCE_H_

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace freedog {

struct CornerCovarianceOptions {
  // Half side of the window [px]: 3 gives 7x7, about the footprint of a marker corner's
  // blur and small enough to miss the next corner of a 10-px band.
  int half_window_px = 3;
  // The image noise σ_n [grey levels]; 0: estimated in each window (Immerkær).
  double image_noise_sigma = 0.0;
  // A direction of the structure tensor is significant when its eigenvalue is at least this
  // many times what noise alone gives (n σ_g²; a flat noisy window has 0.7-1.3): a corner
  // needs both, an edge has one.
  double min_structure_snr = 2.0;
  // Returned (as sigma² I) when the window leaves the image or holds no corner [px].
  double no_information_sigma_px = 100.0;

  bool IsValid(std::string* error) const;
};

struct ForstnerCorner {
  Eigen::Vector2d corner = Eigen::Vector2d::Constant(std::nan(""));  // c* [px]
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();              // Σ_c [px²]
  bool informative = false;  // false: the window left the image or held no corner (an edge)
  double noise_sigma = 0.0;  // σ_n used [grey levels]
};

// Förstner's corner and its covariance in the window about `corner` (OpenCV pixel
// convention: centres at integers) of an 8-bit grey (CV_8UC1) or colour (CV_8UC3) image; not
// informative, with covariance no_information_sigma_px² I, when the window leaves the image
// or its structure tensor is singular. Throws std::invalid_argument for another image type
// or invalid options.
ForstnerCorner LocateForstnerCorner(const cv::Mat& image, const Eigen::Vector2d& corner,
                                    const CornerCovarianceOptions& options = {});

// Σ_c [px²] alone: the covariance a detector reports with its corner.
inline Eigen::Matrix2d CornerCovariance(const cv::Mat& image, const Eigen::Vector2d& corner,
                                        const CornerCovarianceOptions& options = {}) {
  return LocateForstnerCorner(image, corner, options).covariance;
}

// The same for every corner.
std::vector<Eigen::Matrix2d> CornerCovariances(const cv::Mat& image, const std::vector<cv::Point2f>& corners,
                                               const CornerCovarianceOptions& options = {});

}  // namespace freedog

#endif  // FREEDOG_VISION_CORNER_COVARIANCE_H_
