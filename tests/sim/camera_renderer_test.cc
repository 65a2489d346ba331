// The camera renderer: chessboard corners found by OpenCV in rendered images lie where the
// camera model projects them (the renderer and the model agree, distortion included), the
// scene pieces appear where they should, and the photometric effects behave as documented.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "datasets/sim/chessboard_scenario.h"
#include "datasets/sim/render/camera_renderer.h"
#include "datasets/sim/render/render_scene.h"
#include "vision/camera_model.h"
#include "vision/chessboard_detector.h"

namespace freedog {
namespace {

// RMS distance between detected corners and their true projections. OpenCV may return the
// grid of a board with an even number of squares along one side in either of two orders
// (start at either end), so the better of the direct and the reversed order is taken.
double CornerRms(const std::vector<cv::Point2f>& detected, const std::vector<Eigen::Vector2d>& truth) {
  double direct = 0.0, reversed = 0.0;
  const size_t n = truth.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d(detected[i].x, detected[i].y);
    direct += (d - truth[i]).squaredNorm();
    reversed += (d - truth[n - 1 - i]).squaredNorm();
  }
  return std::sqrt(std::min(direct, reversed) / n);
}

TEST(CameraRendererTest, ChessboardCornersAreFoundAtTheirProjections) {
  ChessboardScenarioOptions options;
  options.num_views = 12;
  options.seed = 7;
  const std::vector<Rigid3d> poses = SampleChessboardPoses(options);
  const auto t0 = std::chrono::steady_clock::now();
  const CameraRenderer renderer(options.camera, options.renderer);
  const auto t1 = std::chrono::steady_clock::now();
  EXPECT_EQ(renderer.num_invalid_subsamples(), 0);

  ChessboardGeometry board;
  board.cols = options.board_cols;
  board.rows = options.board_rows;
  board.square_size = options.square_size;
  double sum_squares = 0.0;
  int num_corners = 0;
  double render_seconds = 0.0;
  // A level camera 1 m above the ground looking along W's x axis.
  Eigen::Matrix3d R_w_c;
  R_w_c << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Rigid3d T_w_c(R_w_c, Eigen::Vector3d(0.0, 0.0, 1.0));
  for (size_t k = 0; k < poses.size(); ++k) {
    const RenderScene scene = MakeChessboardScene(options, T_w_c * poses[k]);
    PhotometricOptions photometric = options.photometric;
    photometric.noise_seed = k + 1;
    const auto r0 = std::chrono::steady_clock::now();
    const cv::Mat image = renderer.Render(scene, T_w_c, photometric);
    render_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    ASSERT_EQ(image.type(), CV_8UC3);
    ASSERT_EQ(image.cols, 640);
    std::vector<cv::Point2f> corners;
    ASSERT_TRUE(DetectChessboard(image, board, ChessboardDetectorOptions(), &corners)) << "view " << k;
    std::vector<Eigen::Vector2d> truth;
    for (const Eigen::Vector3d& p : scene.chessboards[0].Corners())
      truth.push_back(Project(options.camera, Eigen::Vector3d(poses[k] * p)));
    const double rms = CornerRms(corners, truth);
    EXPECT_LT(rms, 0.3) << "view " << k;
    sum_squares += rms * rms * truth.size();
    num_corners += static_cast<int>(truth.size());
  }
  const double rms = std::sqrt(sum_squares / num_corners);
  std::printf("corner RMS over %zu views: %.4f px; ray precomputation %.3f s; render %.1f ms per frame\n",
              poses.size(), rms, std::chrono::duration<double>(t1 - t0).count(),
              1e3 * render_seconds / poses.size());
  RecordProperty("corner_rms_px", std::to_string(rms));
  EXPECT_LT(rms, 0.3);
}

// A small pinhole camera 1 m above the ground looking straight down (C's z = -W's z), so
// that the pixel of a ground point is easy to predict.
class GroundSceneTest : public ::testing::Test {
 protected:
  GroundSceneTest() {
    camera_.fx = camera_.fy = 100.0;
    camera_.cx = 79.5;
    camera_.cy = 59.5;
    options_.image_width = 160;
    options_.image_height = 120;
    // Camera x right = W x, camera y down = -W y, camera z forward = -W z.
    Eigen::Matrix3d R_w_c;
    R_w_c << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    T_w_c_ = Rigid3d(R_w_c, Eigen::Vector3d(0.0, 0.0, 1.0));
  }

  // The rendered colour at the pixel of world point p_w.
  cv::Vec3b At(const cv::Mat& image, const Eigen::Vector3d& p_w) const {
    const Eigen::Vector2d px = Project(camera_, Eigen::Vector3d(T_w_c_.Inverse() * p_w));
    return image.at<cv::Vec3b>(static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x())));
  }

  PinholeRadtand camera_;
  CameraRendererOptions options_;
  Rigid3d T_w_c_;
};

