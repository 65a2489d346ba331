// The camera model of the thesis (§5.2.2): a pinhole with second-order radial and tangential
// ("radtan", OpenCV's plumb_bob) distortion, extended by OpenCV's optional third radial
// coefficient k3. Parameter names, their order and the equations are those of OpenCV
// (docs.opencv.org, calib3d, "Detailed Description"):
//
//   x' = X/Z, y' = Y/Z                                  (p_c = [X Y Z] in C, z forward)
//   r^2 = x'^2 + y'^2
//   x'' = x' (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x' y' + p2 (r^2 + 2 x'^2)
//   y'' = y' (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y'^2) + 2 p2 x' y'
//   u = fx x'' + cx,  v = fy y'' + cy
//
// so that cv::projectPoints and this model agree to round-off, and a camera calibrated by
// cv::calibrateCamera is used unchanged. Pixel centres are at integer coordinates (OpenCV).
//
// The projection is templated on the scalar so that ceres::Jet flows through it (the
// intrinsics and the point may both be parameter blocks); the parameters are also
// available as a flat array in the order fx fy cx cy k1 k2 p1 p2 k3 (kNumParams values).
#ifndef FREEDOG_VISION_CAMERA_MODEL_H_
#define FREEDOG_VISION_CAMERA_MODEL_H_

#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "vision/camera_intrinsics.h"

namespace freedog {

template <typename T>
struct PinholeRadtan {
  // Number of parameters in the flat form, in the order below.
  static constexpr int kNumParams = 9;

  T fx = T(0), fy = T(0);  // focal lengths [px]
  T cx = T(0), cy = T(0);  // principal point [px]
  T k1 = T(0), k2 = T(0);  // radial distortion
  T p1 = T(0), p2 = T(0);  // tangential distortion
  T k3 = T(0);             // third radial coefficient (0 for the thesis' model)

  // From / to the flat parameter array fx fy cx cy k1 k2 p1 p2 k3.
  static PinholeRadtan FromArray(const T* params) {
    PinholeRadtan c;
    c.fx = params[0], c.fy = params[1], c.cx = params[2], c.cy = params[3];
    c.k1 = params[4], c.k2 = params[5], c.p1 = params[6], c.p2 = params[7], c.k3 = params[8];
    return c;
  }
  void ToArray(T* params) const {
    params[0] = fx, params[1] = fy, params[2] = cx, params[3] = cy;
    params[4] = k1, params[5] = k2, params[6] = p1, params[7] = p2, params[8] = k3;
  }
  Eigen::Matrix<T, kNumParams, 1> ToVector() const {
    Eigen::Matrix<T, kNumParams, 1> v;
    ToArray(v.data());
    return v;
  }

