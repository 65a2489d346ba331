// The joint corner-level refinement (estimation/calibration/extrinsic_refinement.h) on the
// short simulated wiggle: T_b_c, td and the rig offset from a start as far off as the
// simulator's nominal calibration (td 15 ms off, the rig offset unknown), the same with a
// fifth of the frames given mis-ordered corners, and the refusals.
#include "estimation/calibration/extrinsic_refinement.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <cstdio>
#include <cstdlib>

#include "estimation/calibration/extrinsic_calibration.h"
#include "estimation/calibration/hand_eye.h"
#include "kinematics/rotation.h"
#include "tests/estimation/calibration/short_wiggle.h"

namespace freedog {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct WiggleSetup {
  std::vector<ExtrinsicFrame> frames;
  ExtrinsicRefinementInput input;
  Rigid3d truth;
  double true_td_s = 0.0;
};

// The frames of `dataset` collected at calibration.yaml's td plus td_shift_s (what the joint
// refinement must undo); the start is left to InitializeJointRefinement.
WiggleSetup SetupFrom(const Dataset& dataset, double td_shift_s) {
  WiggleSetup s;
  s.truth =
      Rigid3d(dataset.truth.calibration->T_b_c->rotation, dataset.truth.calibration->T_b_c->translation);
  s.true_td_s = *dataset.truth.calibration->td_s;
  Dataset shifted = dataset;
  shifted.calibration.td_s = *dataset.calibration.td_s + td_shift_s;
  s.frames = CollectExtrinsicFrames(shifted, ExtrinsicFrameOptions());
  s.input = RefinementInputFromDataset(shifted, ExtrinsicFrameOptions());
  return s;
}

// The short wiggle's frames at a td 15 ms off the truth.
WiggleSetup MakeSetup() { return SetupFrom(ShortWiggle().dataset, 0.015); }

// Every fifth frame's corners in reverse order, and its PnP pose as a detector would then
// give it: a board's grid maps onto itself under a half turn about its normal, so the
// reversed corners fit the board turned by 180° about its centre, T_c_board · F, perfectly.
// Returns the number of frames corrupted.
int MisorderEveryFifthFrame(WiggleSetup* s) {
  const ChessboardGeometry board = ExtrinsicFrameOptions().board;
  const Rigid3d F(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d((board.cols - 1) * board.square_size, (board.rows - 1) * board.square_size, 0));
  int corrupted = 0;
  for (size_t i = 0; i < s->frames.size(); i += 5, ++corrupted) {
    std::reverse(s->frames[i].corners.begin(), s->frames[i].corners.end());
    s->frames[i].T_c_board = s->frames[i].T_c_board * F;
  }
  return corrupted;
}

// Measured on seed 0 (the short wiggle): T_b_c 1.07 mm / 0.17° with a 1σ of 0.58 mm /
// 0.095° (the 4 s wiggle turns the body by ±0.1 rad only; the 30 s one of the targets reaches
// 0.05–0.5 mm), td 0.27 ms from 15 ms off (1σ 0.4 ms). Tolerances: 2 mm / 0.3° and 1 ms, and
// each error within 3.5σ (the σ must mean what it says); a wrong frame convention, td sign or
// interpolation gives centimetres, degrees and the whole 15 ms.
TEST(ExtrinsicRefinement, RecoversTheMountAndTheLatencyFromAFarStart) {
  WiggleSetup s = MakeSetup();
  ASSERT_GE(s.frames.size(), 60u);
  InitializeJointRefinement(s.frames, ExtrinsicRansacOptions(), &s.input);
  const ExtrinsicRefinementResult r = RefineExtrinsicJointly(s.frames, s.input);
  double dt = 0.0, dr = 0.0;
  TransformError(r.T_b_c, s.truth, &dt, &dr);
  EXPECT_LT(dt, 0.002);
  EXPECT_LT(dr, 0.3 * kDeg);
  EXPECT_NEAR(r.td_s, s.true_td_s, 0.001);
  ASSERT_TRUE(r.covariance_ok);
  EXPECT_LT(std::abs(r.td_s - s.true_td_s), 3.5 * r.td_sigma_s);
  EXPECT_LT(dt, 3.5 * r.T_b_c_sigma.translation.norm());
  EXPECT_LT(dr, 3.5 * r.T_b_c_sigma.rotation.norm());
  EXPECT_TRUE(r.static_rig);
  EXPECT_EQ(r.frames_rejected, 0);
  EXPECT_LT(r.rms_px, 0.6);  // the corners fit to their noise (0.2–0.4 px measured)
  // The rig offset found is the identity (freedog-sim's mocap object is the corner frame).
  TransformError(r.T_rig_board, Rigid3d(), &dt, &dr);
  EXPECT_LT(dt, 0.002);
}

// A fifth of the frames with their corners in reverse order (MisorderEveryFifthFrame): the start (RANSAC,
// then AX = XB on its inliers) and the joint refinement reject them, and the answer stays as good as the
// clean one on the frames left (measured 1.48 mm / 0.24°, 1σ 0.68 mm / 0.11°, td 0.08 ms;
// tolerances 2.5 mm / 0.4°, 1 ms). The 30 s wiggle's figure for the 2 mm / 0.2° target comes
// from DISABLED_FullWiggleWithMisorderedCorners.
TEST(ExtrinsicRefinement, FramesWithMisorderedCornersAreRejected) {
  WiggleSetup s = MakeSetup();
  const int corrupted = MisorderEveryFifthFrame(&s);
  InitializeJointRefinement(s.frames, ExtrinsicRansacOptions(), &s.input);
  const ExtrinsicRefinementResult r = RefineExtrinsicJointly(s.frames, s.input);
  double dt = 0.0, dr = 0.0;
  TransformError(r.T_b_c, s.truth, &dt, &dr);
  EXPECT_LT(dt, 0.0025);
  EXPECT_LT(dr, 0.4 * kDeg);
  EXPECT_NEAR(r.td_s, s.true_td_s, 0.001);
  // Every corrupted frame that mocap covers is rejected (the first one has no body sample
  // before t_stamp + td), and no other.
  int covered = 0;
  for (size_t i = 0; i < s.frames.size(); i += 5) {
    EXPECT_FALSE(r.frame_used[i]) << "frame " << i;
    covered += !std::isnan(r.frame_rms_px[i]);
  }
  EXPECT_GE(covered, corrupted - 1);
  EXPECT_EQ(r.frames_rejected, covered);
}

TEST(ExtrinsicRefinement, TooFewFramesAndWrongCornerCountsAreRefused) {
  WiggleSetup s = MakeSetup();
  InitializeJointRefinement(s.frames, ExtrinsicRansacOptions(), &s.input);
  std::vector<ExtrinsicFrame> two(s.frames.begin(), s.frames.begin() + 2);
  try {
    RefineExtrinsicJointly(two, s.input);
    FAIL() << "expected a refusal";
  } catch (const ExtrinsicCalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("fewer than 3 frames"), std::string::npos) << e.what();
  }
  s.frames[3].corners.pop_back();
  try {
    RefineExtrinsicJointly(s.frames, s.input);
    FAIL() << "expected a refusal";
  } catch (const ExtrinsicCalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("53 corners"), std::string::npos) << e.what();
  }
}

