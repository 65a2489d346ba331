#include "estimation/imu_factor.h"

#include <utility>

#include <ceres/sized_cost_function.h>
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

// The factor with analytic Jacobians (Forster et al. 2017, Appendix; the SO(3) Jacobians of
// Sola et al., "A micro Lie theory", 2018): autodiff with 32-wide Jets was the largest cost
// of the window's Jacobian evaluation (bench_estimator). With right perturbations on the
// PoseManifold tangents (p + dp, R Exp(dtheta)), a = p_j - p_i - v_i dt - g dt^2 / 2,
// b = v_j - v_i - g dt, E = dR_c^T R_i^T R_j (so r_phi = Log E) and dR_c = dR Exp(J_g dbg):
//   r_p:   dp_i -R_i^T, dtheta_i [R_i^T a]x, v_i -R_i^T dt, bg_i -dp_dbg, ba_i -dp_dba, dp_j R_i^T
//   r_phi: dtheta_i -Jr^-1(r_phi) R_j^T R_i, dtheta_j Jr^-1(r_phi),
//          bg_i -Jr^-1(r_phi) E^T Jr(J_g dbg) J_g
//   r_v:   dtheta_i [R_i^T b]x, v_i -R_i^T, bg_i -dv_dbg, ba_i -dv_dba, v_j R_i^T
//   r_bg, r_ba: -I on block i's biases, I on block j's.
// The pose columns are returned in ambient form through PoseManifold's MinusJacobian (as the
// marker factor does), so the pose blocks must carry PoseManifold, as the window's do.
class ImuCost final
    : public ceres::SizedCostFunction<15, kPoseSize, kSpeedBiasSize, kPoseSize, kSpeedBiasSize> {
 public:
  ImuCost(std::shared_ptr<const ImuPreintegration> preintegration,
          const Eigen::Matrix<double, 15, 15>& sqrt_information)
      : functor_(preintegration, sqrt_information),
        pre_(std::move(preintegration)),
        sqrt_information_(sqrt_information) {}

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    Eigen::Matrix<double, 15, 1> r;
    functor_.Unwhitened(x[0], x[1], x[2], x[3], r.data());
    Eigen::Map<Eigen::Matrix<double, 15, 1>> whitened(residuals);
    whitened = sqrt_information_ * r;
    if (!jacobians) return true;
    using Mat3 = Eigen::Matrix3d;
    const Eigen::Map<const Eigen::Vector3d> p_i(x[0]), p_j(x[2]), v_i(x[1]), v_j(x[3]);
    const Eigen::Map<const Eigen::Vector3d> bg_i(x[1] + 3);
    const Mat3 R_i = PoseRotation(x[0]).toRotationMatrix();
    const Mat3 R_j = PoseRotation(x[2]).toRotationMatrix();
    const double dt = pre_->sum_dt();
    const Eigen::Vector3d g = GravityW<double>();
    const Eigen::Vector3d a = p_j - p_i - v_i * dt - 0.5 * dt * dt * g;
    const Eigen::Vector3d b = v_j - v_i - g * dt;
    const Eigen::Vector3d gyro_correction = pre_->dR_dbg() * (bg_i - pre_->linearization_gyro_bias());
    const Mat3 R_c = (pre_->delta_q() * QuaternionExp<double>(gyro_correction)).toRotationMatrix();  // dR_c
    const Mat3 E = R_c.transpose() * R_i.transpose() * R_j;
    const Mat3 Jr_inv = RightJacobianInverseSO3<double>(Eigen::Vector3d(r.segment<3>(kImuDphi)));
    const Mat3 R_i_T = R_i.transpose();

    // Tangent Jacobians of the unwhitened residual, 15 x 6 (poses) and 15 x 9 (speed, biases).
    Eigen::Matrix<double, 15, 6> J_pose_i = Eigen::Matrix<double, 15, 6>::Zero();
    Eigen::Matrix<double, 15, 6> J_pose_j = Eigen::Matrix<double, 15, 6>::Zero();
    Eigen::Matrix<double, 15, 9> J_sb_i = Eigen::Matrix<double, 15, 9>::Zero();
    Eigen::Matrix<double, 15, 9> J_sb_j = Eigen::Matrix<double, 15, 9>::Zero();
    J_pose_i.block<3, 3>(kImuDp, 0) = -R_i_T;
    J_pose_i.block<3, 3>(kImuDp, 3) = Hat<double>(Eigen::Vector3d(R_i_T * a));
    J_pose_i.block<3, 3>(kImuDphi, 3) = -Jr_inv * R_j.transpose() * R_i;
    J_pose_i.block<3, 3>(kImuDv, 3) = Hat<double>(Eigen::Vector3d(R_i_T * b));
    J_pose_j.block<3, 3>(kImuDp, 0) = R_i_T;
    J_pose_j.block<3, 3>(kImuDphi, 3) = Jr_inv;
    J_sb_i.block<3, 3>(kImuDp, 0) = -R_i_T * dt;
    J_sb_i.block<3, 3>(kImuDp, 3) = -pre_->dp_dbg();
    J_sb_i.block<3, 3>(kImuDp, 6) = -pre_->dp_dba();
    J_sb_i.block<3, 3>(kImuDphi, 3) =
        -Jr_inv * E.transpose() * RightJacobianSO3<double>(gyro_correction) * pre_->dR_dbg();
    J_sb_i.block<3, 3>(kImuDv, 0) = -R_i_T;
    J_sb_i.block<3, 3>(kImuDv, 3) = -pre_->dv_dbg();
    J_sb_i.block<3, 3>(kImuDv, 6) = -pre_->dv_dba();
    J_sb_i.block<3, 3>(kImuDbg, 3) = -Mat3::Identity();
    J_sb_i.block<3, 3>(kImuDba, 6) = -Mat3::Identity();
    J_sb_j.block<3, 3>(kImuDv, 0) = R_i_T;
    J_sb_j.block<3, 3>(kImuDbg, 3) = Mat3::Identity();
    J_sb_j.block<3, 3>(kImuDba, 6) = Mat3::Identity();

    const PoseManifold manifold;
    // Whitened; the pose columns in ambient form.
    const auto pose_out = [&](int k, const Eigen::Matrix<double, 15, 6>& J_tangent) {
      if (!jacobians[k]) return;
      Eigen::Matrix<double, 6, kPoseSize, Eigen::RowMajor> minus;
      manifold.MinusJacobian(x[k], minus.data());
      Eigen::Map<Eigen::Matrix<double, 15, kPoseSize, Eigen::RowMajor>> J(jacobians[k]);
      J = sqrt_information_ * J_tangent * minus;
    };
    const auto speed_bias_out = [&](int k, const Eigen::Matrix<double, 15, 9>& J_sb) {
      if (!jacobians[k]) return;
      Eigen::Map<Eigen::Matrix<double, 15, kSpeedBiasSize, Eigen::RowMajor>> J(jacobians[k]);
      J = sqrt_information_ * J_sb;
    };
    pose_out(0, J_pose_i);
    speed_bias_out(1, J_sb_i);
    pose_out(2, J_pose_j);
    speed_bias_out(3, J_sb_j);
    return true;
  }

 private:
  ImuResidualFunctor functor_;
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
  return new ImuCost(std::move(preintegration), sqrt_information);
}

}  // namespace freedog
