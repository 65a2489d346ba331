#include "estimation/target_point_factor.h"

#include <stdexcept>
#include <vector>

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "estimation/state_blocks.h"
#include "kinematics/rigid_transform.h"
#include "kinematics/rotation.h"
#include "vision/camera_model.h"

namespace freedog {
namespace {

template <typename T>
Rigid3<T> PoseOf(const T* block) {
  return Rigid3<T>(Eigen::Map<const Eigen::Quaternion<T>>(block + 3),
                   Eigen::Map<const Eigen::Matrix<T, 3, 1>>(block));
}

// W of point k (TargetPointsMeasurement::sqrt_information).
Eigen::Matrix2d Whitener(const TargetPointsMeasurement& m, size_t k) {
  return m.sqrt_information.empty() ? Eigen::Matrix2d::Identity() / m.sigma_px : m.sqrt_information[k];
}

// The target frame in the camera, T_c_t = (T_w_b(s) C(s) T_b_c)^-1 T_w_t.
template <typename T>
Rigid3<T> CameraFromTarget(const TargetPointsMeasurement& m, bool corrected, const T* pose_a, const T* pose_b,
                           const Rigid3<T>& T_b_c, const T* td, const Rigid3<T>& T_w_t) {
  const T s = (T(m.t_stamp_minus_t_a_s) + td[0]) / T(m.t_b_minus_t_a_s);
  Rigid3<T> T_w_b = Interpolate<T>(PoseOf(pose_a), PoseOf(pose_b), s);
  if (corrected) {
    const T ds = s - T(m.correction_s0);
    const Eigen::Matrix<T, 3, 1> w = m.correction_w_rate.cast<T>() * ds;
    const Rigid3<T> C(m.correction_q0.cast<T>() * Eigen::Quaternion<T>(ExpSO3<T>(w)),
                      m.correction_p0.cast<T>() + m.correction_p_rate.cast<T>() * ds);
    T_w_b = T_w_b * C;
  }
  return (T_w_b * T_b_c).Inverse() * T_w_t;
}

// The residuals of m's points seen from T_w_c = T_w_b(s) C(s) T_b_c, for the target frame
// T_w_t, through `camera`; false for a point at or behind the camera.
template <typename T>
bool Residuals(const TargetPointsMeasurement& m, bool corrected, const T* pose_a, const T* pose_b,
               const Rigid3<T>& T_b_c, const T* td, const Rigid3<T>& T_w_t, const PinholeRadtan<T>& camera,
               T* residual) {
  // The point frame in the camera, composed once for all points.
  const Rigid3<T> T_c_t = CameraFromTarget(m, corrected, pose_a, pose_b, T_b_c, td, T_w_t);
  for (size_t k = 0; k < m.p_t.size(); ++k) {
    const Eigen::Matrix<T, 3, 1> p_c = T_c_t * m.p_t[k].cast<T>();
    if (!(p_c.z() > T(kMinProjectionDepth))) return false;
    const Eigen::Matrix<T, 2, 1> e = Project<T>(camera, p_c) - m.pixels[k].cast<T>();
    Eigen::Map<Eigen::Matrix<T, 2, 1>>(residual + 2 * k) = Whitener(m, k).cast<T>() * e;
  }
  return true;
}

struct TargetPointsResidual {
  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, const T* T_b_c_block, const T* td, const T* T_w_r_block,
                  const T* T_r_t_block, const T* intrinsics, T* residual) const {
    return Residuals<T>(m, corrected, pose_a, pose_b, PoseOf(T_b_c_block), td,
                        PoseOf(T_w_r_block) * PoseOf(T_r_t_block), PinholeRadtan<T>::FromArray(intrinsics),
                        residual);
  }
  TargetPointsMeasurement m;
  bool corrected = false;
};

bool HasCorrection(const TargetPointsMeasurement& m) {
  return !m.correction_q0.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs(), 0.0) ||
         !m.correction_p0.isZero(0.0) || !m.correction_w_rate.isZero(0.0) || !m.correction_p_rate.isZero(0.0);
}

