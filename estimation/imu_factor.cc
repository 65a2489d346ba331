#include "estimation/imu_factor.h"

#include <utility>

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "estimation/state_blocks.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

// Forster eq. 45 with the first-order bias correction of eq. 44. The preintegrated
// quantities are constants of the functor (double), only the states are T.
class ImuResidualFunctor {
 public:
  ImuResidualFunctor(std::shared_ptr<const ImuPreintegration> preintegration,
                     const Eigen::Matrix<double, 15, 15>& sqrt_information)
      : pre_(std::move(preintegration)), sqrt_information_(sqrt_information) {}

  template <typename T>
  bool Unwhitened(const T* pose_i, const T* speed_bias_i, const T* pose_j, const T* speed_bias_j,
                  T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    using Quat = Eigen::Quaternion<T>;
    const Eigen::Map<const Vec3> p_i(pose_i), p_j(pose_j);
    const Eigen::Map<const Quat> q_i(pose_i + 3), q_j(pose_j + 3);
    const Eigen::Map<const Vec3> v_i(speed_bias_i), bg_i(speed_bias_i + 3), ba_i(speed_bias_i + 6);
    const Eigen::Map<const Vec3> v_j(speed_bias_j), bg_j(speed_bias_j + 3), ba_j(speed_bias_j + 6);
    Eigen::Map<Eigen::Matrix<T, 15, 1>> r(residual);

    const Vec3 dbg = bg_i - pre_->linearization_gyro_bias().cast<T>();
    const Vec3 dba = ba_i - pre_->linearization_accel_bias().cast<T>();
    const T dt = T(pre_->sum_dt());
    const Vec3 g = GravityW<T>();

    // Bias-corrected deltas (Forster eq. 44).
    const Quat dq_corrected =
        pre_->delta_q().cast<T>() * QuaternionExp<T>(Vec3(pre_->dR_dbg().cast<T>() * dbg));
    const Vec3 dv_corrected =
        pre_->delta_v().cast<T>() + pre_->dv_dbg().cast<T>() * dbg + pre_->dv_dba().cast<T>() * dba;
    const Vec3 dp_corrected =
        pre_->delta_p().cast<T>() + pre_->dp_dbg().cast<T>() * dbg + pre_->dp_dba().cast<T>() * dba;

    const Quat q_i_inv = q_i.conjugate();
    r.template segment<3>(kImuDp) =
        q_i_inv * Vec3(p_j - p_i - v_i * dt - T(0.5) * dt * dt * g) - dp_corrected;
    r.template segment<3>(kImuDphi) = QuaternionLog<T>(dq_corrected.conjugate() * (q_i_inv * q_j));
    r.template segment<3>(kImuDv) = q_i_inv * Vec3(v_j - v_i - g * dt) - dv_corrected;
    r.template segment<3>(kImuDbg) = bg_j - bg_i;
    r.template segment<3>(kImuDba) = ba_j - ba_i;
    return true;
  }

  template <typename T>
  bool operator()(const T* pose_i, const T* speed_bias_i, const T* pose_j, const T* speed_bias_j,
                  T* residual) const {
    Eigen::Matrix<T, 15, 1> r;
    Unwhitened(pose_i, speed_bias_i, pose_j, speed_bias_j, r.data());
    Eigen::Map<Eigen::Matrix<T, 15, 1>> whitened(residual);
    whitened = sqrt_information_.cast<T>() * r;
    return true;
  }

 private:
  std::shared_ptr<const ImuPreintegration> pre_;
  Eigen::Matrix<double, 15, 15> sqrt_information_;
};

}  // namespace

Eigen::Matrix<double, 15, 15> ImuSqrtInformation(const ImuPreintegration& preintegration) {
  const Eigen::Matrix<double, 15, 15>& cov = preintegration.covariance();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 15, 15>> solver(0.5 * (cov + cov.transpose()));
  const Eigen::Matrix<double, 15, 1> d = solver.eigenvalues().cwiseMax(kImuCovarianceFloor);
  return d.cwiseInverse().cwiseSqrt().asDiagonal() * solver.eigenvectors().transpose();
}

Eigen::Matrix<double, 15, 1> ImuResidual(const ImuPreintegration& preintegration, const double* pose_i,
                                         const double* speed_bias_i, const double* pose_j,
                                         const double* speed_bias_j) {
  // A non-owning shared_ptr: the functor only lives for this call.
  const ImuResidualFunctor functor(
      std::shared_ptr<const ImuPreintegration>(std::shared_ptr<void>(), &preintegration),
      Eigen::Matrix<double, 15, 15>::Identity());
  Eigen::Matrix<double, 15, 1> r;
  functor.Unwhitened(pose_i, speed_bias_i, pose_j, speed_bias_j, r.data());
  return r;
}

ceres::CostFunction* MakeImuFactor(std::shared_ptr<const ImuPreintegration> preintegration) {
  const Eigen::Matrix<double, 15, 15> sqrt_information = ImuSqrtInformation(*preintegration);
  return new ceres::AutoDiffCostFunction<ImuResidualFunctor, 15, kPoseSize, kSpeedBiasSize, kPoseSize,
                                         kSpeedBiasSize>(
      new ImuResidualFunctor(std::move(preintegration), sqrt_information));
}

}  // namespace freedog
