// Marker pose by PnP (§5.4.2) on synthetic corners projected through the distorted camera
// model: exact recovery, the analytic pose Jacobian against central differences, the
// covariance against the Monte-Carlo spread, and clear failures for bad input.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "kinematics/rotation.h"
#include "vision/color_band_marker.h"
#include "vision/marker_pose.h"

namespace freedog {
namespace {

PinholeRadtand Camera() {
  PinholeRadtand c;
  c.fx = 522.4, c.fy = 519.7, c.cx = 323.1, c.cy = 237.6;
  c.k1 = -0.25, c.k2 = 0.08, c.p1 = 6e-4, c.p2 = -4e-4;
  return c;
}

MarkerDetection Synthetic(const Rigid3d& T_c_m, double noise_px, std::mt19937* rng) {
  ColorBandMarker m;
  m.bands = {ColorBand{BandColor::kRed}, ColorBand{BandColor::kGreen}, ColorBand{BandColor::kBlue}};
  MarkerDetection d;
  d.id = 3;
  d.corners_marker = m.Corners();
  std::normal_distribution<double> n(0.0, noise_px);
  for (const Eigen::Vector3d& p : d.corners_marker) {
    const Eigen::Vector2d px = Project(Camera(), Eigen::Vector3d(T_c_m * p));
    d.corners.emplace_back(static_cast<float>(px.x() + (noise_px > 0 ? n(*rng) : 0.0)),
                           static_cast<float>(px.y() + (noise_px > 0 ? n(*rng) : 0.0)));
  }
  return d;
}

Rigid3d TruePose() {
  Eigen::Matrix3d R0;
  R0 << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return Rigid3d(Eigen::Matrix3d(R0 * ExpSO3<double>(Eigen::Vector3d(0.3, -0.4, 0.2))),
                 Eigen::Vector3d(0.1, -0.05, 0.8));
}

TEST(MarkerPose, RecoversExactPose) {
  std::mt19937 rng(1);
  const MarkerPose pose = EstimateMarkerPose(Synthetic(TruePose(), 0.0, &rng), Camera());
  ASSERT_TRUE(pose.ok) << pose.message;
  EXPECT_LT((pose.T_c_marker.t - TruePose().t).norm(), 1e-5);
  EXPECT_LT(pose.T_c_marker.q.angularDistance(TruePose().q), 1e-5);
  EXPECT_LT(pose.rms_reprojection_px, 1e-3);
  EXPECT_EQ(pose.reprojection_errors_px.size(), 12u);
}

TEST(MarkerPose, JacobianMatchesCentralDifferences) {
  ColorBandMarker m;
  m.bands = {ColorBand{BandColor::kRed}, ColorBand{BandColor::kGreen}, ColorBand{BandColor::kBlue}};
  const std::vector<Eigen::Vector3d> corners = m.Corners();
  const Eigen::MatrixXd J = MarkerPoseJacobian(corners, TruePose(), Camera());
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    Vector6<double> xi = Vector6<double>::Zero();
    xi(k) = h;
    const Rigid3d plus = ExpSE3<double>(xi) * TruePose(),
                  minus = ExpSE3<double>(Vector6<double>(-xi)) * TruePose();
    for (size_t i = 0; i < corners.size(); ++i) {
      const Eigen::Vector2d d = (Project(Camera(), Eigen::Vector3d(plus * corners[i])) -
                                 Project(Camera(), Eigen::Vector3d(minus * corners[i]))) /
                                (2 * h);
      EXPECT_NEAR(J(2 * i, k), d.x(), 1e-4 * (1.0 + std::abs(d.x())));
      EXPECT_NEAR(J(2 * i + 1, k), d.y(), 1e-4 * (1.0 + std::abs(d.y())));
    }
  }
}

TEST(MarkerPose, CovarianceMatchesMonteCarloSpread) {
  std::mt19937 rng(7);
  const double sigma = 0.2;
  MarkerPoseOptions options;
  options.corner_sigma_px = sigma;
  const int n = 300;
  Eigen::Matrix<double, 6, 6> scatter = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> predicted = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < n; ++i) {
    const MarkerPose pose = EstimateMarkerPose(Synthetic(TruePose(), sigma, &rng), Camera(), options);
    ASSERT_TRUE(pose.ok);
    const Vector6<double> xi = LogSE3<double>(pose.T_c_marker * TruePose().Inverse());
    scatter += xi * xi.transpose() / n;
    predicted = pose.covariance;
  }
  // Per-axis standard deviations within 20 % (300 samples give about 4 % sampling error).
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(std::sqrt(scatter(k, k)), std::sqrt(predicted(k, k)), 0.2 * std::sqrt(predicted(k, k)))
        << "axis " << k;
  }
}

TEST(MarkerPose, BadInputIsReported) {
  MarkerDetection d;
  d.id = 4;
  d.corners = {cv::Point2f(1, 1), cv::Point2f(2, 2)};
  d.corners_marker = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()};
  const MarkerPose pose = EstimateMarkerPose(d, Camera());
  EXPECT_FALSE(pose.ok);
  EXPECT_NE(pose.message.find(">= 4 corners"), std::string::npos) << pose.message;
  MarkerPoseOptions bad;
  bad.corner_sigma_px = 0.0;
  EXPECT_THROW(EstimateMarkerPose(d, Camera(), bad), std::invalid_argument);
}

TEST(MarkerPose, ObjectPoseComposesMarkerOffset) {
  const Rigid3d T_m_o = Rigid3d::FromTranslation(Eigen::Vector3d(0, 0, -0.12));
  const Rigid3d T_c_o = ObjectInCamera(TruePose(), T_m_o);
  EXPECT_LT((T_c_o.t - (TruePose() * Eigen::Vector3d(0, 0, -0.12))).norm(), 1e-12);
}

}  // namespace
}  // namespace freedog
