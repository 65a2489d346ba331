#include "datasets/sim/sim_camera_options.h"

#include <cmath>

namespace freedog {

bool SimCameraOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "SimCameraOptions: " + what;
    return false;
  };
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0 || rate_hz > 200.0)
    return fail("camera.rate must be in (0, 200]");
  if (image_width < 16 || image_height < 12 || image_width > 4096 || image_height > 4096)
    return fail("camera.width/height must be in [16, 4096] x [12, 4096]");
  if (supersampling < 1 || supersampling > 8) return fail("camera.supersampling must be in [1, 8]");
  if (!std::isfinite(td_s) || std::abs(td_s) > 1.0) return fail("camera.td must be in [-1, 1] s");
  if (!finite_nonneg(stamp_jitter_sigma_s) || stamp_jitter_sigma_s > 0.02)
    return fail("camera.jitter must be in [0, 0.02] s");
  if (!finite_nonneg(delivery_delay_s) || delivery_delay_s > 1.0)
    return fail("camera.delivery_delay must be in [0, 1] s");
  if (!finite_nonneg(stale_rate_hz) || stale_rate_hz > rate_hz)
    return fail("camera.stale_rate must be in [0, camera.rate]");
  if (!finite_nonneg(stale_min_age_s) || !(stale_max_age_s >= stale_min_age_s) || stale_max_age_s > 10.0)
    return fail("camera.stale_min_age / stale_max_age must satisfy 0 <= min <= max <= 10 s");
  if (!finite_nonneg(late_rate_hz) || late_rate_hz > rate_hz)
    return fail("camera.late_rate must be in [0, camera.rate]");
  if (!finite_nonneg(late_delay_s) || late_delay_s > 2.0)
    return fail("camera.late_delay must be in [0, 2] s");
  if (!finite_nonneg(noise_sigma) || !(gamma > 0.0) || !std::isfinite(gamma))
    return fail("camera.noise must be >= 0 and camera.gamma > 0");
  if (!finite_nonneg(nominal_focal_error) || nominal_focal_error >= 0.5 ||
      !finite_nonneg(nominal_principal_point_error_px) || !finite_nonneg(nominal_distortion_error) ||
      !finite_nonneg(nominal_td_error_s)) {
    return fail("nominal calibration errors must be >= 0 (focal error below 0.5)");
  }
  if (!finite_nonneg(mount_translation_error_m) || mount_translation_error_m > 0.05 ||
      !finite_nonneg(mount_rotation_error_rad) || mount_rotation_error_rad > 0.5) {
    return fail(
        "camera.mount_translation_error must be in [0, 0.05] m, camera.mount_rotation_error in [0, 0.5] rad");
  }
  if (!mount_offset_m.allFinite() || mount_offset_m.cwiseAbs().maxCoeff() > 0.05 ||
      !mount_offset_rad.allFinite() || mount_offset_rad.norm() > 0.5) {
    return fail("camera.mount_dx/dy/dz must be within 0.05 m and the rotation mount_rx/ry/rz within 0.5 rad");
  }
  return true;
}

std::vector<std::string> CameraPresetNames() { return {"none", "usb", "firewire"}; }

bool CameraPreset(const std::string& name, SimCameraOptions* options) {
  SimCameraOptions o;
  if (name == "usb") {
    // Logitech USB camera of the Mobot race and §5.2.3: 15 fps, 60 ms behind the state
    // stream; stamped by gettimeofday() in user space, so a few ms of jitter.
    o.rate_hz = 15.0;
    o.td_s = -0.060;
    o.stamp_jitter_sigma_s = 0.003;
    o.stale_rate_hz = 0.0;
  } else if (name == "firewire") {
    // Firewire camera of §5.2.3: 30 fps, 30 ms ahead; kernel DMA stamps with microsecond
    // jitter, but its driver re-delivered old frames now and then (rare: one every 20 s).
    o.rate_hz = 30.0;
    o.td_s = 0.030;
    o.stamp_jitter_sigma_s = 0.0002;
    o.stale_rate_hz = 0.05;
  } else {
    return false;
  }
  *options = o;
  return true;
}

}  // namespace freedog
