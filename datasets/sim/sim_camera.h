#ifndef FREEDOG_DATASETS_SIM_SIM_CAMERA_H_
#define FREEDOG_DATASETS_SIM_SIM_CAMERA_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datasets/dataset.h"
#include "datasets/random_stream.h"
#include "datasets/sim/camera_frame_schedule.h"
#include "datasets/sim/render/camera_renderer.h"
#include "datasets/sim/render/render_scene.h"
#include "datasets/sim/sim_camera_options.h"
#include "kinematics/rigid_transform.h"
#include "vision/camera_model.h"

namespace freedog {

// The camera in the simulation loop: renders every fresh frame of ScheduleCameraFrames from
// the body pose at its true exposure time, then lists all rows (re-deliveries included) in
// arrival order. Images stay in memory or go to PNG files in frame_dir as they are made.
class SimCamera {
 public:
  // T_b_c, intrinsics: the truth. Throws std::invalid_argument for invalid options.
  SimCamera(const SimCameraOptions& options, const PinholeRadtand& intrinsics, const Rigid3d& T_b_c,
            RenderScene scene, double duration_s, uint64_t seed, const std::string& frame_dir);

  // Renders the frames exposed in (t0, t1] from the body pose, interpolated linearly in
  // position and by slerp in orientation between (p0, q0) at t0 and (p1, q1) at t1 [ns].
  void Capture(int64_t t0_ns, const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0, int64_t t1_ns,
               const Eigen::Vector3d& p1, const Eigen::Quaterniond& q1);
  // Appends cam0's rows (with t_arrival_ns) and images to `dataset`.
  void Finish(Dataset* dataset) const;

  int num_rows() const { return static_cast<int>(schedule_.size()); }
  int num_stale() const;
  int num_rendered() const { return next_; }
  // Wall time spent rendering, and encoding PNG files into frame_dir [s].
  double render_time_s() const { return render_time_s_; }
  double write_time_s() const { return write_time_s_; }

  // The camera of the simulator: DefaultChessboardScenarioCamera's lens on an image of
  // width x height pixels (focal lengths and principal point scaled, distortion unchanged).
  static PinholeRadtand IntrinsicsFor(int width, int height);

 private:
  SimCameraOptions options_;
  Rigid3d T_b_c_;
  RenderScene scene_;
  uint64_t seed_;
  std::string frame_dir_;
  std::unique_ptr<CameraRenderer> renderer_;
  std::vector<CameraFrameTiming> schedule_;
  std::vector<int> fresh_rows_;     // schedule_ rows of the fresh frames, by source index
  std::vector<FrameImage> images_;  // by source index
  int next_ = 0;                    // next fresh frame to render
  double render_time_s_ = 0.0;
  double write_time_s_ = 0.0;
};

// Intrinsics as a nominal calibration states them: fx, fy scaled by 1 + U(-1, 1) *
// focal_error, cx, cy shifted by U(-1, 1) * principal_point_error_px, each distortion
// coefficient scaled by 1 + U(-1, 1) * distortion_error, drawn from `rng` in that order.
PinholeRadtand PerturbedIntrinsics(const PinholeRadtand& intrinsics, double focal_error,
                                   double principal_point_error_px, double distortion_error,
                                   RandomStream* rng);

// The nominal calibration of calibration.yaml: the true intrinsics and td perturbed by
// uniform errors within the bounds of `options` (stream "camera_nominal" of `seed`), and the
// described mount T_b_c_described (the robot description's, not the true one).
Calibration NominalCameraCalibration(const SimCameraOptions& options, const PinholeRadtand& intrinsics,
                                     const Rigid3d& T_b_c_described, uint64_t seed, Calibration base);

// The camera as mounted on this seed's robot: T_b_c_described moved by the mount draw and
// offset of `options` (SimCameraOptions::mount_*; stream "camera_mount" of `seed`).
Rigid3d TrueCameraMount(const Rigid3d& T_b_c_described, const SimCameraOptions& options, uint64_t seed);

// The same fields from the truth.
Calibration TrueCameraCalibration(const SimCameraOptions& options, const PinholeRadtand& intrinsics,
                                  const Rigid3d& T_b_c, Calibration base);

// File name of fresh frame `index` in cam0/.
std::string CameraFrameFileName(int index);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_SIM_CAMERA_H_