  template <typename U>
  PinholeRadtan<U> cast() const {
    PinholeRadtan<U> c;
    c.fx = U(fx), c.fy = U(fy), c.cx = U(cx), c.cy = U(cy);
    c.k1 = U(k1), c.k2 = U(k2), c.p1 = U(p1), c.p2 = U(p2), c.k3 = U(k3);
    return c;
  }
};

using PinholeRadtand = PinholeRadtan<double>;

// Lens distortion of normalised image coordinates xy = (x', y') -> (x'', y'') (above).
template <typename T>
Eigen::Matrix<T, 2, 1> Distort(const PinholeRadtan<T>& camera, const Eigen::Matrix<T, 2, 1>& xy) {
  const T& x = xy(0);
  const T& y = xy(1);
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (camera.k1 + r2 * (camera.k2 + r2 * camera.k3));
  const T xy2 = T(2) * x * y;
  Eigen::Matrix<T, 2, 1> out;
  out(0) = x * radial + camera.p1 * xy2 + camera.p2 * (r2 + T(2) * x * x);
  out(1) = y * radial + camera.p1 * (r2 + T(2) * y * y) + camera.p2 * xy2;
  return out;
}

// Pixel of a point p_c in the camera frame C. The point must be in front of the camera
// (Z > 0); this is not checked here so that the function stays branch-free for Ceres —
// use IsInFront() (or ProjectChecked) where points may lie behind.
template <typename T>
Eigen::Matrix<T, 2, 1> Project(const PinholeRadtan<T>& camera, const Eigen::Matrix<T, 3, 1>& p_c) {
  const Eigen::Matrix<T, 2, 1> xy(p_c(0) / p_c(2), p_c(1) / p_c(2));
  const Eigen::Matrix<T, 2, 1> d = Distort(camera, xy);
  return Eigen::Matrix<T, 2, 1>(camera.fx * d(0) + camera.cx, camera.fy * d(1) + camera.cy);
}

// The same on the flat parameter array (fx fy cx cy k1 k2 p1 p2 k3), for cost functors.
template <typename T>
Eigen::Matrix<T, 2, 1> Project(const T* params, const Eigen::Matrix<T, 3, 1>& p_c) {
  return Project(PinholeRadtan<T>::FromArray(params), p_c);
}

// Minimal depth for a point to count as in front of the camera [m].
inline constexpr double kMinProjectionDepth = 1e-9;

inline bool IsInFront(const Eigen::Vector3d& p_c) { return p_c.z() > kMinProjectionDepth; }

// --- Double-only helpers (camera_model.cc) ---------------------------------------------

// Checks that focal lengths are positive and every value finite.
bool IsValid(const PinholeRadtand& camera, std::string* error);

// Conversions from/to CameraIntrinsics (camera_intrinsics.h), as calibration files state them. A 4-value
// distortion vector means k3 = 0. ToIntrinsics writes 5 coefficients (k1 k2 p1 p2 k3).
// FromIntrinsics throws std::invalid_argument for a distortion vector of another length.
PinholeRadtand FromIntrinsics(const CameraIntrinsics& intrinsics);
CameraIntrinsics ToIntrinsics(const PinholeRadtand& camera, int image_width, int image_height);

// OpenCV forms: the 3x3 CV_64F camera matrix and the 1x5 CV_64F distortion coefficients
// (k1 k2 p1 p2 k3). FromOpenCv accepts 4 or 5 coefficients (more only if the extra ones
// are zero, since the model has no k4..k6/thin-prism/tilt terms) and a zero-skew matrix;
// otherwise it throws std::invalid_argument.
cv::Mat CameraMatrix(const PinholeRadtand& camera);
cv::Mat DistortionCoefficients(const PinholeRadtand& camera);
PinholeRadtand FromOpenCv(const cv::Mat& camera_matrix, const cv::Mat& distortion_coefficients);

// Pixel with a check that the point is in front of the camera; false (pixel untouched)
// otherwise.
bool ProjectChecked(const PinholeRadtand& camera, const Eigen::Vector3d& p_c, Eigen::Vector2d* pixel);

// Analytic derivatives of the projection: the pixel of p_c, and optionally
// J_pixel_p_c = d pixel / d p_c (2x3) and J_pixel_intrinsics = d pixel / d (fx fy cx cy k1
// k2 p1 p2 k3) (2x9). Either pointer may be null. Requires Z > 0 (not checked).
Eigen::Vector2d ProjectWithJacobians(
    const PinholeRadtand& camera, const Eigen::Vector3d& p_c, Eigen::Matrix<double, 2, 3>* J_pixel_p_c,
    Eigen::Matrix<double, 2, PinholeRadtand::kNumParams>* J_pixel_intrinsics);

// d Distort(xy) / d xy (2x2).
Eigen::Matrix2d DistortJacobian(const PinholeRadtand& camera, const Eigen::Vector2d& xy);

// Inversion of the distortion by Gauss–Newton on Distort(xy) = xy_distorted, started at
// the distorted point. Fixed-point iteration (what cv::undistortPoints does) stalls or
// diverges for strong distortion near the image corners; Gauss–Newton with the analytic
// 2x2 Jacobian converges quadratically wherever the model is invertible.
struct UndistortOptions {
  // Iteration cap. Gauss–Newton needs 3–6 iterations for realistic lenses; hitting the cap
  // means the point is outside the region where the model can be inverted.
  int max_iterations = 30;
  // Convergence: |Distort(xy) - xy_distorted| below this (normalised units; 1e-14 is about
  // 5e-12 px at f = 500).
  double tolerance = 1e-14;

  bool IsValid(std::string* error) const;
};

// Outcome of one inversion.
struct UndistortResult {
  bool converged = false;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // undistorted normalised coordinates
  int iterations = 0;
  double residual = 0.0;  // |Distort(xy) - xy_distorted| at the end
};

// Undistorts normalised coordinates. `converged` is false when the iteration did not reach
// the tolerance, or when it reached a solution where the distortion folds back on itself
// (det d Distort / d xy <= 0: beyond the radius where a strongly barrel-distorted lens maps
// outward rays inward again, a second, non-physical preimage exists). Never returns an
// unconverged value as if it were valid: check `converged`.
UndistortResult Undistort(const PinholeRadtand& camera, const Eigen::Vector2d& xy_distorted,
                          const UndistortOptions& options = {});

// The ray of a pixel in C as (x', y', 1) (unit depth, not unit length). Returns false (ray
// untouched) when the distortion cannot be inverted at this pixel (see Undistort).
bool Unproject(const PinholeRadtand& camera, const Eigen::Vector2d& pixel, Eigen::Vector3d* ray_c,
               const UndistortOptions& options = {});

}  // namespace freedog

#endif  // FREEDOG_VISION_CAMERA_MODEL_H_