TEST_F(GroundSceneTest, PatchesLinesAndBoxesAppearWhereTheyAre) {
  RenderScene scene;
  scene.ground.noise_amplitude = 0.0;
  scene.ambient = 1.0;  // unshaded: colours come out as given
  RenderGroundPatch patch;
  patch.polygon_xy = {{-0.5, 0.2}, {-0.2, 0.2}, {-0.2, 0.5}, {-0.5, 0.5}};
  patch.color_bgr = Eigen::Vector3d(0, 0, 200);
  scene.patches.push_back(patch);
  RenderPaintedLine line;
  line.points_xy = {{0.3, -0.5}, {0.3, 0.5}};
  line.width = 0.05;
  line.color_bgr = Eigen::Vector3d(250, 250, 250);
  scene.lines.push_back(line);
  RenderBox box;
  box.T_w_box = Rigid3d::FromTranslation(Eigen::Vector3d(-0.3, -0.3, 0.1));
  box.size = Eigen::Vector3d(0.2, 0.2, 0.2);
  box.color_bgr = Eigen::Vector3d(0, 180, 0);
  box.noise_amplitude = 0.0;
  scene.boxes.push_back(box);

  const CameraRenderer renderer(camera_, options_);
  const cv::Mat image = renderer.Render(scene, T_w_c_);
  const Eigen::Vector3d ground = scene.ground.color_bgr;
  EXPECT_EQ(At(image, {0.0, 0.0, 0.0}), cv::Vec3b(ground(0), ground(1), ground(2)));
  EXPECT_EQ(At(image, {-0.35, 0.35, 0.0}), cv::Vec3b(0, 0, 200));
  EXPECT_EQ(At(image, {0.3, 0.0, 0.0}), cv::Vec3b(250, 250, 250));
  EXPECT_EQ(At(image, {0.3 + 0.05, 0.0, 0.0}), cv::Vec3b(ground(0), ground(1), ground(2)));
  EXPECT_EQ(At(image, {-0.3, -0.3, 0.2}), cv::Vec3b(0, 180, 0));  // the box top

  // Shading: a lower ambient share darkens faces not lit head-on.
  scene.ambient = 0.5;
  scene.light_direction_w = Eigen::Vector3d(1.0, 0.0, 1.0);
  const cv::Mat shaded = renderer.Render(scene, T_w_c_);
  const double expected = ground(1) * (0.5 + 0.5 * std::sqrt(0.5));
  EXPECT_NEAR(At(shaded, {0.0, 0.0, 0.0})[1], expected, 1.0);
}

TEST_F(GroundSceneTest, PhotometricEffectsAndDeterminism) {
  RenderScene scene;  // textured ground
  const CameraRenderer renderer(camera_, options_);
  const cv::Mat linear = renderer.RenderLinear(scene, T_w_c_);
  ASSERT_EQ(linear.type(), CV_32FC3);
  const cv::Mat ideal = renderer.Render(scene, T_w_c_);

  PhotometricOptions p;
  p.gain = 0.5;
  p.white_balance_bgr = Eigen::Vector3d(1.0, 1.0, 0.5);
  const cv::Mat dark = renderer.Render(scene, T_w_c_, p);
  const cv::Vec3f l = linear.at<cv::Vec3f>(60, 80);
  EXPECT_NEAR(dark.at<cv::Vec3b>(60, 80)[0], 0.5 * l[0], 0.51);
  EXPECT_NEAR(dark.at<cv::Vec3b>(60, 80)[2], 0.25 * l[2], 0.51);

  PhotometricOptions g;
  g.gamma = 2.2;
  const cv::Mat gamma = renderer.Render(scene, T_w_c_, g);
  EXPECT_NEAR(gamma.at<cv::Vec3b>(60, 80)[1], 255.0 * std::pow(l[1] / 255.0, 1.0 / 2.2), 0.51);

  PhotometricOptions n;
  n.noise_sigma = 2.0;
  n.noise_seed = 11;
  const cv::Mat noisy_a = renderer.Render(scene, T_w_c_, n);
  const cv::Mat noisy_b = renderer.Render(scene, T_w_c_, n);
  EXPECT_EQ(cv::norm(noisy_a, noisy_b, cv::NORM_INF), 0.0);  // same seed, same image
  n.noise_seed = 12;
  EXPECT_GT(cv::norm(noisy_a, renderer.Render(scene, T_w_c_, n), cv::NORM_INF), 0.0);
  cv::Mat diff;
  cv::Mat(noisy_a).convertTo(diff, CV_64FC3);
  cv::Mat ideal64;
  ideal.convertTo(ideal64, CV_64FC3);
  cv::Scalar mean, stddev;
  cv::meanStdDev(cv::Mat(diff - ideal64).reshape(1), mean, stddev);
  EXPECT_NEAR(stddev[0], 2.0, 0.2);
}

TEST(CameraRendererOptionsTest, InvalidInputIsRejected) {
  std::string error;
  CameraRendererOptions options;
  EXPECT_TRUE(options.IsValid(&error));
  options.supersampling = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_FALSE(error.empty());
  PhotometricOptions p;
  EXPECT_TRUE(p.IsValid(&error));
  p.gamma = 0.0;
  EXPECT_FALSE(p.IsValid(&error));
  PinholeRadtand camera;  // zero focal length
  EXPECT_THROW(CameraRenderer(camera, CameraRendererOptions()), std::invalid_argument);
  RenderScene scene;
  scene.ambient = 2.0;
  EXPECT_FALSE(scene.IsValid(&error));
}

}  // namespace
}  // namespace freedog
