#include "datasets/sim/body_oscillation.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "datasets/sim/simulation.h"
#include "kinematics/gravity.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace {

TEST(SimBodyOscillation, PlanFadesInFollowsTheSinusoidsAndKeepsTheFeet) {
  const RobotModel robot = RobotModel::LittleDog();
  BodyOscillationOptions options;
  options.duration_s = 10.0;
  options.amplitude_m = Eigen::Vector3d(0.0, 0.02, 0.0);
  options.period_s = Eigen::Vector3d(2.0, 2.0, 2.0);
  options.amplitude_rad = Eigen::Vector3d(0.0, 0.0, 0.1);
  options.angular_period_s = Eigen::Vector3d(2.0, 2.0, 4.0);
  const BodyOscillation motion(robot, options);
  EXPECT_NEAR(motion.duration_s(), 11.0, 1e-12);
  const MotionPlan rest = motion.PlanAt(0.0);
  EXPECT_EQ(rest.p_w_b, motion.initial_body_position());
  // t = 0.5 + 4.5 s: past the ramp, a quarter period into y's sinusoid (sin = 1 at 4.5 s).
  const MotionPlan peak = motion.PlanAt(0.5 + 4.5);
  EXPECT_NEAR(peak.p_w_b.y(), 0.02, 1e-12);
  EXPECT_EQ(peak.p_w_f, rest.p_w_f);
  const double yaw = 2.0 * std::atan2(peak.q_w_b.z(), peak.q_w_b.w());
  EXPECT_NEAR(yaw, 0.1 * std::sin(2.0 * M_PI * 4.5 / 4.0), 1e-12);
  // At the end the body is back at rest.
  EXPECT_LT((motion.PlanAt(motion.duration_s()).p_w_b - rest.p_w_b).norm(), 1e-12);
  options.amplitude_rad.x() = 1.0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
}

TEST(SimBodyOscillation, SwaySwaysTheBodyWithTheFeetPlanted) {
  const SimResult r = RunSimulation(RobotModel::LittleDog(), ScenarioPreset("sway"), 0);
  std::cout << "sway: " << r.summary.BriefReport() << "\n";
  EXPECT_FALSE(r.summary.body_touched_ground);
  EXPECT_EQ(r.summary.ik_failures, 0);
  // Relative to where the robot was put down (the start varies by a few mm per seed,
  // robot_variation.h).
  const Eigen::Vector3d p0 = r.dataset.truth.body.front().p_w_b;
  double y_min = 1.0, y_max = -1.0, x_dev = 0.0;
  for (const BodyStateSample& b : r.dataset.truth.body) {
    y_min = std::min(y_min, b.p_w_b.y() - p0.y());
    y_max = std::max(y_max, b.p_w_b.y() - p0.y());
    x_dev = std::max(x_dev, std::abs(b.p_w_b.x() - p0.x()));
  }
  // +-2 cm planned; the body overshoots by 3 mm (2.29 cm on the nominal robot, 2.28 cm on
  // the varied robot of seed 0), and a varied robot's sway centre sits up to 1.2 mm aside
  // (its centre of mass is not where the controller thinks).
  EXPECT_NEAR(0.5 * (y_max - y_min), 0.02, 0.004);
  EXPECT_NEAR(0.5 * (y_max + y_min), 0.0, 0.002);
  EXPECT_LT(x_dev, 0.005);
  EXPECT_LT(r.summary.max_height_deviation_m, 0.01);
  // The feet never leave the ground.
  int lifted = 0;
  for (const ContactSample& c : r.dataset.truth.contacts) {
    if (c.t_ns > 100000000 && std::count(c.contact.begin(), c.contact.end(), true) != 4) ++lifted;
  }
  EXPECT_EQ(lifted, 0);
  // ... and their centres stay within a few millimetres of where they came down.
  EXPECT_LT(r.summary.max_stance_foot_motion_m, 0.005);
}

TEST(SimBodyOscillation, WiggleTiltsAndTurnsTheBody) {
  const SimResult r = RunSimulation(RobotModel::LittleDog(), ScenarioPreset("wiggle"), 0);
  std::cout << "wiggle: " << r.summary.BriefReport() << "\n";
  EXPECT_FALSE(r.summary.body_touched_ground);
  EXPECT_EQ(r.summary.ik_failures, 0);
  EXPECT_GT(r.summary.max_tilt_rad, 0.1);
  double yaw_max = 0.0;
  for (const BodyStateSample& b : r.dataset.truth.body) {
    const Eigen::Vector3d x = b.q_w_b * Eigen::Vector3d::UnitX();
    yaw_max = std::max(yaw_max, std::abs(std::atan2(x.y(), x.x())));
  }
  EXPECT_NEAR(yaw_max, 0.15, 0.03);
}

// Standing still, the IMU's mean reading is gravity plus the bias truth/ reports.
TEST(SimBodyOscillation, StandingImuReadsItsTrueBias) {
  const SimResult r = RunSimulation(RobotModel::LittleDog(), ScenarioPreset("stand"), 4);
  const Dataset& d = r.dataset;
  EXPECT_LT(r.summary.max_tilt_rad, 0.01);
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero(), accel = Eigen::Vector3d::Zero();
  int n = 0;
  for (const ImuSample& s : d.imu) {
    if (s.t_ns < 1000000000) continue;  // let the robot settle
    gyro += s.gyro;
    accel += s.accel;
    ++n;
  }
  gyro /= n;
  accel /= n;
  // Gravity as the IMU sees it at the true attitude: a varied robot (robot_variation.h)
  // stands a few milliradians off level, 0.06 m/s^2 of gravity along its x and y axes.
  Eigen::Vector3d gravity_i = Eigen::Vector3d::Zero();
  for (const ImuSample& s : d.imu) {
    if (s.t_ns < 1000000000) continue;
    const BodyStateSample& b = d.truth.body.at(static_cast<size_t>(s.t_ns / 1000000));  // 1 kHz truth
    gravity_i += (b.q_w_b.conjugate() * Eigen::Vector3d(0, 0, kGravity)) / n;
  }
  const std::map<std::string, double>& truth = d.truth.calibration->noise;
  const Eigen::Vector3d b_g(truth.at("gyro_bias_initial_x"), truth.at("gyro_bias_initial_y"),
                            truth.at("gyro_bias_initial_z"));
  const Eigen::Vector3d b_a(truth.at("accel_bias_initial_x"), truth.at("accel_bias_initial_y"),
                            truth.at("accel_bias_initial_z"));
  // ~1000 samples: white noise averages to ~5e-4 rad/s and 6e-4 m/s^2; the bias walks by
  // ~6e-5 rad/s and 3e-4 m/s^2 over 10 s.
  EXPECT_LT((gyro - b_g).norm(), 2e-3);
  EXPECT_LT((accel - b_a - gravity_i).norm(), 5e-3);
  EXPECT_GT(b_g.norm(), 1e-4);  // the check is not vacuous
}

}  // namespace
}  // namespace freedog
