// Marker pose at 1 m (§5.4.2) from rendered coloured-band markers: detection (§5.4.1) then PnP
// over all 12 corners, scored against the rendered truth. Target: median error <= 5 mm and
// <= 1 degree.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "datasets/random_stream.h"
#include "datasets/sim/chessboard_scenario.h"
#include "datasets/sim/marker_scenario.h"
#include "datasets/sim/render/camera_renderer.h"
#include "kinematics/rotation.h"
#include "vision/color_band_detector.h"
#include "vision/marker_pose.h"

namespace freedog {
namespace {

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

TEST(MarkerPoseRender, OneMetreMedianErrors) {
  const PinholeRadtand camera = DefaultChessboardScenarioCamera();
  const CameraRenderer renderer(camera);
  const ColorBandMarkerLibrary library = DefaultMarkerBoxesLibrary();
  const ColorBandDetector detector(library, {}, camera);
  RandomStream random(11, "marker_pose_render");
  // Camera at 0.5 m height looking along +y of W (x right, y down = -z of W).
  const Rigid3d T_w_c(Eigen::Matrix3d((Eigen::Matrix3d() << 1, 0, 0, 0, 0, 1, 0, -1, 0).finished()),
                      Eigen::Vector3d(0, 0, 0.5));
  // Marker upright facing the camera: x of M along x of W, y up, z towards the camera.
  const Eigen::Matrix3d R_w_m0 = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();
  std::vector<double> translation_errors, rotation_errors;
  for (int k = 0; k < 12; ++k) {
    const ColorBandMarker& marker = library.markers[k % library.markers.size()];
    const double azimuth = random.Uniform(0.0, 2.0 * M_PI), tilt = random.Uniform(0.0, 0.7);
    const Eigen::Matrix3d R_w_m =
        R_w_m0 * ExpSO3<double>(Eigen::Vector3d(tilt * std::cos(azimuth), tilt * std::sin(azimuth),
                                                random.Uniform(-0.4, 0.4)));
    const Eigen::Vector3d direction(random.Uniform(-0.25, 0.25), 1.0, random.Uniform(-0.2, 0.2));
    const Rigid3d T_w_m(R_w_m, Eigen::Vector3d(T_w_c.t + direction.normalized()));  // 1 m from the camera
    RenderScene scene;
    scene.ground.height = -0.5;
    scene.plates.push_back(MakeColorBandPlate(marker, T_w_m));
    PhotometricOptions photometric;
    photometric.noise_sigma = 1.5;
    photometric.noise_seed = 100 + k;
    photometric.gain = random.Uniform(0.7, 1.3);
    const cv::Mat image = renderer.Render(scene, T_w_c, photometric);
    const std::vector<MarkerDetection> detections = detector.Detect(image);
    ASSERT_EQ(detections.size(), 1u) << "view " << k;
    const MarkerPose pose = EstimateMarkerPose(detections[0], camera);
    ASSERT_TRUE(pose.ok) << pose.message;
    const Rigid3d T_c_m = T_w_c.Inverse() * T_w_m;
    translation_errors.push_back((pose.T_c_marker.t - T_c_m.t).norm());
    rotation_errors.push_back(pose.T_c_marker.q.angularDistance(T_c_m.q));
    EXPECT_LT(pose.rms_reprojection_px, 0.5);
    // The covariance is positive definite, and the marker origin's position sigma (the
    // left perturbation moves it by rho + phi x t) is at the millimetre level.
    EXPECT_GT(pose.covariance.determinant(), 0.0);
    Eigen::Matrix<double, 3, 6> J_t;
    J_t << Eigen::Matrix3d::Identity(), -Hat<double>(pose.T_c_marker.t);
    const Eigen::Matrix3d cov_t = J_t * pose.covariance * J_t.transpose();
    EXPECT_LT(std::sqrt(cov_t.trace()), 0.005);
  }
  const double median_t = Median(translation_errors), median_r = Median(rotation_errors);
  std::printf("marker pose at 1 m over %zu views: median error %.2f mm (max %.2f), %.3f deg (max %.3f)\n",
              translation_errors.size(), 1e3 * median_t,
              1e3 * *std::max_element(translation_errors.begin(), translation_errors.end()),
              median_r * 180.0 / M_PI,
              *std::max_element(rotation_errors.begin(), rotation_errors.end()) * 180.0 / M_PI);
  EXPECT_LE(median_t, 0.005);
  EXPECT_LE(median_r, M_PI / 180.0);
}

}  // namespace
}  // namespace freedog