// The online variants (intrinsics and rig offset held; the marker pose a block, or fixed),
// with analytic Jacobians: Jets over the blocks' 29 parameters cost 20 us an image, most of
// the window's Jacobian time with the camera (bench_estimator). With right perturbations on
// the PoseManifold tangents (p + dp, q Exp(dtheta)), and T_w_c = T_w_b(s) T_b_c perturbed as
// (R_w_c Exp(eps), t_w_c + dt), every point's p_c = R_w_c^T (T_w_m p - t_w_c) moves by
//   d p_c = [p_c]x eps - R_w_c^T dt + R_w_c^T (dp_m - R_w_m [p]x dtheta_m),
// and (eps, dt) come from the blocks through the slerp of the bracket (Sola et al., "A micro
// Lie theory", 2018, for the SO(3) Jacobians Jr, Jl):
//   R(s) = R_a Exp(s phi), phi = Log(R_a^T R_b), p(s) = (1 - s) p_a + s p_b,
//   eta(R(s)) = (Exp(s phi)^T - s Jr(s phi) Jl^-1(phi)) dtheta_a + s Jr(s phi) Jr^-1(phi) dtheta_b
//             + phi ds,
// the IMU correction C(s) = (R_0 Exp(w (s - s0)), p_0 + p_rate (s - s0)) moving with s, and
// ds = dtd / (t_b - t_a). The tangent Jacobians are returned in ambient form through the
// manifold's MinusJacobian (J_tangent MinusJacobian(x) PlusJacobian(x) = J_tangent), so the
// factor must be used with PoseManifold on its pose blocks, as the window does.
class MarkerPointsCost final : public ceres::CostFunction {
 public:
  MarkerPointsCost(const TargetPointsMeasurement& m, const PinholeRadtand& camera,
                   const std::optional<Rigid3d>& T_w_m)
      : m_(m), corrected_(HasCorrection(m)), camera_(camera), T_w_m_(T_w_m) {
    set_num_residuals(2 * static_cast<int>(m.p_t.size()));
    std::vector<int32_t>* sizes = mutable_parameter_block_sizes();
    *sizes = {kPoseSize, kPoseSize, kPoseSize, 1};
    if (!T_w_m_) sizes->push_back(kPoseSize);
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const std::vector<int32_t>& sizes = parameter_block_sizes();
    bool any_jacobian = false;
    for (size_t b = 0; jacobians && b < sizes.size(); ++b) any_jacobian = any_jacobian || jacobians[b];
    const Rigid3d T_w_m = T_w_m_ ? *T_w_m_ : PoseOf(x[4]);
    // Ceres evaluates residuals alone at every trial step.
    if (!any_jacobian) {
      const Rigid3d T_c_m = CameraFromTarget<double>(m_, corrected_, x[0], x[1], PoseOf(x[2]), x[3], T_w_m);
      return Residuals(T_c_m, residuals);
    }
    using Mat3 = Eigen::Matrix3d;
    using Mat37 = Eigen::Matrix<double, 3, kPoseSize>;
    using Mat67 = Eigen::Matrix<double, 6, kPoseSize, Eigen::RowMajor>;
    const Rigid3d A = PoseOf(x[0]), B = PoseOf(x[1]), T_b_c = PoseOf(x[2]);
    const double s = (m_.t_stamp_minus_t_a_s + x[3][0]) / m_.t_b_minus_t_a_s;
    const Eigen::Vector3d phi = QuaternionLog<double>(A.q.conjugate() * B.q);
    const Mat3 R_s_rel = QuaternionExp<double>(Eigen::Vector3d(s * phi)).toRotationMatrix();
    const Mat3 R_s = A.q.toRotationMatrix() * R_s_rel;
    const double u = s - m_.correction_s0;
    const Mat3 R_c = (m_.correction_q0 * QuaternionExp<double>(Eigen::Vector3d(m_.correction_w_rate * u)))
                         .toRotationMatrix();
    const Eigen::Vector3d p_corr = m_.correction_p0 + m_.correction_p_rate * u;
    const Mat3 R_b_c = T_b_c.q.toRotationMatrix();
    const Mat3 R_w_b = R_s * R_c;
    const Mat3 R_w_c = R_w_b * R_b_c;
    const Mat3 R_c_w = R_w_c.transpose();
    const Eigen::Vector3d v = R_c * T_b_c.t + p_corr;  // the camera from the interpolated frame
    const Eigen::Vector3d t_w_c = R_s * v + A.t + s * (B.t - A.t);
    const Mat3 R_w_m = T_w_m.q.toRotationMatrix();

    // (eps, dt) of T_w_c per unit of the interpolated rotation's perturbation eta.
    const Mat3 K_eps = (R_c * R_b_c).transpose();
    const Mat3 K_t = -R_s * Hat(v);
    const Mat3 H_a = R_s_rel.transpose() - s * RightJacobianSO3<double>(Eigen::Vector3d(s * phi)) *
                                               LeftJacobianInverseSO3<double>(phi);
    const Mat3 H_b =
        s * RightJacobianSO3<double>(Eigen::Vector3d(s * phi)) * RightJacobianInverseSO3<double>(phi);
    // Tangent (eps, dt) Jacobians of the three poses, then in ambient form; dt already seen
    // from the camera (R_c_w dt).
    Eigen::Matrix<double, 3, 6> eps_tan[3], dt_tan[3];
    eps_tan[0] << Mat3::Zero(), K_eps * H_a;
    dt_tan[0] << (1.0 - s) * Mat3::Identity(), K_t * H_a;
    eps_tan[1] << Mat3::Zero(), K_eps * H_b;
    dt_tan[1] << s * Mat3::Identity(), K_t * H_b;
    eps_tan[2] << Mat3::Zero(), Mat3::Identity();
    dt_tan[2] << R_w_b, Mat3::Zero();
    const PoseManifold manifold;
    Mat37 eps_amb[3], dt_amb[3];
    for (int b = 0; b < 3; ++b) {
      Mat67 minus;
      manifold.MinusJacobian(x[b], minus.data());
      eps_amb[b] = eps_tan[b] * minus;
      dt_amb[b] = R_c_w * dt_tan[b] * minus;
    }
    // td through s: the slerp, the chord, the correction's rotation and position.
    const double ds = 1.0 / m_.t_b_minus_t_a_s;
    const Eigen::Vector3d eps_td = ds * (K_eps * phi + R_b_c.transpose() * m_.correction_w_rate);
    const Eigen::Vector3d dt_td =
        ds * R_c_w *
        (K_t * phi + (B.t - A.t) + R_s * (m_.correction_p_rate - R_c * Hat(T_b_c.t) * m_.correction_w_rate));
    // d dtheta_m / d q_m: the rotation rows of the marker's MinusJacobian.
    Eigen::Matrix<double, 3, 4> marker_q = Eigen::Matrix<double, 3, 4>::Zero();
    if (!T_w_m_) {
      Mat67 minus;
      manifold.MinusJacobian(x[4], minus.data());
      marker_q = minus.bottomRightCorner<3, 4>();
    }
    const Mat3 R_c_m = R_c_w * R_w_m;

    for (size_t k = 0; k < m_.p_t.size(); ++k) {
      const Eigen::Vector3d& p = m_.p_t[k];
      const Eigen::Vector3d p_c = R_c_w * (R_w_m * p + T_w_m.t - t_w_c);
      if (!(p_c.z() > kMinProjectionDepth)) return false;
      Eigen::Matrix<double, 2, 3> J_pixel;
      const Eigen::Vector2d pixel = ProjectWithJacobians(camera_, p_c, &J_pixel, nullptr);
      const Eigen::Matrix2d W = Whitener(m_, k);
      Eigen::Map<Eigen::Vector2d>(residuals + 2 * k) = W * (pixel - m_.pixels[k]);
      const Eigen::Matrix<double, 2, 3> G = W * J_pixel;
      const Mat3 P = Hat(p_c);
      for (int b = 0; b < 3; ++b) {
        if (!jacobians[b]) continue;
        Eigen::Map<Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor>>(jacobians[b] + 2 * k * kPoseSize) =
            G * (P * eps_amb[b] - dt_amb[b]);
      }
      if (jacobians[3]) {
        const Eigen::Vector2d j = G * (P * eps_td - dt_td);
        jacobians[3][2 * k] = j.x();
        jacobians[3][2 * k + 1] = j.y();
      }
      if (!T_w_m_ && jacobians[4]) {
        Eigen::Map<Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor>> J(jacobians[4] + 2 * k * kPoseSize);
        J.leftCols<3>() = G * R_c_w;
        J.rightCols<4>() = -G * R_c_m * Hat(p) * marker_q;
      }
    }
    return true;
  }

