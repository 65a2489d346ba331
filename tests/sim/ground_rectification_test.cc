// Ground rectification and mosaic (§5.3.1) on rendered frames: red no-step patches of known
// position painted on the textured ground around 1 m range must appear in the overhead view
// where they are, within one 1 cm cell; the visible-ground outline must contain them; two
// views blended into the mosaic keep them in place.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "datasets/sim/chessboard_scenario.h"
#include "datasets/sim/render/camera_renderer.h"
#include "kinematics/rotation.h"
#include "vision/ground_mosaic.h"
#include "vision/ground_rectification.h"

namespace freedog {
namespace {

// Camera 0.3 m above the ground at (x0, y0), looking along +x of W, pitched down by `pitch`.
Rigid3d Camera(double x0, double y0, double yaw, double pitch) {
  Eigen::Matrix3d R_forward;  // C's z along W's x, C's x along -y, C's y along -z
  R_forward << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d R =
      ExpSO3<double>(Eigen::Vector3d(0, 0, yaw)) * R_forward * ExpSO3<double>(Eigen::Vector3d(-pitch, 0, 0));
  return Rigid3d(R, Eigen::Vector3d(x0, y0, 0.3));
}

std::vector<Eigen::Vector2d> PatchCentres() {
  // Off the cell grid, so that a centroid is not exact by symmetry.
  return {{0.9137, -0.2471}, {1.0032, 0.0064}, {1.1058, 0.2519}, {0.8083, 0.1526}, {1.2045, -0.0962}};
}

RenderScene Scene() {
  RenderScene scene;
  for (const Eigen::Vector2d& c : PatchCentres()) {
    RenderGroundPatch patch;
    const double h = 0.04;  // 8 cm squares
    patch.polygon_xy = {c + Eigen::Vector2d(-h, -h), c + Eigen::Vector2d(h, -h), c + Eigen::Vector2d(h, h),
                        c + Eigen::Vector2d(-h, h)};
    scene.patches.push_back(patch);
  }
  return scene;
}

GroundRectificationOptions Grid() {
  GroundRectificationOptions o;
  o.resolution = 0.01;
  o.min_xy = Eigen::Vector2d(0.3, -0.7);
  o.max_xy = Eigen::Vector2d(1.7, 0.7);
  return o;
}

// Centroids [m] of the red regions of an overhead image.
std::vector<Eigen::Vector2d> RedCentroids(const cv::Mat& bgr, const GroundRectificationOptions& grid) {
  cv::Mat red(bgr.size(), CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < bgr.rows; ++r) {
    for (int c = 0; c < bgr.cols; ++c) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, c);
      if (p[2] > 1.8 * p[1] && p[2] > 1.8 * p[0] && p[2] > 60) red.at<uint8_t>(r, c) = 255;
    }
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(red, labels, stats, centroids);
  std::vector<Eigen::Vector2d> out;
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) < 20) continue;
    // Column/row centroid -> W (cell centres at +0.5).
    out.push_back(grid.CellCenter(0, 0) + Eigen::Vector2d(centroids.at<double>(i, 0) * grid.resolution,
                                                          -centroids.at<double>(i, 1) * grid.resolution));
  }
  return out;
}

double NearestDistance(const std::vector<Eigen::Vector2d>& found, const Eigen::Vector2d& truth) {
  double best = 1e9;
  for (const Eigen::Vector2d& f : found) best = std::min(best, (f - truth).norm());
  return best;
}

TEST(GroundRectificationRender, PatchesLandWithinOneCellAtOneMetre) {
  const PinholeRadtand camera = DefaultChessboardScenarioCamera();
  const CameraRenderer renderer(camera);
  const RenderScene scene = Scene();
  const Rigid3d T_w_c = Camera(0.0, 0.0, 0.0, 0.35);
  PhotometricOptions photometric;
  photometric.noise_sigma = 1.0;
  const cv::Mat image = renderer.Render(scene, T_w_c, photometric);
  const GroundRectificationOptions grid = Grid();
  const OverheadImage overhead = RectifyGround(image, camera, T_w_c, grid);
  ASSERT_EQ(overhead.bgr.rows, 140);
  ASSERT_EQ(overhead.bgr.cols, 140);
  const std::vector<Eigen::Vector2d> found = RedCentroids(overhead.bgr, grid);
  ASSERT_EQ(found.size(), PatchCentres().size());
  std::vector<cv::Point2f> outline;
  for (const Eigen::Vector2d& p : VisibleGroundPolygon(camera, image.size(), T_w_c, grid)) {
    outline.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  double worst = 0.0;
  for (const Eigen::Vector2d& truth : PatchCentres()) {
    const double e = NearestDistance(found, truth);
    worst = std::max(worst, e);
    EXPECT_LE(e, grid.resolution) << "patch at " << truth.transpose() << " range "
                                  << (Eigen::Vector3d(truth.x(), truth.y(), 0) - T_w_c.t).norm();
    EXPECT_GT(cv::pointPolygonTest(
                  outline, cv::Point2f(static_cast<float>(truth.x()), static_cast<float>(truth.y())), false),
              0);
  }
  std::printf("rectified patch centres at 0.85-1.25 m range: worst error %.2f mm (cell %.0f mm)\n",
              1e3 * worst, 1e3 * grid.resolution);
  // Behind the camera and beyond max_range nothing is valid.
  EXPECT_EQ(overhead.valid.at<uint8_t>(0, 0), 0);

  // A second view from elsewhere, blended into the mosaic: the patches stay in place.
  GroundMosaicOptions mosaic_options;
  mosaic_options.grid = grid;
  GroundMosaic mosaic(mosaic_options);
  mosaic.Add(overhead, 0.0);
  const Rigid3d T_w_c2 = Camera(0.15, 0.1, -0.2, 0.45);
  mosaic.Add(RectifyGround(renderer.Render(scene, T_w_c2, photometric), camera, T_w_c2, grid), 0.5);
  const std::vector<Eigen::Vector2d> blended = RedCentroids(mosaic.image(), grid);
  for (const Eigen::Vector2d& truth : PatchCentres())
    EXPECT_LE(NearestDistance(blended, truth), grid.resolution);
  EXPECT_GT(mosaic.confidence().at<float>(70, 70), 0.0f);
  EXPECT_EQ(mosaic.confidence().at<float>(0, 0), 0.0f);
}

TEST(GroundRectification, BadInput) {
  const PinholeRadtand camera = DefaultChessboardScenarioCamera();
  EXPECT_THROW(RectifyGround(cv::Mat(), camera, Rigid3d(), Grid()), std::invalid_argument);
  EXPECT_THROW(RectifyGround(cv::Mat(10, 10, CV_8UC1), camera, Rigid3d(), Grid()), std::invalid_argument);
  GroundRectificationOptions bad = Grid();
  bad.resolution = 0.0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_TRUE(VisibleGroundPolygon(camera, cv::Size(640, 480),
                                   Rigid3d::FromTranslation(Eigen::Vector3d(0, 0, -1)), Grid())
                  .empty());
  GroundMosaic mosaic(GroundMosaicOptions{});
  OverheadImage wrong;
  wrong.bgr = cv::Mat::zeros(3, 3, CV_8UC3);
  EXPECT_THROW(mosaic.Add(wrong, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace freedog
