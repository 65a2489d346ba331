#include "kinematics/ground_plane.h"

#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace freedog {
namespace {

// Four points exactly on a tilted plane: the fit is an eigen-decomposition of exact data,
// so 1e-12 covers its round-off.
TEST(GroundPlane, ExactOnFourCoplanarPoints) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  const double d = 0.05;
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  std::vector<Eigen::Vector3d> points;
  for (const auto& c : {Eigen::Vector2d(0.1, 0.06), Eigen::Vector2d(0.1, -0.06), Eigen::Vector2d(-0.1, 0.06),
                        Eigen::Vector2d(-0.12, -0.05)}) {
    points.push_back(d * n + c.x() * u + c.y() * v);
  }
  const GroundPlaneFitResult fit = FitGroundPlane(points);
  ASSERT_TRUE(fit.ok) << fit.message;
  EXPECT_LT((fit.plane.normal - n).norm(), 1e-12);
  EXPECT_NEAR(fit.plane.offset, d, 1e-12);
  EXPECT_LT(fit.rms_error_m, 1e-12);
  EXPECT_NEAR(fit.plane.SignedDistance(d * n + 0.3 * n), 0.3, 1e-12);
  EXPECT_LT(fit.plane.Project(Eigen::Vector3d(1, 2, 3)).dot(n) - d, 1e-12);
  // The sign follows `up`.
  const GroundPlaneFitResult down = FitGroundPlane(points, -Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(down.ok);
  EXPECT_LT((down.plane.normal + n).norm(), 1e-12);
}

TEST(GroundPlane, DegenerateInputsAreReported) {
  EXPECT_FALSE(FitGroundPlane({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()}).ok);
  EXPECT_FALSE(
      FitGroundPlane({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 2 * Eigen::Vector3d::UnitX()}).ok);
  EXPECT_FALSE(
      FitGroundPlane({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d(std::nan(""), 0, 0)})
          .ok);
}

}  // namespace
}  // namespace freedog
