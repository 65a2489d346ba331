// The camera model against OpenCV (cv::projectPoints, cv::undistortPoints) on random cameras
// and points, its analytic Jacobians against central differences and ceres::Jet.
#include <random>
#include <vector>

#include <ceres/jet.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "vision/camera_model.h"

namespace freedog {
namespace {

// A random camera; `strong` gives barrel distortion like a wide-angle lens (the thesis'
// varifocal lens, §5.2.2) with a k3 term.
PinholeRadtand RandomCamera(std::mt19937_64* rng, bool strong) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PinholeRadtand c;
  c.fx = 500.0 + 50.0 * u(*rng);
  c.fy = c.fx * (1.0 + 0.02 * u(*rng));
  c.cx = 320.0 + 10.0 * u(*rng);
  c.cy = 240.0 + 10.0 * u(*rng);
  if (strong) {
    c.k1 = -0.35 + 0.05 * u(*rng);
    c.k2 = 0.15 + 0.05 * u(*rng);
    c.k3 = -0.02 + 0.01 * u(*rng);
  } else {
    c.k1 = 0.1 * u(*rng);
    c.k2 = 0.02 * u(*rng);
  }
  c.p1 = 0.002 * u(*rng);
  c.p2 = 0.002 * u(*rng);
  return c;
}

// Random points in front of the camera whose undistorted image lies within a 640x480 field
// (normalised radius up to ~0.8, the image corners of the cameras above).
std::vector<Eigen::Vector3d> RandomPoints(std::mt19937_64* rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    const double z = 0.5 + 2.0 * (u(*rng) + 1.0);
    points.emplace_back(0.62 * u(*rng) * z, 0.47 * u(*rng) * z, z);
  }
  return points;
}

TEST(CameraModelTest, ProjectAgreesWithOpenCv) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const PinholeRadtand camera = RandomCamera(&rng, trial % 2 == 1);
    const std::vector<Eigen::Vector3d> points = RandomPoints(&rng, 200);
    std::vector<cv::Point3d> cv_points;
    for (const Eigen::Vector3d& p : points) cv_points.emplace_back(p.x(), p.y(), p.z());
    std::vector<cv::Point2d> cv_pixels;
    cv::projectPoints(cv_points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), CameraMatrix(camera),
                      DistortionCoefficients(camera), cv_pixels);
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d pixel = Project(camera, points[i]);
      EXPECT_NEAR(pixel.x(), cv_pixels[i].x, 1e-9);
      EXPECT_NEAR(pixel.y(), cv_pixels[i].y, 1e-9);
    }
  }
}

TEST(CameraModelTest, UnprojectInvertsProjectAndAgreesWithOpenCv) {
  std::mt19937_64 rng(2);
  // cv::undistortPoints iterates a fixed point; give it enough iterations to converge.
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 1000, 1e-16);
  for (int trial = 0; trial < 20; ++trial) {
    const PinholeRadtand camera = RandomCamera(&rng, trial % 2 == 1);
    const std::vector<Eigen::Vector3d> points = RandomPoints(&rng, 200);
    std::vector<cv::Point2d> pixels;
    for (const Eigen::Vector3d& p : points) {
      const Eigen::Vector2d px = Project(camera, p);
      pixels.emplace_back(px.x(), px.y());
    }
    std::vector<cv::Point2d> cv_xy;
    cv::undistortPoints(pixels, cv_xy, CameraMatrix(camera), DistortionCoefficients(camera), cv::noArray(),
                        cv::noArray(), criteria);
    for (size_t i = 0; i < points.size(); ++i) {
      Eigen::Vector3d ray;
      ASSERT_TRUE(Unproject(camera, Eigen::Vector2d(pixels[i].x, pixels[i].y), &ray));
      const Eigen::Vector2d truth = points[i].head<2>() / points[i].z();
      EXPECT_NEAR(ray.x(), truth.x(), 1e-9);
      EXPECT_NEAR(ray.y(), truth.y(), 1e-9);
      EXPECT_NEAR(ray.x(), cv_xy[i].x, 1e-9);
      EXPECT_NEAR(ray.y(), cv_xy[i].y, 1e-9);
    }
  }
}

TEST(CameraModelTest, UndistortReportsFailureBeyondTheFold) {
  // k1 = -0.5: r_d = r (1 - 0.5 r^2) peaks at r = 0.816 (r_d = 0.544); larger distorted
  // radii have no preimage and must be reported, not answered.
  PinholeRadtand camera;
  camera.fx = camera.fy = 500.0;
  camera.cx = 320.0, camera.cy = 240.0;
  camera.k1 = -0.5;
  EXPECT_TRUE(Undistort(camera, Eigen::Vector2d(0.5, 0.0)).converged);
  const UndistortResult beyond = Undistort(camera, Eigen::Vector2d(0.6, 0.0));
  EXPECT_FALSE(beyond.converged);
  Eigen::Vector3d ray(7.0, 7.0, 7.0);
  EXPECT_FALSE(Unproject(camera, Eigen::Vector2d(320.0 + 500.0 * 0.6, 240.0), &ray));
  EXPECT_EQ(ray, Eigen::Vector3d(7.0, 7.0, 7.0));
}

