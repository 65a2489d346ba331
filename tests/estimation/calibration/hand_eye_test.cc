// Hand-eye calibration (estimation/calibration/hand_eye.h): the closed forms and the
// refinement recover X and Z exactly from exact poses, every residual's Jacobian matches
// central differences on the manifold, the reported covariance matches the scatter of the
// estimates when the noise is what the residual models, unobservable input is refused with a
// message naming what is undetermined, and the pose-file readers name file, line and field.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "estimation/calibration/hand_eye.h"
#include "estimation/calibration/hand_eye_io.h"
#include "tests/estimation/calibration/hand_eye_test_poses.h"
#include "tests/estimation/jacobian_check.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// An eye-in-hand scene: X = T_b_c, target T_w_t, body poses T_w_b; camera sees T_c_t.
struct Scene {
  Rigid3d T_b_c, T_w_t;
  std::vector<Rigid3d> T_w_b, T_c_t;
};

Scene MakeScene(std::mt19937_64& rng, int stops, double max_angle = 45 * kDeg) {
  Scene s;
  s.T_b_c = RandomPose(rng, 10 * kDeg, 50 * kDeg, 0.05, 0.5);
  s.T_w_t = RandomPose(rng, 5 * kDeg, 85 * kDeg, 0.5, 3.5);
  for (int i = 0; i < stops; ++i) {
    s.T_w_b.push_back(RandomPose(rng, 5 * kDeg, max_angle, 0.5, 1.5));
    s.T_c_t.push_back(s.T_b_c.Inverse() * s.T_w_b.back().Inverse() * s.T_w_t);
  }
  return s;
}

