// The latency calibration (estimation/calibration/latency_calibration.h): the phase offset on
// synthetic curves (sub-sample, both signs, refusals), and on short simulated sways with
// the USB camera (td −60 ms) and the Firewire one (+30 ms) the thesis procedure and the
// joint refinement, the sign convention t_true = t_stamp + td end to end.
#include "estimation/calibration/latency_calibration.h"

#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

// A sway's squared distance: sin² of a 2 s sway (period 1 s), sampled at rate_hz from t0.
TimeSeries Sway(double rate_hz, double t0, double t1, double shift_s) {
  TimeSeries s;
  for (double t = t0; t <= t1; t += 1.0 / rate_hz) {
    s.t_s.push_back(t);
    const double x = std::sin(M_PI * (t + shift_s));
    s.value.push_back(x * x + 0.1 * std::sin(2.3 * (t + shift_s)));
  }
  return s;
}

TEST(PhaseOffset, RecoversASubSampleShiftOfEitherSign) {
  for (double td : {-0.0373, 0.0217}) {
    // legs(t) = f(t); the image stamped t shows the scene at t + td: image(t) = f(t + td).
    const TimeSeries legs = Sway(500.0, 0.0, 12.0, 0.0);
    const TimeSeries image = Sway(15.0, 0.5, 11.5, td);
    const PhaseOffsetResult r = EstimatePhaseOffset(image, legs);
    // The grid is 1 ms; the parabola gets well below it on a smooth curve.
    EXPECT_NEAR(r.td_s, td, 2e-4) << td;
    EXPECT_GT(r.peak_correlation, 0.999);
    EXPECT_EQ(r.offsets_s.size(), r.correlation.size());
  }
}

TEST(PhaseOffset, NoSwayAndAnOffsetBeyondTheRangeAreNamed) {
  const TimeSeries legs = Sway(500.0, 0.0, 12.0, 0.0);
  TimeSeries still = Sway(15.0, 0.5, 11.5, 0.0);
  for (double& v : still.value) v = 1.0;
  try {
    EstimatePhaseOffset(still, legs);
    FAIL() << "expected a refusal";
  } catch (const LatencyCalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("no sway"), std::string::npos) << e.what();
  }
  PhaseOffsetOptions narrow;
  narrow.max_offset_s = 0.02;
  try {
    EstimatePhaseOffset(Sway(15.0, 0.5, 11.5, -0.06), legs, narrow);
    FAIL() << "expected a refusal";
  } catch (const LatencyCalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("edge"), std::string::npos) << e.what();
  }
}

TEST(PhaseOffset, NormalisedSquaredDistanceHasZeroMeanAndUnitVariance) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 100; ++i) points.emplace_back(std::sin(0.1 * i), 2.0 + 0.5 * std::cos(0.1 * i), 0.0);
  const std::vector<double> v = NormalisedSquaredDistance(points);
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  double var = 0.0;
  for (double x : v) var += (x - mean) * (x - mean);
  EXPECT_NEAR(mean, 0.0, 1e-12);
  EXPECT_NEAR(var / v.size(), 1.0, 1e-12);
}

// A 6 s sway_latency (three sway periods) with the given camera.
Dataset ShortSway(const std::string& camera) {
  SimScenarioOptions options = ScenarioPreset("sway_latency");
  options.oscillation.duration_s = 6.0;
  std::string error;
  EXPECT_TRUE(SetCameraPreset(&options, camera, &error)) << error;
  options.camera_options.supersampling = 2;
  return RunSimulation(RobotModel::LittleDog(), options, 0).dataset;
}

// Measured on seed 0: usb (td −60 ms, 15 fps) phase offset −115.3 ms, refined −60.02 ms (1σ
// 0.8 ms); firewire (+30 ms, 30 fps) phase offset −29.5 ms, refined +29.96 ms (1σ 0.7 ms). The phase
// offset leads the truth by ~60 ms on both cameras, whatever their frame rate: the joint
// encoders read the motor side of the gears, which leads the legs' output side by the
// backlash at every reversal of the sway, and the image sees the output side. Tolerances: the
// refinement within 2 ms (a 6 s sway; the 20 s one of the target reaches 1 ms) and 3σ; the
// phase offset within 80 ms (that lead plus a frame), which still tells the two cameras'
// latencies apart only through the refinement.
TEST(LatencyCalibration, ShortSwaysGiveTheLatencyOfEitherSign) {
  const RobotModel robot = RobotModel::LittleDog();
  for (const std::string camera : {"usb", "firewire"}) {
    const Dataset dataset = ShortSway(camera);
    const double truth = *dataset.truth.calibration->td_s;
    const LatencyCurves curves = ComputeLatencyCurves(dataset, robot);
    EXPECT_GE(curves.frames_tracked, static_cast<int>(0.9 * dataset.frames.size())) << camera;
    EXPECT_EQ(curves.corners_tracked, 54) << camera;
    const PhaseOffsetResult phase = EstimatePhaseOffset(curves.image, curves.legs);
    EXPECT_NEAR(phase.td_s, truth, 0.080) << camera;
    const ExtrinsicRefinementResult refined =
        RefineLatencyJointly(dataset, phase.td_s, ExtrinsicFrameOptions(), SwayRefinementOptions());
    std::printf("%s: true td %.1f ms, phase offset %.2f ms, refined %.3f ms (1 sigma %.3f)\n", camera.c_str(),
                truth * 1e3, phase.td_s * 1e3, refined.td_s * 1e3, refined.td_sigma_s * 1e3);
    EXPECT_NEAR(refined.td_s, truth, 0.002) << camera;
    ASSERT_TRUE(refined.covariance_ok) << camera;
    EXPECT_LT(std::abs(refined.td_s - truth), 3.0 * refined.td_sigma_s + 1e-4) << camera;
  }
}

}  // namespace
}  // namespace freedog
