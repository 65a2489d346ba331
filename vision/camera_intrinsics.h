// A camera's intrinsics as calibration files state them: image size, pinhole and the
// plumb_bob distortion coefficients (k1 k2 p1 p2 [k3]), OpenCV-compatible. The camera model
// (camera_model.h) converts them to its parameter form; datasets/calibration.h reads and
// writes them in calibration.yaml.
#ifndef FREEDOG_VISION_CAMERA_INTRINSICS_H_
#define FREEDOG_VISION_CAMERA_INTRINSICS_H_

#include <vector>

#include <Eigen/Core>

namespace freedog {

// Pinhole + plumb_bob (k1 k2 p1 p2 [k3]) intrinsics, OpenCV-compatible.
struct CameraIntrinsics {
  int image_width = 0;
  int image_height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  std::vector<double> distortion;  // k1 k2 p1 p2 [k3]: 4 or 5 values

  // The OpenCV camera matrix [fx 0 cx; 0 fy cy; 0 0 1].
  Eigen::Matrix3d CameraMatrix() const {
    Eigen::Matrix3d K;
    K << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
    return K;
  }
};

}  // namespace freedog

#endif  // FREEDOG_VISION_CAMERA_INTRINSICS_H_
