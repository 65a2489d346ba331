// The fused estimator on a rigid synthetic crawl (tests/estimation/odometry/synthetic_crawl.h): exact
// joint angles from IK, stance feet that hold the ground (point feet fixed, spherical feet
// rolling without slip), an IMU that integrates to the body trajectory, the onboard
// orientation exact. On such data an unbiased estimator of this model ends where the body
// is, so these runs separate the estimator's own error from the simulator's contact
// physics (whose sphere feet both roll and creep).
#include <cstdlib>

#include <gtest/gtest.h>

#include "datasets/dataset.h"
#include "datasets/sim/imu_increments.h"
#include "estimation/fused_leg_imu_estimator.h"
#include "kinematics/gravity.h"
#include "tests/estimation/odometry/synthetic_crawl.h"
#include "tests/estimation/short_runs.h"

namespace freedog {
namespace {

using testing_util::MakeSyntheticCrawl;
using testing_util::SyntheticCrawlOptions;
using testing_util::SyntheticTrial;

// joints.csv, imu.csv (interval means, orientation) and truth from a synthetic trial; the
// calibration states a near-perfect IMU and encoders, no backlash.
Dataset SyntheticDataset(const RobotModel& robot, const SyntheticTrial& trial) {
  Dataset ds;
  ds.joint_names = robot.joint_names();
  ds.foot_names = robot.foot_names();
  ds.calibration.noise["encoder_backlash"] = 0.0;
  ds.calibration.noise["encoder_resolution"] = 1e-6;
  ds.calibration.noise["gyro_noise_density"] = 1e-4;
  ds.calibration.noise["accel_noise_density"] = 1e-4;
  const auto& ticks = trial.ticks;
  ImuIncrements increments;
  for (size_t i = 0; i < ticks.size(); ++i) {
    // Body velocity by central differences of the 100 Hz poses.
    const size_t a = i == 0 ? 0 : i - 1, b = i + 1 < ticks.size() ? i + 1 : i;
    const Eigen::Vector3d v =
        (ticks[b].T_w_b.t - ticks[a].T_w_b.t) / (1e-9 * static_cast<double>(ticks[b].t_ns - ticks[a].t_ns));
    JointSample j;
    j.t_ns = ticks[i].t_ns;
    j.q = ticks[i].q;
    ds.joints.push_back(j);
    increments.Add(1e-9 * static_cast<double>(ticks[i].t_ns), ticks[i].T_w_b.q, v);
    ImuSample s;
    s.t_ns = ticks[i].t_ns;
    s.orientation = ticks[i].T_w_b.q;
    if (increments.has_interval()) {
      s.gyro = increments.mean_rate();
      s.accel = increments.mean_specific_force();
    } else {
      s.accel = ticks[i].T_w_b.q.conjugate() * Eigen::Vector3d(0.0, 0.0, kGravity);
    }
    increments.Reset();
    ds.imu.push_back(s);
    BodyStateSample body;
    body.t_ns = ticks[i].t_ns;
    body.p_w_b = ticks[i].T_w_b.t;
    body.q_w_b = ticks[i].T_w_b.q;
    body.v_w_b = v;
    ds.truth.body.push_back(body);
  }
  return ds;
}

// Final position error of the fused estimate [m] (estimate - truth).
Eigen::Vector3d FinalError(const Dataset& ds, bool rolling_correction) {
  FusedLegImuOptions options;
  options.use_foot_force = false;  // no feet.csv: contacts from the kinematics
  options.rolling_correction = rolling_correction;
  options.rolling_fraction = 1.0;  // the synthetic spheres roll without slip
  FusedLegImuEstimator estimator(options);
  RunThrough(ds, &estimator);
  EXPECT_EQ(estimator.fused_health().slips_released, 0);
  return estimator.trajectory().back().p - ds.truth.body.back().p_w_b;
}

// 40 steps, 0.8 m. Point feet: 0.1 mm horizontally, 0.7 mm vertically (the IMU's velocity
// by central differences is not quite the poses' derivative); 2 mm leaves room for that.
TEST(FusedSynthetic, RigidPointFeetCrawlEndsWhereTheBodyIs) {
  const RobotModel robot = RobotModel::LittleDog();
  SyntheticCrawlOptions o;
  o.feet = SyntheticCrawlOptions::Feet::kPoint;
  const Dataset ds = SyntheticDataset(robot, MakeSyntheticCrawl(robot, o));
  const Eigen::Vector3d e = FinalError(ds, false);
  EXPECT_LT(e.norm(), 0.002) << e.transpose();
}

// Rolling spheres: with the §4.2 correction the estimate is as exact (0.04 mm measured);
// without it the rolling centres' forward motion is taken for nothing and the estimate
// falls behind (5.7 cm measured), which is what the correction is for.
TEST(FusedSynthetic, RollingFeetNeedTheRollingCorrection) {
  const RobotModel robot = RobotModel::LittleDog();
  SyntheticCrawlOptions o;
  o.feet = SyntheticCrawlOptions::Feet::kRolling;
  const Dataset ds = SyntheticDataset(robot, MakeSyntheticCrawl(robot, o));
  const Eigen::Vector3d with = FinalError(ds, true);
  EXPECT_LT(with.norm(), 0.002) << with.transpose();
  const Eigen::Vector3d without = FinalError(ds, false);
  EXPECT_LT(without.x(), -0.04) << without.transpose();
}

}  // namespace
}  // namespace freedog
