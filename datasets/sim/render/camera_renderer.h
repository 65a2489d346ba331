// A ray-casting renderer of planar scenes (render_scene.h) through the full camera model
// (vision/camera_model.h: pinhole + k1 k2 p1 p2 k3, §5.2.2), so that images carry exactly
// the distortion the calibration has to recover.
//
// Every pixel is split into S x S subsamples whose rays are unprojected once per camera
// (the distortion inversion is the expensive part and does not depend on the pose); a frame
// then only intersects those rays with the scene, shades the hit (constant Lambertian
// shading per face), averages the subsamples (box-filter anti-aliasing: edges get the
// partial-coverage grey levels that sub-pixel corner refinement relies on) and applies the
// per-frame photometric effects of PhotometricOptions.
#ifndef FREEDOG_DATASETS_SIM_RENDER_CAMERA_RENDERER_H_
#define FREEDOG_DATASETS_SIM_RENDER_CAMERA_RENDERER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "datasets/sim/render/photometric_effects.h"
#include "datasets/sim/render/render_scene.h"
#include "kinematics/rigid_transform.h"
#include "vision/camera_model.h"

namespace freedog {

struct CameraRendererOptions {
  int image_width = 640;
  int image_height = 480;
  // Subsamples per pixel along each axis (S x S rays per pixel). 3 gives edges accurate to
  // about 1/9 of a pixel in coverage; 4 costs 1.8x the time and helps corner refinement of
  // very small boards. Memory: 12 bytes per ray (44 MB at 640x480, S = 4).
  int supersampling = 3;

  bool IsValid(std::string* error) const;
};

class CameraRenderer {
 public:
  // Precomputes the rays of every subsample. Throws std::invalid_argument for invalid
  // options or camera. Subsamples whose pixel cannot be unprojected (beyond the fold of a
  // strongly distorted model) render as the background colour; see
  // num_invalid_subsamples().
  CameraRenderer(const PinholeRadtand& camera, const CameraRendererOptions& options = {});

  // The 8-bit BGR image (CV_8UC3, image_height x image_width) seen by a camera at T_w_c
  // (camera frame C, OpenCV axes, to world W). Throws std::invalid_argument for an invalid
  // scene or photometric options.
  cv::Mat Render(const RenderScene& scene, const Rigid3d& T_w_c,
                 const PhotometricOptions& photometric = {}) const;

  // The linear, noise-free image (CV_32FC3, values in [0, 255]) before photometric effects.
  cv::Mat RenderLinear(const RenderScene& scene, const Rigid3d& T_w_c) const;

  const PinholeRadtand& camera() const { return camera_; }
  const CameraRendererOptions& options() const { return options_; }
  int num_invalid_subsamples() const { return num_invalid_; }

 private:
  // RenderLinear into *out (reallocated only if its size or type differ).
  void RenderLinearInto(const RenderScene& scene, const Rigid3d& T_w_c, cv::Mat* out) const;

  PinholeRadtand camera_;
  CameraRendererOptions options_;
  // Ray (x', y', 1) of every subsample in C, pixel-major (row, column, subsample); z = 0
  // marks a subsample that could not be unprojected. Floats: 1e-7 relative direction error
  // is far below a pixel and halves the memory.
  std::vector<Eigen::Vector3f> rays_c_;
  int num_invalid_ = 0;
  // Lattice values of the ground texture around the camera, built on first use and shared
  // by copies of the renderer (the values are exact, so images do not depend on it).
  struct NoiseCache;
  std::shared_ptr<NoiseCache> noise_cache_;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_RENDER_CAMERA_RENDERER_H_
