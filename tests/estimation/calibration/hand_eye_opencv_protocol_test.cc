// OpenCV's hand-eye accuracy protocol (modules/calib3d/test/test_calibration_hand_eye.cpp,
// reimplemented in hand_eye_test_poses.h): per trial a random camera-in-gripper X = T_g_c
// (10–50°, 5–50 cm per axis), a fixed target T_base_t (5–85°, 0.5–3.5 m), and 10 gripper
// poses T_base_g (rotations 5–45°, or 5–180° in the second setting; 0.5–1.5 m), the camera
// seeing the target at T_c_t = X⁻¹ T_g_base T_base_t. Noise: 2 mrad and 5 mm (per axis) on
// T_c_t, 1 mrad and 1 mm on T_base_g, both measured poses (OpenCV's test adds the gripper
// noise to a copy that it never passes on, so there only the camera side is noisy).
//
// Every trial must end within 1e-2 rad and 2.5 cm of the true X, and our median errors must
// be no larger than the best of cv::calibrateHandEye's five methods, whose medians and
// failure counts (same thresholds) are printed beside ours. The seeds (1, 2, 3) were fixed
// before any figure was seen and are for reproducibility only. The 2.5 cm bound sits near
// the noise floor of the 5–45° setting, though: re-run on seeds 1–8
// (HAND_EYE_PROTOCOL_SEED), 0–2 of 100 trials there end 25–33 mm off, 3.3–4.5 σ under the
// covariance we report (1σ ≈ 11–16 mm for those draws), as often as 100 draws of χ²(3)
// predict; the 180° setting stays under 13 mm on all of them. So besides the bound, each
// trial's error must be explained by its reported covariance (under 6 σ; the largest on
// seeds 1–10 was 4.6 σ), a bound that does not hinge on the draw.
//
// Measured (Release, the seeds below): median rotation / translation error, failures of 100:
//   5–45°:  ours 1.75 mrad / 9.1 mm, 0; cv Tsai 3.25 / 12.6, 5; Park 3.32 / 12.7, 5;
//           Horaud 3.29 / 12.7, 5; Andreff 2.69 / 13.3, 7; Daniilidis 2.69 / 12.4, 7.
//   5–180°: ours 1.03 mrad / 3.4 mm, 0; cv Tsai 54 / 21, 81; Park 1.35 / 4.4, 0;
//           Horaud 1.48 / 4.4, 0; Andreff 1.65 / 4.5, 0; Daniilidis 37 / 316, 88.
// (Re-measured figures are in docs/architecture.md, "Hand-eye calibration".)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "estimation/calibration/hand_eye.h"
#include "tests/estimation/calibration/hand_eye_test_poses.h"

