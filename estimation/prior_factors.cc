#include "estimation/prior_factors.h"

#include <algorithm>
#include <cmath>

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Cholesky>

#include "estimation/state_blocks.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

struct PosePriorResidual {
  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p(pose);
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
    Eigen::Matrix<T, 6, 1> d;
    d.template head<3>() = p - p0.cast<T>();
    d.template tail<3>() = QuaternionLog<T>(Eigen::Quaternion<T>(q0.cast<T>().conjugate() * q));
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = L.cast<T>() * d;
    return true;
  }
  Eigen::Vector3d p0;
  Eigen::Quaterniond q0;
  Matrix6d L;
};

struct SpeedBiasPriorResidual {
  template <typename T>
  bool operator()(const T* sb, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 9, 1>> x(sb);
    Eigen::Map<Eigen::Matrix<T, 9, 1>> r(residual);
    r = L.cast<T>() * (x - x0.cast<T>());
    return true;
  }
  Vector9d x0;
  Matrix9d L;
};

struct ImuGapResidual {
  template <typename T>
  bool operator()(const T* sb_i, const T* sb_j, T* residual) const {
    for (int k = 0; k < 9; ++k) residual[k] = (sb_j[k] - sb_i[k]) * T(inv_sigma[k]);
    return true;
  }
  Vector9d inv_sigma;
};

}  // namespace

ceres::CostFunction* MakePosePriorFactor(const Rigid3d& T_w_b, const Matrix6d& sqrt_information) {
  auto* r = new PosePriorResidual{T_w_b.t, T_w_b.q.normalized(), sqrt_information};
  return new ceres::AutoDiffCostFunction<PosePriorResidual, 6, kPoseSize>(r);
}

ceres::CostFunction* MakeSpeedBiasPriorFactor(const Vector9d& speed_bias, const Matrix9d& sqrt_information) {
  auto* r = new SpeedBiasPriorResidual{speed_bias, sqrt_information};
  return new ceres::AutoDiffCostFunction<SpeedBiasPriorResidual, 9, kSpeedBiasSize>(r);
}

ceres::CostFunction* MakeImuGapFactor(double dt, double velocity_random_walk, double gyro_bias_random_walk,
                                      double accel_bias_random_walk) {
  // A random walk of density s over dt has standard deviation s sqrt(dt); dt is floored at
  // 1 ms so that a degenerate interval cannot make the factor infinitely stiff.
  const double sqrt_dt = std::sqrt(std::max(dt, 1e-3));
  auto* r = new ImuGapResidual;
  for (int k = 0; k < 3; ++k) {
    r->inv_sigma[k] = 1.0 / (velocity_random_walk * sqrt_dt);
    r->inv_sigma[3 + k] = 1.0 / (gyro_bias_random_walk * sqrt_dt);
    r->inv_sigma[6 + k] = 1.0 / (accel_bias_random_walk * sqrt_dt);
  }
  return new ceres::AutoDiffCostFunction<ImuGapResidual, 9, kSpeedBiasSize, kSpeedBiasSize>(r);
}

Eigen::MatrixXd SqrtInformation(const Eigen::MatrixXd& covariance) {
  const Eigen::MatrixXd information = covariance.inverse();
  return Eigen::LLT<Eigen::MatrixXd>(0.5 * (information + information.transpose())).matrixU();
}

}  // namespace freedog
