#include "estimation/odometry/backlash_compensation.h"

#include <cmath>

namespace freedog {
namespace {

// A value uniform over an interval of this width has variance width^2 / 12.
double UniformVariance(double width) { return width * width / 12.0; }

}  // namespace

Eigen::VectorXd UncompensatedVariance(int joints, const BacklashModel& model) {
  return Eigen::VectorXd::Constant(
      joints, UniformVariance(model.resolution_rad) + UniformVariance(model.backlash_rad));
}

CompensatedJoints CompensateBacklash(const Eigen::VectorXd& q_motor, const Eigen::VectorXd& tau,
                                     const BacklashModel& model, double torque_threshold_nm) {
  CompensatedJoints out;
  out.q = q_motor;
  out.variance = UncompensatedVariance(static_cast<int>(q_motor.size()), model);
  if (!(model.backlash_rad > 0.0) || tau.size() != q_motor.size()) return out;
  const double known =
      UniformVariance(model.resolution_rad) + UniformVariance(model.spread * model.backlash_rad);
  if (model.torque_sigma_nm > 0.0) {
    const double half = 0.5 * model.backlash_rad;
    for (Eigen::Index j = 0; j < q_motor.size(); ++j) {
      if (!std::isfinite(tau[j])) continue;
      const double m = std::erf(tau[j] / (model.torque_sigma_nm * std::sqrt(2.0)));
      out.q[j] -= half * m;
      // The loaded gear sits at +-b/2: variance (b/2)^2 (1 - m^2) about the expectation, plus
      // the spread of b where the flank is known.
      out.variance[j] = UniformVariance(model.resolution_rad) + half * half * (1.0 - m * m) +
                        UniformVariance(model.spread * model.backlash_rad) * m * m;
      if (std::abs(m) > 0.9) ++out.compensated;
    }
    return out;
  }
  for (Eigen::Index j = 0; j < q_motor.size(); ++j) {
    if (!std::isfinite(tau[j]) || std::abs(tau[j]) <= torque_threshold_nm) continue;
    out.q[j] -= 0.5 * model.backlash_rad * (tau[j] > 0.0 ? 1.0 : -1.0);
    out.variance[j] = known;
    ++out.compensated;
  }
  return out;
}

double FlankSwitchStep(double step, double tau_before, double tau_after, const BacklashModel& model,
                       double torque_margin_nm) {
  if (!(model.backlash_rad > 0.0) || step == 0.0) return 0.0;
  const double s = step > 0.0 ? 1.0 : -1.0;
  if (!std::isfinite(tau_before) || !std::isfinite(tau_after)) return 0.0;
  const bool was_not_there = s * tau_before < torque_margin_nm;
  const bool pushed_there = s * tau_after > -torque_margin_nm;
  return was_not_there && pushed_there ? s * model.backlash_rad : 0.0;
}

}  // namespace freedog
