// AprilTags (tag36h11, tagStandard41h12) rendered into a scene from the families' own codes
// (libapriltag's apriltag_to_image) and detected through the common marker interface: ids,
// corner order (top-left first, as the pattern is printed) and corner accuracy.
#include <cmath>

#include <gtest/gtest.h>

#include "datasets/sim/chessboard_scenario.h"
#include "datasets/sim/marker_scenario.h"
#include "datasets/sim/render/camera_renderer.h"
#include "kinematics/rotation.h"
#include "vision/apriltag_detector.h"

namespace freedog {
namespace {

void CheckFamily(AprilTagFamily family, const std::vector<int>& ids) {
  const PinholeRadtand camera = DefaultChessboardScenarioCamera();
  const CameraRenderer renderer(camera);
  const int border_cells = AprilTagBorderWidthCells(family);
  AprilTagDetectorOptions options;
  options.family = family;
  options.tag_size = 0.08;
  const AprilTagDetector detector(options);
  const double cell = options.tag_size / border_cells;
  double sum_sq = 0.0;
  int corners = 0;
  for (size_t k = 0; k < ids.size(); ++k) {
    // Camera at the origin looking along +y of W; tag 0.5 m ahead, facing the camera, tilted.
    const Rigid3d T_w_c(Eigen::Matrix3d((Eigen::Matrix3d() << 1, 0, 0, 0, 0, 1, 0, -1, 0).finished()),
                        Eigen::Vector3d(0, 0, 0.5));
    const Eigen::Matrix3d R_w_tag_upright = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();
    const double tilt = 0.3 * (static_cast<double>(k) - 1.0);
    const Rigid3d T_w_tag(
        Eigen::Matrix3d(R_w_tag_upright * ExpSO3<double>(Eigen::Vector3d(0.4 * tilt, tilt, 0.2 * k))),
        Eigen::Vector3d(0.03 * k, 0.5, 0.5 + 0.02 * k));
    RenderScene scene;
    scene.plates.push_back(MakeCellPatternPlate(AprilTagCells(family, ids[k]), cell, T_w_tag, 0.01));
    PhotometricOptions photometric;
    photometric.noise_sigma = 1.0;
    photometric.noise_seed = 7 + k;
    const cv::Mat image = renderer.Render(scene, T_w_c, photometric);
    const std::vector<MarkerDetection> detections = detector.Detect(image);
    ASSERT_EQ(detections.size(), 1u) << AprilTagFamilyName(family) << " id " << ids[k];
    const MarkerDetection& d = detections[0];
    EXPECT_EQ(d.id, ids[k]);
    EXPECT_EQ(d.family, AprilTagFamilyName(family));
    ASSERT_EQ(d.corners.size(), 4u);
    const Rigid3d T_c_tag = T_w_c.Inverse() * T_w_tag;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d truth = Project(camera, Eigen::Vector3d(T_c_tag * d.corners_marker[i]));
      const double e = (truth - Eigen::Vector2d(d.corners[i].x, d.corners[i].y)).norm();
      EXPECT_LT(e, 1.0) << "corner " << i;
      sum_sq += e * e;
      ++corners;
    }
  }
  const double rms = std::sqrt(sum_sq / corners);
  std::printf("%s: corner RMS %.3f px over %d corners\n", AprilTagFamilyName(family).c_str(), rms, corners);
  EXPECT_LT(rms, 0.5);
}

TEST(AprilTagRender, Tag36h11) { CheckFamily(AprilTagFamily::kTag36h11, {0, 17, 586}); }
TEST(AprilTagRender, TagStandard41h12) { CheckFamily(AprilTagFamily::kTagStandard41h12, {3, 1000, 2114}); }

}  // namespace
}  // namespace freedog