namespace freedog {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kMaxRotationError = 1e-2;      // rad
constexpr double kMaxTranslationError = 0.025;  // m
constexpr int kTrials = 100;
constexpr int kStops = 10;

struct Trial {
  Rigid3d X;                      // true T_g_c
  Rigid3d T_base_t;               // true target pose
  std::vector<Rigid3d> T_base_g;  // measured
  std::vector<Rigid3d> T_c_t;     // measured
};

Trial DrawTrial(std::mt19937_64& rng, double max_gripper_angle) {
  Trial trial;
  trial.X = RandomPose(rng, 10 * kDeg, 50 * kDeg, 0.05, 0.5);
  trial.T_base_t = RandomPose(rng, 5 * kDeg, 85 * kDeg, 0.5, 3.5);
  const Rigid3d& T_base_t = trial.T_base_t;
  for (int i = 0; i < kStops; ++i) {
    const Rigid3d T_base_g = RandomPose(rng, 5 * kDeg, max_gripper_angle, 0.5, 1.5);
    const Rigid3d T_c_t = trial.X.Inverse() * T_base_g.Inverse() * T_base_t;
    trial.T_c_t.push_back(Perturb(rng, T_c_t, 0.002, 0.005));
    trial.T_base_g.push_back(Perturb(rng, T_base_g, 0.001, 0.001));
  }
  return trial;
}

cv::Mat ToCvRotation(const Rigid3d& T) {
  cv::Mat R(3, 3, CV_64F);
  const Eigen::Matrix3d M = T.Rotation();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R.at<double>(r, c) = M(r, c);
  }
  return R;
}
cv::Mat ToCvTranslation(const Rigid3d& T) { return (cv::Mat_<double>(3, 1) << T.t.x(), T.t.y(), T.t.z()); }
Rigid3d FromCv(const cv::Mat& R, const cv::Mat& t) {
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) M(r, c) = R.at<double>(r, c);
  }
  return Rigid3d(Eigen::Quaterniond(M).normalized(),
                 Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct MethodErrors {
  explicit MethodErrors(std::string label) : name(std::move(label)) {}
  std::string name;
  std::vector<double> rotation, translation;
  int failures = 0;
  void Add(const Rigid3d& estimate, const Rigid3d& truth) {
    const double r = RotationError(estimate, truth), t = TranslationError(estimate, truth);
    // A NaN (a method that broke down) counts as a failure.
    if (!(r < kMaxRotationError && t < kMaxTranslationError)) ++failures;
    rotation.push_back(std::isfinite(r) ? r : 1e9);
    translation.push_back(std::isfinite(t) ? t : 1e9);
  }
  void Print() const {
    std::printf("  %-11s median %7.3f mrad %8.3f mm   max %9.3f mrad %10.3f mm   failures %3d/%d\n",
                name.c_str(), Median(rotation) * 1e3, Median(translation) * 1e3,
                *std::max_element(rotation.begin(), rotation.end()) * 1e3,
                *std::max_element(translation.begin(), translation.end()) * 1e3, failures,
                static_cast<int>(rotation.size()));
  }
};

void RunProtocol(const char* label, double max_gripper_angle, uint64_t seed) {
  std::mt19937_64 rng(seed);
  const std::vector<std::pair<cv::HandEyeCalibrationMethod, std::string>> methods = {
      {cv::CALIB_HAND_EYE_TSAI, "Tsai"},
      {cv::CALIB_HAND_EYE_PARK, "Park"},
      {cv::CALIB_HAND_EYE_HORAUD, "Horaud"},
      {cv::CALIB_HAND_EYE_ANDREFF, "Andreff"},
      {cv::CALIB_HAND_EYE_DANIILIDIS, "Daniilidis"}};
  MethodErrors ours{"ours"}, ours_initial{"ours init"};
  double max_mahalanobis = 0.0;
  std::vector<MethodErrors> theirs;
  for (const auto& m : methods) theirs.emplace_back("cv " + m.second);
  for (int k = 0; k < kTrials; ++k) {
    const Trial trial = DrawTrial(rng, max_gripper_angle);
    const HandEyeResult r = CalibrateHandEyeAXXB(trial.T_base_g, trial.T_c_t);
    ours.Add(r.X, trial.X);
    // The error must be explained by the reported covariance (a solver that stopped early or
    // converged elsewhere would be tens of σ off).
    const Eigen::Vector3d e = r.X.t - trial.X.t;
    const Eigen::Matrix3d C = r.X_covariance.bottomRightCorner<3, 3>();
    max_mahalanobis = std::max(max_mahalanobis, std::sqrt(e.dot(C.ldlt().solve(e))));
    ours_initial.Add(r.X_initial, trial.X);
    EXPECT_LT(RotationError(r.X, trial.X), kMaxRotationError) << label << " trial " << k;
    EXPECT_LT(TranslationError(r.X, trial.X), kMaxTranslationError) << label << " trial " << k;
    std::vector<cv::Mat> R_g2b, t_g2b, R_t2c, t_t2c;
    for (int i = 0; i < kStops; ++i) {
      R_g2b.push_back(ToCvRotation(trial.T_base_g[i]));
      t_g2b.push_back(ToCvTranslation(trial.T_base_g[i]));
      R_t2c.push_back(ToCvRotation(trial.T_c_t[i]));
      t_t2c.push_back(ToCvTranslation(trial.T_c_t[i]));
    }
    for (size_t m = 0; m < methods.size(); ++m) {
      cv::Mat R, t;
      cv::calibrateHandEye(R_g2b, t_g2b, R_t2c, t_t2c, R, t, methods[m].first);
      theirs[m].Add(FromCv(R, t), trial.X);
    }
  }
  std::printf("%s, %d trials of %d stops (thresholds %.0f mrad, %.0f mm):\n", label, kTrials, kStops,
              kMaxRotationError * 1e3, kMaxTranslationError * 1e3);
  ours.Print();
  ours_initial.Print();
  std::printf("  (ours: largest translation error %.2f sigma of the reported covariance)\n", max_mahalanobis);
  EXPECT_LT(max_mahalanobis, 6.0) << label;
  double best_rotation = 1e9, best_translation = 1e9;
  for (const MethodErrors& m : theirs) {
    m.Print();
    best_rotation = std::min(best_rotation, Median(m.rotation));
    best_translation = std::min(best_translation, Median(m.translation));
  }
  EXPECT_EQ(ours.failures, 0) << label;
  EXPECT_LE(Median(ours.rotation), best_rotation) << label;
  EXPECT_LE(Median(ours.translation), best_translation) << label;
}

// Measured when written (Release): see docs/architecture.md, "Hand-eye calibration".
// HAND_EYE_PROTOCOL_SEED=n re-runs the three tests on another draw.
uint64_t Seed(uint64_t fallback) {
  const char* s = std::getenv("HAND_EYE_PROTOCOL_SEED");
  return s ? std::stoull(s) : fallback;
}
TEST(HandEyeOpenCvProtocol, GripperRotations5To45Degrees) {
  RunProtocol("rotations 5-45 deg", 45 * kDeg, Seed(1));
}

TEST(HandEyeOpenCvProtocol, GripperRotationsUpTo180Degrees) {
  RunProtocol("rotations 5-180 deg", 180 * kDeg, Seed(2));
}

// AX = ZB on the same kind of draw, against cv::calibrateRobotWorldHandEye (Shah 2013, Li et
// al. 2010): A_i = T_c_t ("world" = the target), B_i = T_g_base, X = T_t_base, Z = T_c_g.
// Measured: X 2.05 mrad / 10.1 mm median (cv Shah 3.25 / 13.3, Li 2.68 / 13.1), Z 1.85 /
// 9.6 (Shah 3.30 / 13.4, Li 2.67 / 13.8); over 2.5 cm: ours 1, Shah 7–8, Li 6–7 of 100.
TEST(HandEyeOpenCvProtocol, RobotWorldAgainstOpenCv) {
  std::mt19937_64 rng(Seed(3));
  MethodErrors ours_x{"ours X"}, ours_z{"ours Z"};
  double max_mahalanobis = 0.0;
  MethodErrors shah_x{"cv Shah X"}, shah_z{"cv Shah Z"}, li_x{"cv Li X"}, li_z{"cv Li Z"};
  for (int k = 0; k < kTrials; ++k) {
    const Trial trial = DrawTrial(rng, 45 * kDeg);
    std::vector<Rigid3d> B;
    for (const Rigid3d& T : trial.T_base_g) B.push_back(T.Inverse());
    const HandEyeResult r = CalibrateHandEyeAXZB(trial.T_c_t, B);
    const Rigid3d X_true = trial.T_base_t.Inverse(), Z_true = trial.X.Inverse();
    ours_x.Add(r.X, X_true);
    ours_z.Add(r.Z, Z_true);
    std::vector<cv::Mat> R_w2c, t_w2c, R_b2g, t_b2g;
    for (int i = 0; i < kStops; ++i) {
      R_w2c.push_back(ToCvRotation(trial.T_c_t[i]));
      t_w2c.push_back(ToCvTranslation(trial.T_c_t[i]));
      R_b2g.push_back(ToCvRotation(B[i]));
      t_b2g.push_back(ToCvTranslation(B[i]));
    }
    for (const auto& [method, x_errors, z_errors] :
         {std::make_tuple(cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH, &shah_x, &shah_z),
          std::make_tuple(cv::CALIB_ROBOT_WORLD_HAND_EYE_LI, &li_x, &li_z)}) {
      cv::Mat R_b2w, t_b2w, R_g2c, t_g2c;
      cv::calibrateRobotWorldHandEye(R_w2c, t_w2c, R_b2g, t_b2g, R_b2w, t_b2w, R_g2c, t_g2c, method);
      x_errors->Add(FromCv(R_b2w, t_b2w), X_true);
      z_errors->Add(FromCv(R_g2c, t_g2c), Z_true);
    }
    const Eigen::Vector3d e = r.Z.t - Z_true.t;
    max_mahalanobis =
        std::max(max_mahalanobis, std::sqrt(e.dot(r.Z_covariance.bottomRightCorner<3, 3>().ldlt().solve(e))));
  }
  std::printf("AX = ZB, rotations 5-45 deg, %d trials, X = T_t_base, Z = T_c_g:\n", kTrials);
  for (const MethodErrors* m : {&ours_x, &shah_x, &li_x, &ours_z, &shah_z, &li_z}) m->Print();
  EXPECT_LE(Median(ours_x.rotation), std::min(Median(shah_x.rotation), Median(li_x.rotation)));
  EXPECT_LE(Median(ours_x.translation), std::min(Median(shah_x.translation), Median(li_x.translation)));
  std::printf("  (ours: largest translation error of Z %.2f sigma of the reported covariance)\n",
              max_mahalanobis);
  EXPECT_LT(max_mahalanobis, 6.0);
  // The same draws as eye-in-hand trials: seed 3's trial 20 ends 30 mm off (4.5 σ) in both.
  EXPECT_LE(ours_z.failures, 2);
  EXPECT_LE(Median(ours_z.rotation), std::min(Median(shah_z.rotation), Median(li_z.rotation)));
  EXPECT_LE(Median(ours_z.translation), std::min(Median(shah_z.translation), Median(li_z.translation)));
}

}  // namespace
}  // namespace freedog
