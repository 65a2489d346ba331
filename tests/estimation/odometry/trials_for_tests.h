// The synthetic trials shared by the odometry tests, generated once per test binary.
#ifndef FREEDOG_TESTS_ESTIMATION_ODOMETRY_TRIALS_FOR_TESTS_H_
#define FREEDOG_TESTS_ESTIMATION_ODOMETRY_TRIALS_FOR_TESTS_H_

#include "kinematics/robot_model.h"
#include "tests/estimation/odometry/synthetic_crawl.h"

namespace freedog {
namespace testing_util {

inline const RobotModel& TestRobot() {
  static const RobotModel robot = RobotModel::LittleDog();
  return robot;
}

// 40-step crawl, 8 cm steps, 55 s, point feet (stance centres fixed in W).
inline const SyntheticTrial& PointFootCrawl() {
  static const SyntheticTrial trial = [] {
    SyntheticCrawlOptions o;
    o.feet = SyntheticCrawlOptions::Feet::kPoint;
    o.roll_amplitude_rad = 0.03;
    o.pitch_amplitude_rad = 0.03;
    o.yaw_amplitude_rad = 0.03;
    return MakeSyntheticCrawl(TestRobot(), o);
  }();
  return trial;
}

// The same crawl on spherical feet rolling without slip.
inline const SyntheticTrial& RollingFootCrawl() {
  static const SyntheticTrial trial = [] {
    SyntheticCrawlOptions o;
    o.feet = SyntheticCrawlOptions::Feet::kRolling;
    o.roll_amplitude_rad = 0.03;
    o.pitch_amplitude_rad = 0.03;
    o.yaw_amplitude_rad = 0.03;
    return MakeSyntheticCrawl(TestRobot(), o);
  }();
  return trial;
}

// 40-step trot (two diagonal stance feet), rolling feet.
inline const SyntheticTrial& RollingFootTrot() {
  static const SyntheticTrial trial = [] {
    SyntheticCrawlOptions o;
    o.gait = SyntheticCrawlOptions::Gait::kTrot;
    o.feet = SyntheticCrawlOptions::Feet::kRolling;
    o.step_duration_s = 0.5;
    o.roll_amplitude_rad = 0.02;
    o.pitch_amplitude_rad = 0.02;
    o.yaw_amplitude_rad = 0.02;
    return MakeSyntheticCrawl(TestRobot(), o);
  }();
  return trial;
}

}  // namespace testing_util
}  // namespace freedog

#endif  // FREEDOG_TESTS_ESTIMATION_ODOMETRY_TRIALS_FOR_TESTS_H_
