// Synthetic kinematic walking trials for the odometry tests: the body follows a known
// trajectory, stance feet hold the ground (point feet: fixed centres; spherical feet: rolling
// without slip, the foot centre moving by dphi x r n as the lower leg turns, so the contact
// point of the sphere never slides), swing feet follow a smooth arc, and the joint angles
// come from SolveLegIk at every tick.
//
//  * kCrawl: one foot at a time in the order HR, FR, HL, FL (the thesis' trial: 40 steps of
//    8 cm, 1.375 s each, 55 s, body 0.8 m). Each step starts with all four feet down while
//    the body shifts sideways over the coming support triangle, then the foot swings.
//  * kTrot: diagonal pairs (FL+HR, FR+HL) swing alternately with no four-foot phase, so
//    exactly two feet are in stance at every tick except the hand-over ticks.
// The body moves forward at constant speed with an optional roll/pitch/yaw wiggle.
// Ground: the plane z = 0 (foot centres at z = r in stance).
#ifndef FREEDOG_TESTS_ESTIMATION_ODOMETRY_SYNTHETIC_CRAWL_H_
#define FREEDOG_TESTS_ESTIMATION_ODOMETRY_SYNTHETIC_CRAWL_H_

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "estimation/odometry/leg_odometry.h"
#include "kinematics/rigid_transform.h"
#include "kinematics/robot_model.h"

namespace freedog {
namespace testing_util {

struct SyntheticCrawlOptions {
  enum class Gait { kCrawl, kTrot };
  enum class Feet { kPoint, kRolling };

  Gait gait = Gait::kCrawl;
  Feet feet = Feet::kRolling;
  int num_steps = 40;              // crawl: single-foot steps; trot: pair steps
  double step_length_m = 0.08;     // each foot's advance per swing
  double step_duration_s = 1.375;  // one step (crawl: shift + swing; trot: one pair's swing)
  double shift_fraction = 0.35;    // crawl: part of each step with four feet down
  double lift_height_m = 0.03;
  double body_shift_m = 0.015;  // crawl: lateral shift towards the support triangle
  double rate_hz = 100.0;
  // Rolling integration sub-steps per tick: the truth is integrated 4x finer than the
  // 100 Hz odometry, so the models are not graded against their own discretisation.
  int substeps = 4;
  double roll_amplitude_rad = 0.0;
  double pitch_amplitude_rad = 0.0;
  double yaw_amplitude_rad = 0.0;
  double wiggle_period_s = 2.3;
  double foot_depth_m = 0.14;  // nominal foot-centre depth below the body origin
  // Optional slip: stance foot `slip_leg` (-1: none) slides by slip_distance_m along +x at
  // constant speed over [slip_start_s, slip_start_s + slip_duration_s] (on top of rolling).
  int slip_leg = -1;
  double slip_start_s = 0.0;
  double slip_duration_s = 0.1;
  double slip_distance_m = 0.01;
};

struct SyntheticTick {
  int64_t t_ns = 0;
  Eigen::VectorXd q;  // joint angles, robot order
  FootFlags stance{};
  Rigid3d T_w_b;         // true body pose
  FootPositionsW p_w_f;  // true foot centres
  FootFlags slipping{};  // a stance foot slid during the interval ending at this tick
};

struct SyntheticTrial {
  std::vector<SyntheticTick> ticks;
  double distance_m = 0.0;      // body path length (forward travel plus the lateral sway)
  double net_distance_m = 0.0;  // |last body position - first|
};

// Throws std::runtime_error if a foot target is out of the legs' reach.
SyntheticTrial MakeSyntheticCrawl(const RobotModel& robot, const SyntheticCrawlOptions& options);

}  // namespace testing_util
}  // namespace freedog

#endif  // FREEDOG_TESTS_ESTIMATION_ODOMETRY_SYNTHETIC_CRAWL_H_