TEST(CameraModelTest, JacobiansMatchCentralDifferences) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const PinholeRadtand camera = RandomCamera(&rng, trial % 2 == 1);
    for (const Eigen::Vector3d& p : RandomPoints(&rng, 20)) {
      Eigen::Matrix<double, 2, 3> J_p;
      Eigen::Matrix<double, 2, 9> J_k;
      ProjectWithJacobians(camera, p, &J_p, &J_k);
      for (int j = 0; j < 3; ++j) {
        const double h = 1e-6 * p.z();
        const Eigen::Vector3d dp = Eigen::Vector3d::Unit(j) * h;
        const Eigen::Vector2d num =
            (Project(camera, Eigen::Vector3d(p + dp)) - Project(camera, Eigen::Vector3d(p - dp))) / (2 * h);
        EXPECT_NEAR((J_p.col(j) - num).norm(), 0.0, 1e-5 * (1.0 + num.norm()));
      }
      const Eigen::Matrix<double, 9, 1> k = camera.ToVector();
      for (int j = 0; j < 9; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(k(j)));
        Eigen::Matrix<double, 9, 1> kp = k, km = k;
        kp(j) += h;
        km(j) -= h;
        const Eigen::Vector2d num = (Project(PinholeRadtand::FromArray(kp.data()), p) -
                                     Project(PinholeRadtand::FromArray(km.data()), p)) /
                                    (2 * h);
        EXPECT_NEAR((J_k.col(j) - num).norm(), 0.0, 1e-5 * (1.0 + num.norm())) << "parameter " << j;
      }
    }
  }
}

TEST(CameraModelTest, JetProjectionMatchesAnalyticJacobian) {
  using Jet = ceres::Jet<double, 12>;
  std::mt19937_64 rng(4);
  const PinholeRadtand camera = RandomCamera(&rng, true);
  for (const Eigen::Vector3d& p : RandomPoints(&rng, 20)) {
    double k[9];
    camera.ToArray(k);
    Jet k_jet[9];
    for (int i = 0; i < 9; ++i) k_jet[i] = Jet(k[i], i);
    Eigen::Matrix<Jet, 3, 1> p_jet;
    for (int i = 0; i < 3; ++i) p_jet(i) = Jet(p(i), 9 + i);
    const Eigen::Matrix<Jet, 2, 1> pixel = Project<Jet>(k_jet, p_jet);
    Eigen::Matrix<double, 2, 3> J_p;
    Eigen::Matrix<double, 2, 9> J_k;
    const Eigen::Vector2d value = ProjectWithJacobians(camera, p, &J_p, &J_k);
    for (int r = 0; r < 2; ++r) {
      EXPECT_NEAR(pixel(r).a, value(r), 1e-12);
      for (int c = 0; c < 9; ++c) EXPECT_NEAR(pixel(r).v(c), J_k(r, c), 1e-9 * (1.0 + std::abs(J_k(r, c))));
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(pixel(r).v(9 + c), J_p(r, c), 1e-9 * (1.0 + std::abs(J_p(r, c))));
    }
  }
}

TEST(CameraModelTest, ConversionsRoundTrip) {
  std::mt19937_64 rng(5);
  const PinholeRadtand camera = RandomCamera(&rng, true);
  const CameraIntrinsics in = ToIntrinsics(camera, 640, 480);
  EXPECT_EQ(in.image_width, 640);
  EXPECT_EQ(in.distortion.size(), 5u);
  EXPECT_EQ(FromIntrinsics(in).ToVector(), camera.ToVector());
  EXPECT_EQ(FromOpenCv(CameraMatrix(camera), DistortionCoefficients(camera)).ToVector(), camera.ToVector());
  CameraIntrinsics four = in;
  four.distortion.resize(4);
  EXPECT_EQ(FromIntrinsics(four).k3, 0.0);
  four.distortion.resize(3);
  EXPECT_THROW(FromIntrinsics(four), std::invalid_argument);
  cv::Mat eight = cv::Mat::zeros(1, 8, CV_64F);
  eight.at<double>(0, 5) = 0.1;  // k4
  EXPECT_THROW(FromOpenCv(CameraMatrix(camera), eight), std::invalid_argument);
  std::string error;
  EXPECT_TRUE(IsValid(camera, &error));
  PinholeRadtand bad = camera;
  bad.fx = -1.0;
  EXPECT_FALSE(IsValid(bad, &error));
  EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace freedog
