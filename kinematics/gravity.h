// Gravity: the one value the simulator, the IMU models and the estimators share, so that a
// simulated accelerometer and the preintegration that reads it can never disagree.
#ifndef FREEDOG_KINEMATICS_GRAVITY_H_
#define FREEDOG_KINEMATICS_GRAVITY_H_

#include <Eigen/Core>

namespace freedog {

// Magnitude of gravity [m/s^2] (standard gravity rounded as the simulator's MuJoCo model
// states it; the world frame W has z up, so g_w = (0, 0, -kGravity)).
inline constexpr double kGravity = 9.81;

// Gravity in the world frame W [m/s^2].
template <typename T = double>
Eigen::Matrix<T, 3, 1> GravityW() {
  return Eigen::Matrix<T, 3, 1>(T(0), T(0), T(-kGravity));
}

}  // namespace freedog

#endif  // FREEDOG_KINEMATICS_GRAVITY_H_