 private:
  bool Residuals(const Rigid3d& T_c_m, double* residuals) const {
    for (size_t k = 0; k < m_.p_t.size(); ++k) {
      const Eigen::Vector3d p_c = T_c_m * m_.p_t[k];
      if (!(p_c.z() > kMinProjectionDepth)) return false;
      const Eigen::Vector2d pixel = ProjectWithJacobians(camera_, p_c, nullptr, nullptr);
      Eigen::Map<Eigen::Vector2d>(residuals + 2 * k) = Whitener(m_, k) * (pixel - m_.pixels[k]);
    }
    return true;
  }

  TargetPointsMeasurement m_;
  bool corrected_;
  PinholeRadtand camera_;
  std::optional<Rigid3d> T_w_m_;
};

}  // namespace

void CheckMeasurement(const TargetPointsMeasurement& measurement) {
  if (measurement.p_t.empty() || measurement.p_t.size() != measurement.pixels.size())
    throw std::invalid_argument("MakeTargetPointsFactor: need one pixel per point, at least one point");
  if (!(measurement.t_b_minus_t_a_s > 0.0) || !(measurement.sigma_px > 0.0))
    throw std::invalid_argument("MakeTargetPointsFactor: t_b - t_a and sigma_px must be > 0");
  if (!measurement.sqrt_information.empty()) {
    if (measurement.sqrt_information.size() != measurement.p_t.size())
      throw std::invalid_argument("MakeTargetPointsFactor: sqrt_information needs one matrix per point");
    for (const Eigen::Matrix2d& W : measurement.sqrt_information) {
      if (!W.allFinite()) throw std::invalid_argument("MakeTargetPointsFactor: non-finite sqrt_information");
    }
  }
}

