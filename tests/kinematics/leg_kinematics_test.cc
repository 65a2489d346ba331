#include "kinematics/leg_kinematics.h"

#include <cstdio>
#include <random>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "tests/kinematics/kinematics_test_util.h"

#include "kinematics/robot_model.h"

namespace freedog {
namespace {

using testing_util::RandomInLimits;
using testing_util::Sci;

class LegKinematicsTest : public ::testing::Test {
 protected:
  RobotModel robot_ = RobotModel::LittleDog();
};

// Hand computation from the URDF numbers: at q = 0 every joint frame is body-aligned, so the
// foot centre is the sum of the offsets along the chain.
TEST_F(LegKinematicsTest, ZeroPoseMatchesHandComputation) {
  const Eigen::Vector3d expected[4] = {
      {0.101 - 0.0265, 0.03625 + 0.0236, -0.0751 - 0.0985},    // fl
      {0.101 - 0.0265, -0.03625 - 0.0236, -0.0751 - 0.0985},   // fr
      {-0.101 + 0.0265, 0.03625 + 0.0236, -0.0751 - 0.0985},   // hl
      {-0.101 + 0.0265, -0.03625 - 0.0207, -0.0751 - 0.0985},  // hr: Drake's -0.0207
  };
  double worst = 0.0;
  for (int l = 0; l < 4; ++l) {
    worst =
        std::max(worst, (FootPosition<double>(robot_.leg(l), Eigen::Vector3d::Zero()) - expected[l]).norm());
  }
  // Sums of a few numbers of order 0.1: round-off 1e-16; the brief's bound 1e-9 m.
  EXPECT_LT(worst, 1e-9);
  RecordProperty("zero_pose_fk_error_m", Sci(worst));
  std::printf("[ figures  ] zero-pose FK error %.3g m\n", worst);
}

// A second hand computation away from zero: front-left with hip roll r, hip pitch 0, knee 0
// rotates the chain below the hip-roll joint about x: y' = c y - s z, z' = s y + c z.
TEST_F(LegKinematicsTest, HipRollPoseMatchesHandComputation) {
  const double r = 0.4;
  const double y = 0.0236, z = -0.0751 - 0.0985;
  const Eigen::Vector3d expected(0.101 - 0.0265, 0.03625 + std::cos(r) * y - std::sin(r) * z,
                                 std::sin(r) * y + std::cos(r) * z);
  const Eigen::Vector3d p = FootPosition<double>(robot_.leg(0), Eigen::Vector3d(r, 0, 0));
  EXPECT_LT((p - expected).norm(), 1e-9);  // round-off only
}

// Nominal stance: FK of NominalStanceJoints puts the feet straight below the hip-pitch joints,
// 0.14 m below the body origin: hand-computed positions (x_hx, y_hx + y_hy, -0.14).
TEST_F(LegKinematicsTest, NominalStanceMatchesHandComputation) {
  const Eigen::Vector3d expected[4] = {
      {0.101, 0.03625 + 0.0236, -0.14},
      {0.101, -0.03625 - 0.0236, -0.14},
      {-0.101, 0.03625 + 0.0236, -0.14},
      {-0.101, -0.03625 - 0.0207, -0.14},
  };
  const Eigen::VectorXd q = robot_.NominalStanceJoints();
  const std::vector<Eigen::Vector3d> feet = robot_.NominalStanceFeet();
  const std::vector<Eigen::Vector3d> fk = FootPositions<double>(robot_, q);
  double worst = 0.0;
  for (int l = 0; l < 4; ++l) {
    worst = std::max(worst, (fk[l] - expected[l]).norm());
    worst = std::max(worst, (feet[l] - expected[l]).norm());
  }
  EXPECT_LT(worst, 1e-9);  // IK polished to 1e-12 m; bound from the brief
  RecordProperty("nominal_fk_error_m", Sci(worst));
  std::printf(
      "[ figures  ] nominal-stance FK error %.3g m; fl (hx hy k) = (%.4f %.4f %.4f), "
      "hl = (%.4f %.4f %.4f)\n",
      worst, q(0), q(1), q(2), q(6), q(7), q(8));
  // The knees bend (not a straight leg) and front/hind bend opposite ways, inside limits.
  const Eigen::VectorXd lo = robot_.joint_lower_limits(), hi = robot_.joint_upper_limits();
  for (int j = 0; j < 12; ++j) {
    EXPECT_GE(q(j), lo(j));
    EXPECT_LE(q(j), hi(j));
  }
  EXPECT_LT(q(2), -0.5);         // fl knee
  EXPECT_LT(q(5), -0.5);         // fr knee
  EXPECT_GT(q(8), 0.5);          // hl knee
  EXPECT_GT(q(11), 0.5);         // hr knee
  EXPECT_NEAR(q(0), 0.0, 1e-9);  // hip roll zero: foot straight below
}

TEST_F(LegKinematicsTest, FootPoseAgreesWithFootPosition) {
  std::mt19937 rng(1);
  for (int l = 0; l < 4; ++l) {
    const Eigen::Vector3d q = RandomInLimits(robot_.leg(l), rng);
    EXPECT_LT((FootPose<double>(robot_.leg(l), q).t - FootPosition<double>(robot_.leg(l), q)).norm(), 1e-15);
  }
}

// Analytic Jacobian vs central differences over 1000 random in-limit configurations per leg.
TEST_F(LegKinematicsTest, JacobianMatchesCentralDifferences) {
  std::mt19937 rng(42);
  const double h = 1e-6;
  double worst = 0.0;
  for (int l = 0; l < 4; ++l) {
    const LegModel& leg = robot_.leg(l);
    for (int n = 0; n < 1000; ++n) {
      const Eigen::Vector3d q = RandomInLimits(leg, rng);
      Eigen::Matrix3d J_num;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d d = Eigen::Vector3d::Unit(i) * h;
        J_num.col(i) = (FootPosition<double>(leg, Eigen::Vector3d(q + d)) -
                        FootPosition<double>(leg, Eigen::Vector3d(q - d))) /
                       (2 * h);
      }
      worst = std::max(worst, (J_num - FootJacobian<double>(leg, q)).cwiseAbs().maxCoeff());
    }
  }
  // Truncation h^2 |p'''| / 6 ~ 1e-12 * 0.2 m, round-off eps * 0.2 / h ~ 1e-11: 1e-6 is the
  // brief's bound, the measured figure is ~1e-10.
  EXPECT_LE(worst, 1e-6);
  RecordProperty("jacobian_max_error", Sci(worst));
  std::printf("[ figures  ] max |J - J_central| = %.3g over 4000 configurations\n", worst);
}

TEST_F(LegKinematicsTest, RobotFootJacobianIsBlockDiagonal) {
  const Eigen::VectorXd q = robot_.NominalStanceJoints();
  const Eigen::MatrixXd J = RobotFootJacobian(robot_, q);
  ASSERT_EQ(J.rows(), 12);
  ASSERT_EQ(J.cols(), 12);
  const std::vector<Eigen::Matrix3d> blocks = FootJacobians<double>(robot_, q);
  for (int l = 0; l < 4; ++l) {
    const Eigen::Matrix3d diagonal = J.block<3, 3>(3 * l, 3 * l);
    const Eigen::Matrix3d off_diagonal = J.block<3, 3>(3 * l, 3 * ((l + 1) % 4));
    EXPECT_EQ(diagonal, blocks[l]);
    EXPECT_EQ(off_diagonal.norm(), 0.0);
  }
}

// Jets flow through FootPosition; the dual parts are the analytic Jacobian.
TEST_F(LegKinematicsTest, JetDerivativeEqualsFootJacobian) {
  using Jet = ceres::Jet<double, 3>;
  std::mt19937 rng(17);
  double worst = 0.0;
  for (int l = 0; l < 4; ++l) {
    const LegModel& leg = robot_.leg(l);
    for (int n = 0; n < 100; ++n) {
      const Eigen::Vector3d q = RandomInLimits(leg, rng);
      Eigen::Matrix<Jet, 3, 1> qj;
      for (int i = 0; i < 3; ++i) qj(i) = Jet(q(i), i);
      const Eigen::Matrix<Jet, 3, 1> p = FootPosition<Jet>(leg, qj);
      const Eigen::Matrix3d J = FootJacobian<double>(leg, q);
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(p(r).a, FootPosition<double>(leg, q)(r), 1e-15);
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(p(r).v(c) - J(r, c)));
      }
    }
  }
  // Both are exact derivatives of the same expression: they differ by round-off only.
  EXPECT_LT(worst, 1e-12);
}

}  // namespace
}  // namespace freedog
