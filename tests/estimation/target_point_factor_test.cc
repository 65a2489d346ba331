// The target-points reprojection residual: zero at a consistent scene, the td convention
// (t_true = t_stamp + td) end to end through the interpolated trajectory, Jacobians of all
// seven blocks against central differences (td and the intrinsics included), and the refusal
// of a point behind the camera.
#include "estimation/target_point_factor.h"

#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/state_blocks.h"
#include "kinematics/rigid_transform.h"
#include "kinematics/rotation.h"
#include "tests/estimation/jacobian_check.h"
#include "vision/camera_model.h"

namespace freedog {
namespace {

// A body moving at constant twist: T_w_b(t) = T0 · Exp(t ξ) per component (lerp + slerp of
// the rotation vector), so that Interpolate between two samples is exact.
struct Scene {
  // The camera looks along the body's x (z_c = x_b, x_c = -y_b, y_c = -z_b), tilted a little.
  Rigid3d T_b_c{Eigen::Quaterniond((Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished()) *
                    QuaternionExp<double>(Eigen::Vector3d(0.05, -0.03, 0.02)),
                Eigen::Vector3d(0.12, 0.01, 0.05)};
  Rigid3d T_w_r{QuaternionExp<double>(Eigen::Vector3d(0.0, 1.4, 0.1)), Eigen::Vector3d(0.8, 0.05, 0.2)};
  Rigid3d T_r_t{QuaternionExp<double>(Eigen::Vector3d(0.02, -0.01, 0.03)),
                Eigen::Vector3d(0.01, -0.02, 0.005)};
  PinholeRadtand camera;
  Scene() {
    camera.fx = 410, camera.fy = 405, camera.cx = 322, camera.cy = 238;
    camera.k1 = -0.2, camera.k2 = 0.05, camera.p1 = 1e-3, camera.p2 = -5e-4, camera.k3 = 0.01;
  }
  Rigid3d BodyAt(double t) const {
    return Rigid3d(QuaternionExp<double>(Eigen::Vector3d(0.1 * t, -0.2 * t, 0.3 * t)),
                   Eigen::Vector3d(0.2 * t, 0.05 * t, 0.2 - 0.1 * t));
  }
  // The pixel of p_t at true time t.
  Eigen::Vector2d PixelAt(double t, const Eigen::Vector3d& p_t) const {
    const Eigen::Vector3d p_c = (BodyAt(t) * T_b_c).Inverse() * (T_w_r * (T_r_t * p_t));
    return Project(camera, p_c);
  }
};

struct Blocks {
  double a[kPoseSize], b[kPoseSize], T_b_c[kPoseSize], td, T_w_r[kPoseSize], T_r_t[kPoseSize],
      K[kTargetPointIntrinsicsSize];
  const double* list[7] = {a, b, T_b_c, &td, T_w_r, T_r_t, K};
};

void Fill(const Scene& scene, double t_a, double t_b, double td, Blocks* blocks) {
  SetPoseBlock(scene.BodyAt(t_a), blocks->a);
  SetPoseBlock(scene.BodyAt(t_b), blocks->b);
  SetPoseBlock(scene.T_b_c, blocks->T_b_c);
  SetPoseBlock(scene.T_w_r, blocks->T_w_r);
  SetPoseBlock(scene.T_r_t, blocks->T_r_t);
  scene.camera.ToArray(blocks->K);
  blocks->td = td;
}

// The interpolated pose is exact only for a body whose rotation vector and position are both
// linear in t with a rotation about a fixed axis; the scene's is not, so compare with the
// residual's own interpolation: Interpolate(T_a, T_b, s).
Eigen::Vector2d PixelInterpolated(const Scene& scene, double t_a, double t_b, double t,
                                  const Eigen::Vector3d& p_t) {
  const Rigid3d T_w_b = Interpolate(scene.BodyAt(t_a), scene.BodyAt(t_b), (t - t_a) / (t_b - t_a));
  return Project(scene.camera,
                 Eigen::Vector3d((T_w_b * scene.T_b_c).Inverse() * (scene.T_w_r * (scene.T_r_t * p_t))));
}

TEST(TargetPointFactorTest, ZeroAtTheTrueLatencyAndTheSignIsTrueEqualsStampPlusTd) {
  const Scene scene;
  const double t_a = 1.0, t_b = 1.0 + 1.0 / 120.0;
  const double td = -0.004;  // the image is stamped 4 ms late
  const double t_true = t_a + 0.3 * (t_b - t_a);
  const double t_stamp = t_true - td;
  const Eigen::Vector3d p_t(0.03, 0.06, 0.0);
  TargetPointsMeasurement m;
  m.t_stamp_minus_t_a_s = t_stamp - t_a;
  m.t_b_minus_t_a_s = t_b - t_a;
  m.p_t = {p_t, Eigen::Vector3d(0.12, 0.0, 0.0)};
  for (const Eigen::Vector3d& p : m.p_t) m.pixels.push_back(PixelInterpolated(scene, t_a, t_b, t_true, p));
  m.sigma_px = 0.5;
  std::unique_ptr<ceres::CostFunction> cost(MakeTargetPointsFactor(m));
  ASSERT_EQ(cost->num_residuals(), 4);
  Blocks blocks;
  Fill(scene, t_a, t_b, td, &blocks);
  Eigen::Vector4d r;
  ASSERT_TRUE(cost->Evaluate(blocks.list, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-9);  // rounding only
  // With td of the opposite sign the body is taken 8 ms away: ~0.2 m/s · 8 ms at 0.7 m is
  // several pixels, i.e. many σ.
  blocks.td = -td;
  ASSERT_TRUE(cost->Evaluate(blocks.list, r.data(), nullptr));
  EXPECT_GT(r.norm() * m.sigma_px, 0.5);
  // And the scene's pixel at t_true is what the interpolation gives, within the
  // interpolation error of 8 ms of curved motion (< 0.01 px).
  EXPECT_LT((scene.PixelAt(t_true, p_t) - m.pixels[0]).norm(), 0.01);
}

TEST(TargetPointFactorTest, JacobiansOfAllBlocksCheckNumerically) {
  const Scene scene;
  PoseManifold pose;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int trial = 0; trial < 8; ++trial) {
    const double t_a = 0.5 + 0.1 * trial, t_b = t_a + 1.0 / 120.0;
    TargetPointsMeasurement m;
    m.t_stamp_minus_t_a_s = 0.003 + 0.001 * trial;  // s inside and (trial >= 6) past the bracket
    m.t_b_minus_t_a_s = t_b - t_a;
    for (int k = 0; k < 3; ++k) {
      m.p_t.emplace_back(u(rng) + 0.1, u(rng) + 0.08, 0.0);
      m.pixels.emplace_back(300 + 100 * u(rng), 250 + 100 * u(rng));
    }
    m.sigma_px = 0.3;
    if (trial % 2 == 1) {
      // The IMU's correction inside the bracket (a few mm and mrad, as a trot's sway).
      m.correction_s0 = 0.4;
      m.correction_q0 = Eigen::Quaterniond(ExpSO3<double>(Eigen::Vector3d(0.002, -0.003, 0.001)));
      m.correction_p0 = Eigen::Vector3d(0.001, 0.002, -0.001);
      m.correction_w_rate = Eigen::Vector3d(0.01, 0.004, -0.02);
      m.correction_p_rate = Eigen::Vector3d(-0.003, 0.001, 0.002);
    }
    std::unique_ptr<ceres::CostFunction> cost(MakeTargetPointsFactor(m));
    Blocks blocks;
    Fill(scene, t_a, t_b, 0.01 * u(rng), &blocks);
    const JacobianCheck check =
        CheckJacobians(*cost, {&pose, &pose, &pose, nullptr, &pose, &pose, nullptr}, blocks.list);
    ASSERT_TRUE(check.evaluated) << check.log;
    // Central differences with h = 1e-6 on residuals of ~1e3 (pixels / 0.3): truncation and
    // rounding stay below 1e-6 relative; a wrong frame or sign gives O(1).
    EXPECT_LT(check.max_relative_error, 1e-5) << "trial " << trial;
  }
}

TEST(TargetPointFactorTest, TheCorrectionComposesOnTheInterpolatedPose) {
  // With a correction C(s) the residual is that of the pose Interpolate(a, b, s) * C(s): the
  // same pixels as an uncorrected factor whose states are both moved by C (s0 = s, rates 0,
  // and a pure translation so the interpolation of the moved states is the moved pose).
  const Scene scene;
  TargetPointsMeasurement m;
  m.t_stamp_minus_t_a_s = 0.004;
  m.t_b_minus_t_a_s = 0.01;
  m.p_t = {Eigen::Vector3d(0.1, 0.05, 0.0), Eigen::Vector3d(0.15, 0.02, 0.0)};
  m.pixels = {Eigen::Vector2d(320, 240), Eigen::Vector2d(330, 250)};
  Blocks blocks;
  Fill(scene, 0.5, 0.51, 0.0, &blocks);
  TargetPointsMeasurement corrected = m;
  corrected.correction_s0 = 0.4;
  corrected.correction_p0 = Eigen::Vector3d(0.004, -0.002, 0.003);
  std::unique_ptr<ceres::CostFunction> with(MakeTargetPointsFactor(corrected));
  Eigen::VectorXd r_with(4), r_moved(4);
  ASSERT_TRUE(with->Evaluate(blocks.list, r_with.data(), nullptr));
  const Eigen::Vector3d shift_a = PoseFromBlock(blocks.list[0]).q * corrected.correction_p0;
  const Eigen::Vector3d shift_b = PoseFromBlock(blocks.list[1]).q * corrected.correction_p0;
  Blocks moved;
  Fill(scene, 0.5, 0.51, 0.0, &moved);
  for (int i = 0; i < 3; ++i) {
    moved.a[i] += shift_a[i];
    moved.b[i] += shift_b[i];
  }
  std::unique_ptr<ceres::CostFunction> without(MakeTargetPointsFactor(m));
  ASSERT_TRUE(without->Evaluate(moved.list, r_moved.data(), nullptr));
  // The two states' rotations differ by 10 ms of motion: the interpolated shift differs from
  // the rotated one by under a micrometre, far below a pixel.
  EXPECT_LT((r_with - r_moved).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_GT((r_with -
             [&] {
               Eigen::VectorXd r(4);
               without->Evaluate(blocks.list, r.data(), nullptr);
               return r;
             }())
                .cwiseAbs()
                .maxCoeff(),
            1.0);  // and the correction does move the pixels
}

// The online variants hold the intrinsics (and, fixed, the marker pose) and differentiate
// analytically: their residuals must equal the general (autodiff) factor's with the same
// values (T_w_m = T_w_r T_r_t), and their tangent Jacobians pass the numerical check, on a
// short bracket (10 ms, the slerp angle 4 mrad) and a wide one (0.5 s, 0.19 rad) where the
// SO(3) Jacobians of the slerp are far from the identity, with an IMU correction that moves
// in rotation and position; and once with correlated corner covariances from a detector
// (sqrt_information) instead of one sigma.
struct Bracket {
  double t_a, t_b, stamp_minus_t_a, td;
  bool correlated = false;
};

class MarkerVariantTest : public ::testing::TestWithParam<Bracket> {};

TEST_P(MarkerVariantTest, MatchesTheGeneralFactorAndChecksNumerically) {
  const Bracket bracket = GetParam();
  const Scene scene;
  PoseManifold pose;
  TargetPointsMeasurement m;
  m.t_stamp_minus_t_a_s = bracket.stamp_minus_t_a;
  m.t_b_minus_t_a_s = bracket.t_b - bracket.t_a;
  m.p_t = {Eigen::Vector3d(0.1, 0.05, 0.0), Eigen::Vector3d(0.15, 0.02, 0.0),
           Eigen::Vector3d(0.12, 0.09, 0.0)};
  m.pixels = {Eigen::Vector2d(320, 240), Eigen::Vector2d(330, 250), Eigen::Vector2d(310, 235)};
  m.sigma_px = 0.5;
  m.correction_s0 = 0.3;
  m.correction_q0 = QuaternionExp<double>(Eigen::Vector3d(0.002, -0.001, 0.003));
  m.correction_p0 = Eigen::Vector3d(0.001, -0.002, 0.0005);
  m.correction_w_rate = Eigen::Vector3d(0.003, 0.0, -0.002);
  m.correction_p_rate = Eigen::Vector3d(-0.002, 0.001, 0.004);
  if (bracket.correlated) {
    Eigen::Matrix2d C;
    C << 0.09, 0.05, 0.05, 0.16;  // 0.3 and 0.4 px, correlation 0.42
    m.sqrt_information = {TargetPointsMeasurement::SqrtInformation(C),
                          TargetPointsMeasurement::SqrtInformation(0.25 * Eigen::Matrix2d::Identity()),
                          TargetPointsMeasurement::SqrtInformation(C.reverse())};
    for (const Eigen::Matrix2d& W : m.sqrt_information) {
      EXPECT_TRUE(W.isUpperTriangular());
    }
    EXPECT_LT((m.sqrt_information[0].transpose() * m.sqrt_information[0] - C.inverse()).norm(), 1e-9);
  }
  Blocks blocks;
  Fill(scene, bracket.t_a, bracket.t_b, bracket.td, &blocks);
  const Rigid3d T_w_m = scene.T_w_r * scene.T_r_t;
  double m_block[kPoseSize];
  SetPoseBlock(T_w_m, m_block);
  std::unique_ptr<ceres::CostFunction> general(MakeTargetPointsFactor(m));
  std::unique_ptr<ceres::CostFunction> free_marker(MakeMarkerPointsFactor(m, scene.camera));
  std::unique_ptr<ceres::CostFunction> fixed_marker(MakeMarkerPointsFactor(m, scene.camera, T_w_m));
  Eigen::VectorXd r_general(6), r_free(6), r_fixed(6), r_free_jac(6);
  ASSERT_TRUE(general->Evaluate(blocks.list, r_general.data(), nullptr));
  const double* free_blocks[5] = {blocks.a, blocks.b, blocks.T_b_c, &blocks.td, m_block};
  ASSERT_TRUE(free_marker->Evaluate(free_blocks, r_free.data(), nullptr));
  ASSERT_TRUE(fixed_marker->Evaluate(free_blocks, r_fixed.data(), nullptr));
  // Residuals in whitened pixels; the paths differ by round-off only.
  EXPECT_LT((r_general - r_free).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((r_general - r_fixed).cwiseAbs().maxCoeff(), 1e-9);
  // The Jacobian path computes the residuals its own way: the same to round-off.
  std::vector<double> scratch(6 * kPoseSize * 5);
  double* jac[5] = {scratch.data(), scratch.data() + 6 * kPoseSize, scratch.data() + 12 * kPoseSize,
                    scratch.data() + 18 * kPoseSize, scratch.data() + 24 * kPoseSize};
  ASSERT_TRUE(free_marker->Evaluate(free_blocks, r_free_jac.data(), jac));
  EXPECT_LT((r_general - r_free_jac).cwiseAbs().maxCoeff(), 1e-9);
  if (bracket.correlated) {
    // The whitened residual is W times the raw pixel error.
    TargetPointsMeasurement raw = m;
    raw.sqrt_information.clear();
    raw.sigma_px = 1.0;
    Eigen::VectorXd r_raw(6);
    std::unique_ptr<ceres::CostFunction> raw_cost(MakeMarkerPointsFactor(raw, scene.camera));
    ASSERT_TRUE(raw_cost->Evaluate(free_blocks, r_raw.data(), nullptr));
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT((r_free.segment<2>(2 * k) - m.sqrt_information[k] * r_raw.segment<2>(2 * k)).norm(), 1e-9);
    }
    TargetPointsMeasurement short_list = m;
    short_list.sqrt_information.pop_back();
    EXPECT_THROW(MakeMarkerPointsFactor(short_list, scene.camera), std::invalid_argument);
  }
  // Central differences with h = 1e-6 on residuals of order 100: about 1e-7 relative.
  const JacobianCheck free_check =
      CheckJacobians(*free_marker, {&pose, &pose, &pose, nullptr, &pose}, free_blocks);
  ASSERT_TRUE(free_check.evaluated) << free_check.log;
  EXPECT_LT(free_check.max_relative_error, 1e-5) << free_check.log;
  const JacobianCheck fixed_check =
      CheckJacobians(*fixed_marker, {&pose, &pose, &pose, nullptr}, free_blocks);
  ASSERT_TRUE(fixed_check.evaluated) << fixed_check.log;
  EXPECT_LT(fixed_check.max_relative_error, 1e-5) << fixed_check.log;
}

INSTANTIATE_TEST_SUITE_P(Brackets, MarkerVariantTest,
                         ::testing::Values(Bracket{0.5, 0.51, 0.004, 0.002}, Bracket{0.3, 0.8, 0.2, 0.01},
                                           Bracket{0.3, 0.8, 0.49, 0.02}, Bracket{0.3, 0.8, 0.2, 0.01, true}),
                         [](const ::testing::TestParamInfo<Bracket>& info) {
                           if (info.param.correlated) return std::string("wide_correlated");
                           return std::string(info.index == 0 ? "short" : "wide_") +
                                  (info.index == 0 ? "" : std::to_string(info.index));
                         });

TEST(TargetPointFactorTest, APointBehindTheCameraFailsTheEvaluation) {
  Scene scene;
  scene.T_w_r = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-2.0, 0.0, 0.0));  // behind
  TargetPointsMeasurement m;
  m.t_b_minus_t_a_s = 0.01;
  m.p_t = {Eigen::Vector3d::Zero()};
  m.pixels = {Eigen::Vector2d::Zero()};
  std::unique_ptr<ceres::CostFunction> cost(MakeTargetPointsFactor(m));
  Blocks blocks;
  Fill(scene, 0.0, 0.01, 0.0, &blocks);
  // The camera looks along the body's x; check that assumption first.
  const Eigen::Vector3d axis = scene.T_b_c.q * Eigen::Vector3d::UnitZ();
  ASSERT_GT(axis.x(), 0.5);
  Eigen::Vector2d r;
  EXPECT_FALSE(cost->Evaluate(blocks.list, r.data(), nullptr));
}

TEST(TargetPointFactorTest, MalformedMeasurementsAreRefused) {
  TargetPointsMeasurement m;
  m.t_b_minus_t_a_s = 0.01;
  EXPECT_THROW(MakeTargetPointsFactor(m), std::invalid_argument);  // no points
  m.p_t = {Eigen::Vector3d::Zero()};
  EXPECT_THROW(MakeTargetPointsFactor(m), std::invalid_argument);  // no pixel for it
  m.pixels = {Eigen::Vector2d::Zero()};
  m.t_b_minus_t_a_s = 0.0;
  EXPECT_THROW(MakeTargetPointsFactor(m), std::invalid_argument);  // empty bracket
}

}  // namespace
}  // namespace freedog
