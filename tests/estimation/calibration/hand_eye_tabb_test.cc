// Real data: Amy Tabb's robot-world hand-eye dataset 1 (88 stops of a camera on a robot arm
// looking at a fixed chessboard; Tabb & Ahmad Yousef 2017, the files OpenCV's hand-eye
// regression tests read). Our AX = ZB solution against hers (rwhe_AA_RPI, which minimises
// reprojection error): within OpenCV's regression tolerance (1°, 50 mm), and with a median
// residual of A_i X = Z B_i no larger than hers.
//
// Measured (88 stops): her X, Z leave A_i X = Z B_i at 15.62 mm median (67.9 max) and
// 0.355° (1.82°); ours (default options, kPredictA) 12.35 mm (68.5) and 0.297° (1.84°), X
// 0.44° and 24.3 mm from hers, Z 0.34° and 22.6 mm, with 1σ (scaled by σ0² = 1.89) of 0.18°
// and 13–14 mm each, so the two solutions differ by under 2σ. kAXZB gives the same to 0.6 mm.
// Shah's closed form alone reaches 11.2 mm / 0.300° on this metric: the refinement minimises
// the noise-weighted camera-side residual, not this one. As eye-in-hand (AX = XB), T_b_c
// is 0.34° and 23.0 mm from her Z⁻¹ (Park & Martin alone 0.55°, 27.9 mm).
//
// The folder is found through FREEDOG_REALDATA_DIR (environment, else the CMake cache
// variable of the same name compiled in); without it the tests skip.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "estimation/calibration/hand_eye.h"
#include "estimation/calibration/hand_eye_io.h"
#include "tests/estimation/calibration/hand_eye_test_poses.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

fs::path DatasetDir() {
  const char* env = std::getenv("FREEDOG_REALDATA_DIR");
  const fs::path root = env && *env ? fs::path(env) : fs::path(FREEDOG_REALDATA_DIR);
  return root / "tabb-rwhe-dataset1";
}

class TabbDataset1 : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = DatasetDir();
    if (!fs::exists(dir_ / "robot_cali.txt") || !fs::exists(dir_ / "cali.txt")) {
      GTEST_SKIP() << "Tabb's robot-world hand-eye dataset 1 not found at " << dir_
                   << " (robot_cali.txt, cali.txt, rwhe_AA_RPI/transformations.txt); set "
                      "FREEDOG_REALDATA_DIR (environment or CMake cache) to the folder holding "
                      "tabb-rwhe-dataset1/";
    }
    B_ = ReadTabbRobotPoses((dir_ / "robot_cali.txt").string());
    A_ = ReadTabbCameraPoses((dir_ / "cali.txt").string(), &names_);
    ReadTabbTransformations((dir_ / "rwhe_AA_RPI" / "transformations.txt").string(), &X_tabb_, &Z_tabb_);
  }

  fs::path dir_;
  std::vector<Rigid3d> A_, B_;
  std::vector<std::string> names_;
  Rigid3d X_tabb_, Z_tabb_;
};

void Print(const char* label, const HandEyeResidualStats& s) {
  std::printf("%-34s residual median %6.2f mm (max %6.2f), %5.3f deg (max %5.3f)\n", label,
              s.translation_median_m * 1e3, s.translation_max_m * 1e3, s.rotation_median_rad / kDeg,
              s.rotation_max_rad / kDeg);
}

TEST_F(TabbDataset1, ReadsAllStops) {
  ASSERT_EQ(A_.size(), 88u);
  ASSERT_EQ(B_.size(), 88u);
  EXPECT_EQ(names_.front(), "image0.png");
  // The first robot pose, row 1 column 4: −525.397105 mm.
  EXPECT_NEAR(B_[0].t.x(), -0.525397105, 1e-12);
  EXPECT_NEAR(A_[0].t.z(), 2.12228, 1e-12);
}

TEST_F(TabbDataset1, AXZBAgreesWithHersAndFitsAsWell) {
  const HandEyeResidualStats hers = AXZBResiduals(A_, B_, X_tabb_, Z_tabb_);
  Print("Tabb's X, Z (rwhe_AA_RPI)", hers);
  for (const HandEyeResidual form : {HandEyeResidual::kPredictA, HandEyeResidual::kAXZB}) {
    HandEyeOptions options;
    options.residual = form;
    const HandEyeResult r = CalibrateHandEyeAXZB(A_, B_, options);
    const bool is_default = form == HandEyeOptions().residual;
    const char* name = form == HandEyeResidual::kPredictA ? "ours, kPredictA" : "ours, kAXZB";
    Print(name, r.residuals);
    Print("  closed form (Shah 2013)", AXZBResiduals(A_, B_, r.X_initial, r.Z_initial));
    std::printf(
        "  X vs hers %.3f deg %.2f mm, Z vs hers %.3f deg %.2f mm; 1 sigma X %.3f deg %.2f mm, "
        "Z %.3f deg %.2f mm; sigma0^2 %.3g\n",
        RotationError(r.X, X_tabb_) / kDeg, TranslationError(r.X, X_tabb_) * 1e3,
        RotationError(r.Z, Z_tabb_) / kDeg, TranslationError(r.Z, Z_tabb_) * 1e3,
        r.X_sigma.rotation.norm() / kDeg, r.X_sigma.translation.norm() * 1e3,
        r.Z_sigma.rotation.norm() / kDeg, r.Z_sigma.translation.norm() * 1e3, r.variance_factor);
    if (!is_default) continue;
    EXPECT_LT(RotationError(r.X, X_tabb_), 1.0 * kDeg);
    EXPECT_LT(TranslationError(r.X, X_tabb_), 0.050);
    EXPECT_LT(RotationError(r.Z, Z_tabb_), 1.0 * kDeg);
    EXPECT_LT(TranslationError(r.Z, Z_tabb_), 0.050);
    EXPECT_LE(r.residuals.translation_median_m, hers.translation_median_m);
    EXPECT_LE(r.residuals.rotation_median_rad, hers.rotation_median_rad);
    EXPECT_TRUE(r.covariance_ok);
  }
}

TEST_F(TabbDataset1, AXXBAgreesWithHersToo) {
  // The same stops as eye-in-hand: T_w_b = B_i⁻¹ (gripper in base), T_c_t = A_i; X = T_b_c is
  // her Z⁻¹ and the board in the world T_w_t her X⁻¹.
  std::vector<Rigid3d> T_w_b;
  for (const Rigid3d& B : B_) T_w_b.push_back(B.Inverse());
  const HandEyeResult r = CalibrateHandEyeAXXB(T_w_b, A_);
  std::printf("AX = XB: T_b_c vs her Z^-1 %.3f deg %.2f mm (Park & Martin alone %.3f deg %.2f mm)\n",
              RotationError(r.X, Z_tabb_.Inverse()) / kDeg, TranslationError(r.X, Z_tabb_.Inverse()) * 1e3,
              RotationError(r.X_initial, Z_tabb_.Inverse()) / kDeg,
              TranslationError(r.X_initial, Z_tabb_.Inverse()) * 1e3);
  EXPECT_LT(RotationError(r.X, Z_tabb_.Inverse()), 1.0 * kDeg);
  EXPECT_LT(TranslationError(r.X, Z_tabb_.Inverse()), 0.050);
  EXPECT_LT(RotationError(r.Z, X_tabb_.Inverse()), 1.0 * kDeg);
  EXPECT_LT(TranslationError(r.Z, X_tabb_.Inverse()), 0.050);
}

}  // namespace
}  // namespace freedog
