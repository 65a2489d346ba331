#include "kinematics/backlash_compensation.h"

#include <cmath>

namespace freedog {
namespace {

// A value uniform over an interval of this width has variance width^2 / 12.
double UniformVariance(double width) { return width * width / 12.0; }

}  // namespace

Eigen::VectorXd UncompensatedVariance(int joints, const BacklashModel& model) {
  return Eigen::VectorXd::Constant(joints, UniformVariance(model.resolution_rad) + UniformVariance(model.backlash_rad));
}

CompensatedJoints CompensateBacklash(const Eigen::VectorXd& q_motor, const Eigen::VectorXd& tau,
                                     const BacklashModel& model, double torque_threshold_nm) {
  CompensatedJoints out;
  out.q = q_motor;
  out.variance = UncompensatedVariance(static_cast<int>(q_motor.size()), model);
  if (!(model.backlash_rad > 0.0) || tau.size() != q_motor.size()) return out;
  const double known = UniformVariance(model.resolution_rad) + UniformVariance(model.spread * model.backlash_rad);
  for (Eigen::Index j = 0; j < q_motor.size(); ++j) {
    if (!std::isfinite(tau[j]) || std::abs(tau[j]) <= torque_threshold_nm) continue;
    out.q[j] -= 0.5 * model.backlash_rad * (tau[j] > 0.0 ? 1.0 : -1.0);
    out.variance[j] = known;
    ++out.compensated;
  }
  return out;
}

}  // namespace freedog
