#ifndef FREEDOG_DATASETS_SIM_SIM_CAMERA_OPTIONS_H_
#define FREEDOG_DATASETS_SIM_SIM_CAMERA_OPTIONS_H_

#include <string>

#include <Eigen/Core>
#include <vector>

namespace freedog {

// The body-mounted camera in the loop (§5.2): frame rate, image size, the time offset
// between its stamps and the state stream, stamp jitter, the re-delivery fault of §5.2.3
// and how far the nominal calibration (calibration.yaml) is from the truth
// (truth/calibration.yaml). Time convention: t_true = t_stamp + td_s (docs/architecture.md), so
// a camera whose images are stamped 60 ms after their exposure has td_s = -0.060.
// The presets are the thesis's two cameras (§5.2.3, docs/littledog.md): "usb" (15 fps,
// td = -60 ms) and "firewire" (30 fps, td = +30 ms, the one whose driver re-delivered old
// frames). Both are 640x480.
struct SimCameraOptions {
  // Frames per second; exposures at k / rate_hz from t = 0.
  double rate_hz = 30.0;
  // Image size [px]; the intrinsics (DefaultChessboardScenarioCamera, a 640x480 lens) are
  // scaled to it, so a small image is the same lens on a coarser sensor.
  int image_width = 640;
  int image_height = 480;
  // Renderer subsamples per pixel and axis (CameraRendererOptions::supersampling). 1 keeps
  // the in-loop camera cheap; the chessboard scenarios (sway_latency, wiggle_extrinsic)
  // use 2 for anti-aliased corners at 4x the cost.
  int supersampling = 1;
  // True time offset [s]: stamp = exposure - td_s (+ jitter).
  double td_s = 0.030;
  // Gaussian jitter of the stamps [s] (host scheduling, §5.2.3; the Firewire kernel stamp is
  // far better than a USB gettimeofday, hence the presets' different values).
  double stamp_jitter_sigma_s = 0.002;
  // The host receives a frame this long after the later of its exposure and its stamp [s].
  double delivery_delay_s = 0.005;
  // Driver fault of §5.2.3: rate of re-deliveries of an old frame with its old stamp [1/s]
  // (0 = off). Each fresh frame is followed, with probability stale_rate_hz / rate_hz, by a
  // re-delivery of a frame between stale_min_age_s and stale_max_age_s old.
  double stale_rate_hz = 0.0;
  double stale_min_age_s = 0.1;
  double stale_max_age_s = 1.0;  // "duplicate frames up to as old as one second"
  // Late delivery (a bus or scheduler stall): rate of fresh frames handed over late_delay_s
  // after their due arrival, so later frames overtake them [1/s] (0 = off).
  double late_rate_hz = 0.0;
  double late_delay_s = 0.2;
  // Sensor noise [8-bit grey levels] and display gamma of the images (PhotometricOptions).
  double noise_sigma = 1.5;
  double gamma = 1.0;
  // Nominal calibration (calibration.yaml) = truth perturbed by uniform errors of at most:
  double nominal_focal_error = 0.02;              // relative, on fx and fy
  double nominal_principal_point_error_px = 5.0;  // on cx and cy
  double nominal_distortion_error = 0.2;          // relative, on the coefficients
  double nominal_td_error_s = 0.02;               // on td_s
  // The camera as mounted (§5.2.2: taken off and put back, the mount is only known to a few
  // mm and degrees): the true T_b_c is the robot description's, moved by a per-seed draw
  // uniform within these bounds per axis (stream "camera_mount") plus the fixed offset
  // below. calibration.yaml states the description's T_b_c, so its error is exactly the
  // mount's. The translation is in B's axes, t_true = t + dt; the rotation turns the camera
  // about its own axes, R_true = R Exp(dr).
  double mount_translation_error_m = 0.005;
  double mount_rotation_error_rad = 0.035;                     // 2 degrees
  Eigen::Vector3d mount_offset_m = Eigen::Vector3d::Zero();    // dt added to the draw [m]
  Eigen::Vector3d mount_offset_rad = Eigen::Vector3d::Zero();  // dr added to the draw [rad]

  bool IsValid(std::string* error) const;
};

// Names of the camera presets, "none" first (no camera).
std::vector<std::string> CameraPresetNames();
// The preset's options; false for an unknown name (or "none", which has none).
bool CameraPreset(const std::string& name, SimCameraOptions* options);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_SIM_CAMERA_OPTIONS_H_
