#ifndef FREEDOG_DATASETS_SIM_IMU_INCREMENTS_H_
#define FREEDOG_DATASETS_SIM_IMU_INCREMENTS_H_

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kinematics/gravity.h"

namespace freedog {

// What an integrating IMU measures between two physics states: the mean angular rate and
// the mean specific force over the interval, from the sensor frame's orientation and the
// sensor point's velocity at both ends (delta-angle and delta-velocity, as a MEMS unit's
// internal averaging filter reports them).
//
// Why not MuJoCo's gyro/accelerometer sensors: they report the rate and the acceleration at
// the start of a step, before the Euler integrator's implicit joint damping changes the
// velocities. With the legs' damping that difference reaches several cm/s^2 at the body, so
// integrating those readings does not reproduce the simulated motion (4.4 mm/s rms over
// 0.1 s on walk_straight, seven times the accelerometer's noise). The increments here
// integrate back to the simulated trajectory exactly, up to the midpoint rotation.
class ImuIncrements {
 public:
  // Sensor state at the next physics step: q_w_i its orientation, v_w_i the velocity of the
  // sensor point in W [m/s]. The first call only starts the interval.
  void Add(double t_s, const Eigen::Quaterniond& q_w_i, const Eigen::Vector3d& v_w_i);
  // Mean rate [rad/s] and specific force [m/s^2] in I since the last Reset (or the first
  // state). Valid once two states were added.
  bool has_interval() const { return duration_s_ > 0.0; }
  Eigen::Vector3d mean_rate() const { return rate_sum_ / duration_s_; }
  Eigen::Vector3d mean_specific_force() const { return force_sum_ / duration_s_; }
  // Starts a new interval at the last state added.
  void Reset();

  void set_gravity(const Eigen::Vector3d& g_w) { g_w_ = g_w; }

 private:
  bool started_ = false;
  double t_prev_s_ = 0.0;
  Eigen::Quaterniond q_prev_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d g_w_ = GravityW();
  double duration_s_ = 0.0;
  Eigen::Vector3d rate_sum_ = Eigen::Vector3d::Zero();   // sum of rate * dt
  Eigen::Vector3d force_sum_ = Eigen::Vector3d::Zero();  // sum of specific force * dt
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_IMU_INCREMENTS_H_
