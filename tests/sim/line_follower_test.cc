// Line following (§3.3) on rendered frames: a white line painted on the textured ground at
// varying lateral offsets and headings, seen by a forward-looking camera under slowly
// drifting exposure. The detected offset must correlate with the true lateral offset of the line at
// the band's look-ahead distance (target >= 0.95), and steer towards it.
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "datasets/random_stream.h"
#include "datasets/sim/chessboard_scenario.h"
#include "datasets/sim/render/camera_renderer.h"
#include "kinematics/rotation.h"
#include "vision/line_follower.h"

namespace freedog {
namespace {

double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma), sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

TEST(LineFollowerRender, OffsetCorrelatesWithTruth) {
  PinholeRadtand camera = DefaultChessboardScenarioCamera();
  camera.fx /= 2, camera.fy /= 2, camera.cx = (camera.cx + 0.5) / 2 - 0.5,
                                  camera.cy = (camera.cy + 0.5) / 2 - 0.5;
  CameraRendererOptions render_options;
  render_options.image_width = 320;
  render_options.image_height = 240;
  render_options.supersampling = 2;
  const CameraRenderer renderer(camera, render_options);
  // Camera 0.2 m above the ground looking along +x of W, pitched down by 0.5 rad.
  Eigen::Matrix3d R_forward;
  R_forward << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Rigid3d T_w_c(Eigen::Matrix3d(R_forward * ExpSO3<double>(Eigen::Vector3d(-0.5, 0, 0))),
                      Eigen::Vector3d(0, 0, 0.2));
  LineFollowerOptions options;
  LineFollower follower(options);
  // Where the band's centre row looks at on the ground (the look-ahead distance).
  Eigen::Vector3d ray;
  ASSERT_TRUE(
      Unproject(camera, Eigen::Vector2d(camera.cx, options.band_center * render_options.image_height), &ray));
  const Eigen::Vector3d d_w = T_w_c.Rotation() * ray;
  const double look_ahead = T_w_c.t.z() / -d_w.z() * d_w.x();
  RandomStream random(5, "line_follower");
  std::vector<double> truth, measured;
  int wrong_sign = 0;
  for (int k = 0; k < 24; ++k) {
    const double y0 = random.Uniform(-0.08, 0.08), heading = random.Uniform(-0.2, 0.2);
    RenderScene scene;
    RenderPaintedLine line;
    line.width = 0.02;
    line.points_xy = {Eigen::Vector2d(-1.0, y0 - std::tan(heading)),
                      Eigen::Vector2d(3.0, y0 + 3.0 * std::tan(heading))};
    scene.lines.push_back(line);
    PhotometricOptions photometric;
    photometric.noise_sigma = 1.5;
    photometric.noise_seed = 50 + k;
    // Auto-exposure drifts slowly; the threshold follows through the frame history.
    photometric.gain = 1.0 + 0.15 * std::sin(0.4 * k);
    const LineObservation obs = follower.Process(renderer.Render(scene, T_w_c, photometric));
    ASSERT_TRUE(obs.found) << "frame " << k << ": " << obs.pixels << " pixels above " << obs.threshold;
    // Lateral position of the line at the look-ahead distance, to the camera's right (-y).
    const double right = -(y0 + look_ahead * std::tan(heading));
    truth.push_back(right);
    measured.push_back(obs.offset_px);
    if (std::abs(right) > 0.02 && (obs.steering > 0) == (right > 0)) ++wrong_sign;
  }
  const double r = Correlation(truth, measured);
  std::printf("line following: correlation %.4f over %zu frames (look-ahead %.2f m)\n", r, truth.size(),
              look_ahead);
  EXPECT_GE(r, 0.95);
  EXPECT_EQ(wrong_sign, 0);  // line on the right -> steer right (negative)
}

TEST(LineFollower, NoLineAndBadInput) {
  LineFollower follower;
  const cv::Mat plain(240, 320, CV_8UC1, cv::Scalar(100));
  EXPECT_FALSE(follower.Process(plain).found);
  EXPECT_THROW(follower.Process(cv::Mat()), std::invalid_argument);
  LineFollowerOptions bad;
  bad.band_center = 0.99;
  EXPECT_THROW(LineFollower{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace freedog