Eigen::Matrix2d TargetPointsMeasurement::SqrtInformation(const Eigen::Matrix2d& covariance) {
  // Σ⁻¹ = L Lᵀ (Cholesky), W = Lᵀ: WᵀW = L Lᵀ.
  const Eigen::Matrix2d information = covariance.inverse();
  return information.llt().matrixL().transpose();
}

ceres::CostFunction* MakeMarkerPointsFactor(const TargetPointsMeasurement& measurement,
                                            const PinholeRadtand& camera,
                                            const std::optional<Rigid3d>& T_w_m) {
  CheckMeasurement(measurement);
  if (T_w_m) return new MarkerPointsCost(measurement, camera, T_w_m);
  return new MarkerPointsCost(measurement, camera, std::nullopt);
}

ceres::CostFunction* MakeTargetPointsFactor(const TargetPointsMeasurement& measurement) {
  CheckMeasurement(measurement);
  return new ceres::AutoDiffCostFunction<TargetPointsResidual, ceres::DYNAMIC, kPoseSize, kPoseSize,
                                         kPoseSize, 1, kPoseSize, kPoseSize, kTargetPointIntrinsicsSize>(
      new TargetPointsResidual{measurement, HasCorrection(measurement)},
      2 * static_cast<int>(measurement.p_t.size()));
}

}  // namespace freedog