std::vector<Rigid3d> Inverses(const std::vector<Rigid3d>& poses) {
  std::vector<Rigid3d> out;
  for (const Rigid3d& T : poses) out.push_back(T.Inverse());
  return out;
}

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const HandEyeError& e) {
    return e.what();
  } catch (const HandEyeIoError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(HandEye, ExactPosesGiveExactAnswers) {
  std::mt19937_64 rng(11);
  for (int k = 0; k < 5; ++k) {
    const Scene s = MakeScene(rng, 6 + k);
    const HandEyeResult xb = CalibrateHandEyeAXXB(s.T_w_b, s.T_c_t);
    EXPECT_LT(RotationError(xb.X_initial, s.T_b_c), 1e-9);  // Park & Martin
    EXPECT_LT(TranslationError(xb.X_initial, s.T_b_c), 1e-9);
    EXPECT_LT(RotationError(xb.X, s.T_b_c), 1e-9);
    EXPECT_LT(TranslationError(xb.X, s.T_b_c), 1e-9);
    EXPECT_LT(TranslationError(xb.Z, s.T_w_t), 1e-9);
    EXPECT_LT(xb.residuals.translation_max_m, 1e-9);
    // AX = ZB in Tabb's posing: A = T_c_t, B = T_b_w, X = T_t_w, Z = T_c_b.
    const HandEyeResult zb = CalibrateHandEyeAXZB(s.T_c_t, Inverses(s.T_w_b));
    EXPECT_LT(RotationError(zb.X_initial, s.T_w_t.Inverse()), 1e-9);  // Shah
    EXPECT_LT(TranslationError(zb.Z_initial, s.T_b_c.Inverse()), 1e-9);
    EXPECT_LT(RotationError(zb.Z, s.T_b_c.Inverse()), 1e-9);
    EXPECT_LT(TranslationError(zb.X, s.T_w_t.Inverse()), 1e-9);
  }
}

TEST(HandEye, ResidualJacobiansMatchNumericalDifferentiation) {
  std::mt19937_64 rng(5);
  std::unique_ptr<ceres::Manifold> manifold(NewHandEyeRotationManifold());
  for (const HandEyeResidual form : {HandEyeResidual::kPredictA, HandEyeResidual::kAXZB}) {
    for (int k = 0; k < 10; ++k) {
      // Away from the solution (so that the rotation residual is not at its Log's branch
      // point) and including large angles.
      const Rigid3d A = RandomPose(rng, 0, 170 * kDeg, 0.1, 2.0),
                    B = RandomPose(rng, 0, 170 * kDeg, 0.1, 2.0);
      const Rigid3d X = RandomPose(rng, 0, 170 * kDeg, 0.1, 2.0),
                    Z = RandomPose(rng, 0, 170 * kDeg, 0.1, 2.0);
      // A whitening as the refinement builds it (from the stop's covariance), so that the
      // rows mix.
      HandEyeOptions options;
      options.residual = form;
      const Eigen::Matrix<double, 6, 6> L = AXZBStopCovariance(A, B, X, Z, options).llt().matrixL();
      std::unique_ptr<ceres::CostFunction> cost(MakeAXZBStopCost(A, B, L.inverse(), form));
      const double* parameters[4] = {X.q.coeffs().data(), X.t.data(), Z.q.coeffs().data(), Z.t.data()};
      const JacobianCheck check =
          CheckJacobians(*cost, {manifold.get(), nullptr, manifold.get(), nullptr}, parameters, 1e-7);
      ASSERT_TRUE(check.evaluated) << check.log;
      EXPECT_LT(check.max_relative_error, 1e-6) << "form " << static_cast<int>(form) << " draw " << k;
    }
  }
  // The manifold: Minus inverts Plus, and its tangent is the rotation vector on the left.
  const Eigen::Quaterniond q = QuaternionExp<double>(Eigen::Vector3d(0.3, -1.2, 0.7));
  const Eigen::Vector3d delta(0.01, -0.02, 0.03);
  Eigen::Quaterniond p, expected = QuaternionExp<double>(delta) * q;
  manifold->Plus(q.coeffs().data(), delta.data(), p.coeffs().data());
  EXPECT_LT((p.coeffs() - expected.coeffs()).norm(), 1e-15);
  Eigen::Vector3d back;
  manifold->Minus(p.coeffs().data(), q.coeffs().data(), back.data());
  EXPECT_LT((back - delta).norm(), 1e-14);
}

// With noise on both poses at the stated σ, the covariance must describe the estimates'
// scatter: the mean NEES of X and Z over 200 draws is 6 within its sampling spread (95 %
// bounds for 200 independent samples of χ²(6): 5.5–6.5; the first-order model and the
// estimated variance factor widen them a little).
TEST(HandEye, CovarianceMatchesTheScatter) {
  std::mt19937_64 rng(7);
  const Scene s = MakeScene(rng, 15);
  const std::vector<Rigid3d> B = Inverses(s.T_w_b);
  const Rigid3d Z_true = s.T_b_c.Inverse(), X_true = s.T_w_t.Inverse();
  HandEyeOptions options;  // the defaults: camera 2 mrad, 5 mm; body 1 mrad, 1 mm
  double nees_z = 0.0, nees_x = 0.0, nees_unscaled = 0.0, sigma0 = 0.0;
  const int draws = 200;
  for (int k = 0; k < draws; ++k) {
    std::vector<Rigid3d> A;
    std::vector<Rigid3d> Bn;
    for (const Rigid3d& T : s.T_c_t) A.push_back(Perturb(rng, T, 0.002, 0.005));
    for (const Rigid3d& T : B) Bn.push_back(Perturb(rng, T, 0.001, 0.001));
    const HandEyeResult r = CalibrateHandEyeAXZB(A, Bn, options);
    ASSERT_TRUE(r.covariance_ok);
    auto error = [](const Rigid3d& estimate, const Rigid3d& truth) {
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = QuaternionLog<double>(estimate.q * truth.q.conjugate());
      e.tail<3>() = estimate.t - truth.t;
      return e;
    };
    const Eigen::Matrix<double, 6, 1> ez = error(r.Z, Z_true), ex = error(r.X, X_true);
    nees_z += ez.dot(r.Z_covariance.ldlt().solve(ez)) / draws;
    nees_x += ex.dot(r.X_covariance.ldlt().solve(ex)) / draws;
    nees_unscaled += ez.dot((r.Z_covariance / r.variance_factor).ldlt().solve(ez)) / draws;
    sigma0 += r.variance_factor / draws;
  }
  std::printf("NEES of Z %.2f, of X %.2f, of Z unscaled %.2f, mean variance factor %.3f\n", nees_z, nees_x,
              nees_unscaled, sigma0);
  EXPECT_GT(nees_unscaled, 5.3);
  EXPECT_LT(nees_unscaled, 6.7);
  EXPECT_GT(nees_z, 5.0);
  EXPECT_LT(nees_z, 7.5);
  EXPECT_GT(nees_x, 5.0);
  EXPECT_LT(nees_x, 7.5);
  EXPECT_NEAR(sigma0, 1.0, 0.1);
}

TEST(HandEye, EyeInHandCovarianceIsPropagatedThroughTheInverse) {
  std::mt19937_64 rng(8);
  const Scene s = MakeScene(rng, 12);
  std::vector<Rigid3d> A;
  for (const Rigid3d& T : s.T_c_t) A.push_back(Perturb(rng, T, 0.002, 0.005));
  // With exact body poses the two are the same problem posed twice (body noise would apply to
  // T_w_b in one and to its inverse in the other): the same answer, and σ of T_b_c's rotation
  // is that of T_c_b's rotated into the body frame (equal norms).
  HandEyeOptions options;
  options.body_rotation_sigma_rad = 0.0;
  options.body_translation_sigma_m = 0.0;
  const HandEyeResult xb = CalibrateHandEyeAXXB(s.T_w_b, A, options);
  const HandEyeResult zb = CalibrateHandEyeAXZB(A, Inverses(s.T_w_b), options);
  EXPECT_LT(RotationError(xb.X, zb.Z.Inverse()), 1e-9);
  EXPECT_LT(TranslationError(xb.X, zb.Z.Inverse()), 1e-9);
  EXPECT_NEAR(xb.X_sigma.rotation.norm(), zb.Z_sigma.rotation.norm(), 1e-9);
  EXPECT_GT(xb.X_sigma.translation.norm(), 0.0);
}

TEST(HandEye, HuberLossResistsAnOutlierStop) {
  std::mt19937_64 rng(9);
  Scene s = MakeScene(rng, 12);
  for (Rigid3d& T : s.T_c_t) T = Perturb(rng, T, 0.002, 0.005);
  s.T_c_t[4].t += Eigen::Vector3d(0.3, 0.0, 0.0);  // a mis-detected board
  HandEyeOptions plain, robust;
  robust.huber_scale = 3.0;
  const HandEyeResult a = CalibrateHandEyeAXXB(s.T_w_b, s.T_c_t, plain);
  const HandEyeResult b = CalibrateHandEyeAXXB(s.T_w_b, s.T_c_t, robust);
  EXPECT_LT(TranslationError(b.X, s.T_b_c), 0.5 * TranslationError(a.X, s.T_b_c));
}

TEST(HandEye, UnobservableInputIsRefusedWithAReason) {
  std::mt19937_64 rng(10);
  const Scene s = MakeScene(rng, 8);
  // Fewer than three stops.
  std::string message = ErrorOf([&] {
    CalibrateHandEyeAXXB({s.T_w_b[0], s.T_w_b[1]}, {s.T_c_t[0], s.T_c_t[1]});
  });
  EXPECT_NE(message.find("2 stops: at least 3"), std::string::npos) << message;
  // Mismatched counts.
  message = ErrorOf(
      [&] { CalibrateHandEyeAXZB(s.T_c_t, std::vector<Rigid3d>(s.T_w_b.begin(), s.T_w_b.end() - 1)); });
  EXPECT_NE(message.find("mismatched pose counts: 8"), std::string::npos) << message;
  // A robot that only turns about its vertical axis (and moves): the camera's rotation about
  // that axis and its height cannot be determined.
  std::vector<Rigid3d> T_w_b, T_c_t;
  for (int i = 0; i < 8; ++i) {
    T_w_b.push_back(Rigid3d(QuaternionExp<double>(Eigen::Vector3d(0, 0, 0.3 * i + 0.0005 * (i % 2))),
                            Eigen::Vector3d(0.1 * i, 0.05 * i * i, 0)));
    T_c_t.push_back(s.T_b_c.Inverse() * T_w_b.back().Inverse() * s.T_w_t);
  }
  message = ErrorOf([&] { CalibrateHandEyeAXXB(T_w_b, T_c_t); });
  EXPECT_NE(message.find("nearly the same axis"), std::string::npos) << message;
  EXPECT_NE(message.find("cannot be determined"), std::string::npos) << message;
  message = ErrorOf([&] { CalibrateHandEyeAXZB(T_c_t, Inverses(T_w_b)); });
  EXPECT_NE(message.find("nearly the same axis"), std::string::npos) << message;
  // No rotation at all.
  for (int i = 0; i < 8; ++i) {
    T_w_b[i].q = Eigen::Quaterniond::Identity();
    T_c_t[i] = s.T_b_c.Inverse() * T_w_b[i].Inverse() * s.T_w_t;
  }
  message = ErrorOf([&] { CalibrateHandEyeAXXB(T_w_b, T_c_t); });
  EXPECT_NE(message.find("orientation is the same at every stop"), std::string::npos) << message;
  // Invalid options.
  HandEyeOptions bad;
  bad.camera_translation_sigma_m = 0.0;
  message = ErrorOf([&] { CalibrateHandEyeAXXB(s.T_w_b, s.T_c_t, bad); });
  EXPECT_NE(message.find("camera_translation_sigma_m"), std::string::npos) << message;
}

class HandEyeFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() /
        ("hand_eye_io_test_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  fs::path dir_;
};

TEST_F(HandEyeFiles, PoseListRoundTripAndPairing) {
  std::mt19937_64 rng(12);
  std::vector<KeyedPose> poses;
  for (int i = 0; i < 5; ++i) poses.push_back({1000 + 7 * i, RandomPose(rng, 0, 3, 0, 2)});
  const std::string path = (dir_ / "body.txt").string();
  WritePoseList(path, poses, "T_w_b");
  const std::vector<KeyedPose> back = ReadPoseList(path);
  ASSERT_EQ(back.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(back[i].key, poses[i].key);
    EXPECT_EQ(back[i].pose.t, poses[i].pose.t);
    EXPECT_LT(RotationError(back[i].pose, poses[i].pose), 1e-15);
  }
  std::vector<KeyedPose> reversed(back.rbegin(), back.rend());
  std::vector<Rigid3d> a, b;
  PairPoseLists(back, "body.txt", reversed, "camera.txt", &a, &b);
  EXPECT_EQ(a[2].t, b[2].t);
  reversed.pop_back();
  const std::string message =
      ErrorOf([&] { PairPoseLists(back, "body.txt", reversed, "camera.txt", &a, &b); });
  EXPECT_NE(message.find("stop 1000 is in body.txt but not in camera.txt"), std::string::npos) << message;
}

TEST_F(HandEyeFiles, MalformedFilesNameFileLineAndField) {
  std::string message =
      ErrorOf([&] { ReadPoseList(Write("a.txt", "# comment\n0 1 2 3 1 0 0 0\n1 1 2 x 1 0 0 0\n")); });
  EXPECT_NE(message.find("a.txt:3: pz: 'x' is not a finite number"), std::string::npos) << message;
  message = ErrorOf([&] { ReadPoseList(Write("b.txt", "0 1 2 3 1 0 0\n")); });
  EXPECT_NE(message.find("b.txt:1: 7 fields, expected 8"), std::string::npos) << message;
  message = ErrorOf([&] { ReadPoseList(Write("c.txt", "0 1 2 3 2 0 0 0\n")); });
  EXPECT_NE(message.find("c.txt:1: qw qx qy qz: not a unit quaternion"), std::string::npos) << message;
  message = ErrorOf([&] { ReadPoseList(Write("d.txt", "0 1 2 3 1 0 0 0\n0 1 2 3 1 0 0 0\n")); });
  EXPECT_NE(message.find("d.txt:2: stop: 0 already listed on line 1"), std::string::npos) << message;
  const std::string identity = "1 0 0 10\n0 1 0 20\n0 0 1 30\n0 0 0 1\n\n";
  EXPECT_EQ(ReadTabbRobotPoses(Write("r.txt", "2\n" + identity + identity)).at(1).t,
            Eigen::Vector3d(0.01, 0.02, 0.03));
  message = ErrorOf([&] { ReadTabbRobotPoses(Write("r2.txt", "3\n" + identity + identity)); });
  EXPECT_NE(message.find("r2.txt: the count says 3 matrices but the file ends after 2"), std::string::npos)
      << message;
  message =
      ErrorOf([&] { ReadTabbRobotPoses(Write("r3.txt", "1\n1 0 0 10\n0 1 0 2O\n0 0 1 30\n0 0 0 1\n")); });
  EXPECT_NE(message.find("r3.txt:3: matrix 1 row 2 column 4: '2O'"), std::string::npos) << message;
  message =
      ErrorOf([&] { ReadTabbRobotPoses(Write("r4.txt", "1\n1 0 0 10\n0 2 0 20\n0 0 1 30\n0 0 0 1\n")); });
  EXPECT_NE(message.find("r4.txt:5: matrix 1: rotation is not orthonormal"), std::string::npos) << message;
  const std::string line =
      "image0.png 1000 0 320 0 1000 240 0 0 1 1 0 0 0 1 0 0 0 1 10 20 2000 0 0 0 0 0 0 0 0\n";
  const std::vector<Rigid3d> cams = ReadTabbCameraPoses(Write("c1.txt", "1\n" + line));
  EXPECT_EQ(cams.at(0).t, Eigen::Vector3d(0.01, 0.02, 2.0));
  message = ErrorOf([&] { ReadTabbCameraPoses(Write("c2.txt", "2\n" + line)); });
  EXPECT_NE(message.find("c2.txt: the count (line 1) says 2 images but 1 lines follow"), std::string::npos)
      << message;
  std::string bad = line;
  bad.replace(bad.find(" 2000 "), 6, " 2km ");
  message = ErrorOf([&] { ReadTabbCameraPoses(Write("c3.txt", "1\n" + bad)); });
  EXPECT_NE(message.find("c3.txt:2: t(3): '2km'"), std::string::npos) << message;
}

}  // namespace
}  // namespace freedog