// By hand (about 40 s per seed): the 30 s wiggle_extrinsic with calibrated intrinsics (td as
// calibration.yaml's nominal, up to 20 ms off), a fifth of the frames with mis-ordered
// corners, seeds FREEDOG_SEEDS (default 0-9), camera FREEDOG_CAMERA (usb or firewire). Prints
// one line per seed and asserts the target's medians: 2 mm / 0.2°, td 1 ms.
//   FREEDOG_CAMERA=usb ./build/tests/calibration_extrinsic_test --gtest_also_run_disabled_tests
//       --gtest_filter='*FullWiggleWithMisorderedCorners'   (one line)
TEST(ExtrinsicRefinement, DISABLED_FullWiggleWithMisorderedCorners) {
  const char* seeds_env = std::getenv("FREEDOG_SEEDS");
  const char* camera_env = std::getenv("FREEDOG_CAMERA");
  int first = 0, last = 9;
  if (seeds_env) std::sscanf(seeds_env, "%d-%d", &first, &last);
  const std::string camera = camera_env ? camera_env : "usb";
  std::vector<double> dts, drs, tds;
  for (int seed = first; seed <= std::max(first, last); ++seed) {
    SimScenarioOptions options = ScenarioPreset("wiggle_extrinsic");
    std::string error;
    ASSERT_TRUE(SetCameraPreset(&options, camera, &error)) << error;
    options.camera_options.supersampling = 2;
    options.camera_options.nominal_focal_error = 0.0;
    options.camera_options.nominal_principal_point_error_px = 0.0;
    options.camera_options.nominal_distortion_error = 0.0;
    WiggleSetup s = SetupFrom(RunSimulation(RobotModel::LittleDog(), options, seed).dataset, 0.0);
    MisorderEveryFifthFrame(&s);
    InitializeJointRefinement(s.frames, ExtrinsicRansacOptions(), &s.input);
    const ExtrinsicRefinementResult r = RefineExtrinsicJointly(s.frames, s.input);
    double dt = 0.0, dr = 0.0;
    TransformError(r.T_b_c, s.truth, &dt, &dr);
    dts.push_back(dt);
    drs.push_back(dr);
    tds.push_back(std::abs(r.td_s - s.true_td_s));
    std::printf(
        "%s seed %d: %zu frames, %d rejected; T_b_c %.3f mm %.4f deg (1 sigma %.3f mm %.4f deg); "
        "td error %.3f ms (1 sigma %.3f, start %.1f ms off)\n",
        camera.c_str(), seed, s.frames.size(), r.frames_rejected, dt * 1e3, dr / kDeg,
        r.T_b_c_sigma.translation.norm() * 1e3, r.T_b_c_sigma.rotation.norm() / kDeg,
        (r.td_s - s.true_td_s) * 1e3, r.td_sigma_s * 1e3, (s.input.td_s - s.true_td_s) * 1e3);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  std::printf("medians: %.3f mm, %.4f deg, td %.3f ms\n", median(dts) * 1e3, median(drs) / kDeg,
              median(tds) * 1e3);
  EXPECT_LT(median(dts), 0.002);
  EXPECT_LT(median(drs), 0.2 * kDeg);
  EXPECT_LT(median(tds), 0.001);
}

}  // namespace
}  // namespace freedog
