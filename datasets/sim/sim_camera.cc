#include "datasets/sim/sim_camera.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "datasets/png_file.h"
#include "datasets/random_stream.h"
#include "datasets/sim/chessboard_scenario.h"

namespace freedog {

std::string CameraFrameFileName(int index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", index);
  return name;
}

PinholeRadtand SimCamera::IntrinsicsFor(int width, int height) {
  PinholeRadtand c = DefaultChessboardScenarioCamera();
  const double sx = width / 640.0, sy = height / 480.0;
  // Pixel centres sit at integer coordinates, so the image edge is at -0.5.
  c.fx *= sx;
  c.fy *= sy;
  c.cx = (c.cx + 0.5) * sx - 0.5;
  c.cy = (c.cy + 0.5) * sy - 0.5;
  return c;
}

SimCamera::SimCamera(const SimCameraOptions& options, const PinholeRadtand& intrinsics, const Rigid3d& T_b_c,
                     RenderScene scene, double duration_s, uint64_t seed, const std::string& frame_dir)
    : options_(options), T_b_c_(T_b_c), scene_(std::move(scene)), seed_(seed), frame_dir_(frame_dir) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  if (!scene_.IsValid(&error)) throw std::invalid_argument("RenderScene: " + error);
  CameraRendererOptions renderer;
  renderer.image_width = options_.image_width;
  renderer.image_height = options_.image_height;
  renderer.supersampling = options_.supersampling;
  renderer_ = std::make_unique<CameraRenderer>(intrinsics, renderer);
  schedule_ = ScheduleCameraFrames(options_, duration_s, seed);
  for (size_t i = 0; i < schedule_.size(); ++i) {
    if (!schedule_[i].redelivered) fresh_rows_.push_back(static_cast<int>(i));
  }
  // Rendered in exposure order (a late frame's row comes after later exposures' rows).
  std::sort(fresh_rows_.begin(), fresh_rows_.end(),
            [&](int a, int b) { return schedule_[a].source < schedule_[b].source; });
  images_.resize(fresh_rows_.size());
}

int SimCamera::num_stale() const { return num_rows() - static_cast<int>(fresh_rows_.size()); }

void SimCamera::Capture(int64_t t0_ns, const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0, int64_t t1_ns,
                        const Eigen::Vector3d& p1, const Eigen::Quaterniond& q1) {
  while (next_ < static_cast<int>(fresh_rows_.size())) {
    const CameraFrameTiming& f = schedule_[fresh_rows_[next_]];
    if (f.t_exposure_ns > t1_ns) break;
    const auto start = std::chrono::steady_clock::now();
    const double s =
        t1_ns > t0_ns ? std::clamp(static_cast<double>(f.t_exposure_ns - t0_ns) / (t1_ns - t0_ns), 0.0, 1.0)
                      : 1.0;
    const Rigid3d T_w_b(q0.slerp(s, q1).normalized(), p0 + s * (p1 - p0));
    const Rigid3d T_w_c = T_w_b * T_b_c_;
    PhotometricOptions photometric;
    photometric.noise_sigma = options_.noise_sigma;
    photometric.gamma = options_.gamma;
    photometric.noise_seed = seed_ * 1000003ull + static_cast<uint64_t>(next_) + 1;
    FrameImage& image = images_[next_];
    image.pixels = renderer_->Render(scene_, T_w_c, photometric);
    const auto rendered = std::chrono::steady_clock::now();
    render_time_s_ += std::chrono::duration<double>(rendered - start).count();
    if (!frame_dir_.empty()) {
      const std::string path = (std::filesystem::path(frame_dir_) / CameraFrameFileName(next_)).string();
      if (!WritePngFile(path, image.pixels)) throw std::runtime_error("SimCamera: cannot write " + path);
      image.source_png = std::filesystem::absolute(path).string();
      image.pixels.release();
      write_time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - rendered).count();
    }
    ++next_;
  }
}

void SimCamera::Finish(Dataset* dataset) const {
  for (const CameraFrameTiming& f : schedule_) {
    if (f.source >= next_) continue;  // exposed after the end of the physics
    CameraFrame frame;
    frame.t_ns = f.t_stamp_ns;
    frame.t_arrival_ns = f.t_arrival_ns;
    // A re-delivered frame refers to its original file: same image, same stamp.
    frame.file = CameraFrameFileName(f.source);
    dataset->frames.push_back(frame);
    dataset->frame_images.push_back(images_[f.source]);
  }
}

Calibration TrueCameraCalibration(const SimCameraOptions& options, const PinholeRadtand& intrinsics,
                                  const Rigid3d& T_b_c, Calibration base) {
  base.camera = ToIntrinsics(intrinsics, options.image_width, options.image_height);
  base.T_b_c = StoredTransform{T_b_c.t, T_b_c.q.normalized()};
  base.td_s = options.td_s;
  return base;
}

Rigid3d TrueCameraMount(const Rigid3d& T_b_c_described, const SimCameraOptions& options, uint64_t seed) {
  RandomStream rng(seed, "camera_mount");
  Eigen::Vector3d dt = options.mount_offset_m, dr = options.mount_offset_rad;
  for (int k = 0; k < 3; ++k) dt[k] += rng.Uniform(-1.0, 1.0) * options.mount_translation_error_m;
  for (int k = 0; k < 3; ++k) dr[k] += rng.Uniform(-1.0, 1.0) * options.mount_rotation_error_rad;
  Eigen::Quaterniond q = T_b_c_described.q.normalized();
  const double angle = dr.norm();
  if (angle > 0.0) q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, dr / angle))).normalized();
  return Rigid3d(q, T_b_c_described.t + dt);
}

PinholeRadtand PerturbedIntrinsics(const PinholeRadtand& intrinsics, double focal_error,
                                   double principal_point_error_px, double distortion_error,
                                   RandomStream* rng) {
  auto u = [rng]() { return rng->Uniform(-1.0, 1.0); };
  PinholeRadtand nominal = intrinsics;
  nominal.fx *= 1.0 + u() * focal_error;
  nominal.fy *= 1.0 + u() * focal_error;
  nominal.cx += u() * principal_point_error_px;
  nominal.cy += u() * principal_point_error_px;
  for (double* k : {&nominal.k1, &nominal.k2, &nominal.p1, &nominal.p2, &nominal.k3}) {
    *k *= 1.0 + u() * distortion_error;
  }
  return nominal;
}

Calibration NominalCameraCalibration(const SimCameraOptions& options, const PinholeRadtand& intrinsics,
                                     const Rigid3d& T_b_c_described, uint64_t seed, Calibration base) {
  RandomStream rng(seed, "camera_nominal");
  const PinholeRadtand nominal =
      PerturbedIntrinsics(intrinsics, options.nominal_focal_error, options.nominal_principal_point_error_px,
                          options.nominal_distortion_error, &rng);
  base.camera = ToIntrinsics(nominal, options.image_width, options.image_height);
  base.T_b_c = StoredTransform{T_b_c_described.t, T_b_c_described.q.normalized()};
  base.td_s = options.td_s + rng.Uniform(-1.0, 1.0) * options.nominal_td_error_s;
  return base;
}

}  // namespace freedog
