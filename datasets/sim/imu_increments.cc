#include "datasets/sim/imu_increments.h"

#include "kinematics/rotation.h"

namespace freedog {

void ImuIncrements::Add(double t_s, const Eigen::Quaterniond& q_w_i, const Eigen::Vector3d& v_w_i) {
  if (started_ && t_s > t_prev_s_) {
    const double dt = t_s - t_prev_s_;
    // The rotation over the step, as a rate held constant (exact for the Euler integrator,
    // which turns the body at its new angular velocity for the whole step).
    const Eigen::Vector3d phi = QuaternionLog<double>(q_prev_.conjugate() * q_w_i);  // the short way round
    rate_sum_ += phi;
    // The velocity change in W, rotated into the sensor frame at the step's midpoint.
    const Eigen::Quaterniond q_mid = q_prev_ * QuaternionExp<double>(Eigen::Vector3d(0.5 * phi));
    force_sum_ += q_mid.conjugate() * (v_w_i - v_prev_ - g_w_ * dt);
    duration_s_ += dt;
  }
  started_ = true;
  t_prev_s_ = t_s;
  q_prev_ = q_w_i;
  v_prev_ = v_w_i;
}

void ImuIncrements::Reset() {
  duration_s_ = 0.0;
  rate_sum_.setZero();
  force_sum_.setZero();
}

}  // namespace freedog
