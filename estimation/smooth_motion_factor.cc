#include "estimation/smooth_motion_factor.h"

#include <stdexcept>

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Geometry>

#include "estimation/state_blocks.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

struct SmoothMotionResidual {
  template <typename T>
  bool operator()(const T* x0, const T* x1, const T* x2, T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Vec3> p0(x0), p1(x1), p2(x2);
    const Eigen::Map<const Eigen::Quaternion<T>> q0(x0 + 3), q1(x1 + 3), q2(x2 + 3);
    const T inv_dt1 = T(1.0 / dt1), inv_dt2 = T(1.0 / dt2), k = T(2.0 / (dt1 + dt2));
    const Vec3 a = ((p2 - p1) * inv_dt2 - (p1 - p0) * inv_dt1) * k;
    const Vec3 w_before = QuaternionLog<T>(Eigen::Quaternion<T>(q0.conjugate() * q1)) * inv_dt1;
    const Vec3 w_after = QuaternionLog<T>(Eigen::Quaternion<T>(q1.conjugate() * q2)) * inv_dt2;
    const Vec3 alpha = (w_after - w_before) * k;
    for (int i = 0; i < 3; ++i) {
      residual[i] = a(i) * T(1.0 / sigma_a);
      residual[3 + i] = alpha(i) * T(1.0 / sigma_alpha);
    }
    return true;
  }
  double dt1, dt2, sigma_a, sigma_alpha;
};

}  // namespace

ceres::CostFunction* MakeSmoothMotionFactor(double dt1, double dt2, double sigma_acceleration,
                                            double sigma_angular_acceleration) {
  if (!(dt1 > 0.0) || !(dt2 > 0.0) || !(sigma_acceleration > 0.0) || !(sigma_angular_acceleration > 0.0))
    throw std::invalid_argument("MakeSmoothMotionFactor: intervals and sigmas must be > 0");
  return new ceres::AutoDiffCostFunction<SmoothMotionResidual, 6, kPoseSize, kPoseSize, kPoseSize>(
      new SmoothMotionResidual{dt1, dt2, sigma_acceleration, sigma_angular_acceleration});
}

}  // namespace freedog
