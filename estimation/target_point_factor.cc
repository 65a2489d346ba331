#include "estimation/target_point_factor.h"

#include <array>
#include <stdexcept>
#include <vector>

#include <ceres/autodiff_cost_function.h>
#include <ceres/jet.h>
#include <Eigen/Geometry>

#include "estimation/state_blocks.h"
#include "kinematics/rigid_transform.h"
#include "vision/camera_model.h"

namespace freedog {
namespace {

template <typename T>
Rigid3<T> PoseOf(const T* block) {
  return Rigid3<T>(Eigen::Map<const Eigen::Quaternion<T>>(block + 3),
                   Eigen::Map<const Eigen::Matrix<T, 3, 1>>(block));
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
  const T inv_sigma = T(1.0 / m.sigma_px);
  for (size_t k = 0; k < m.p_t.size(); ++k) {
    const Eigen::Matrix<T, 3, 1> p_c = T_c_t * m.p_t[k].cast<T>();
    if (!(p_c.z() > T(kMinProjectionDepth))) return false;
    const Eigen::Matrix<T, 2, 1> pixel = Project<T>(camera, p_c);
    residual[2 * k] = (pixel.x() - T(m.pixels[k].x())) * inv_sigma;
    residual[2 * k + 1] = (pixel.y() - T(m.pixels[k].y())) * inv_sigma;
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

// The online variants (intrinsics and rig offset held; the marker pose a block, or fixed):
// the pose chain T_c_m is differentiated with Jets over the blocks' N parameters once per
// image, and each point through the analytic projection Jacobian (camera_model.h):
// d r / d x = J_pixel_p_c (d R / d x p + d t / d x) / sigma. Autodiff through the projection
// of every point with N-wide Jets cost four fifths of the factor (bench_estimator).
template <int N>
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
    using J = ceres::Jet<double, N>;
    const std::vector<int32_t>& sizes = parameter_block_sizes();
    // Every parameter a Jet with its own derivative slot, blocks in order.
    std::array<std::array<J, kPoseSize>, 5> blocks;
    int slot = 0;
    for (size_t b = 0; b < sizes.size(); ++b) {
      for (int i = 0; i < sizes[b]; ++i) blocks[b][i] = J(x[b][i], slot++);
    }
    const Rigid3<J> T_w_m =
        T_w_m_ ? Rigid3<J>(T_w_m_->q.cast<J>(), T_w_m_->t.cast<J>()) : PoseOf(blocks[4].data());
    const Rigid3<J> T_c_m = CameraFromTarget<J>(m_, corrected_, blocks[0].data(), blocks[1].data(),
                                                PoseOf(blocks[2].data()), blocks[3].data(), T_w_m);
    const Eigen::Matrix<J, 3, 3> R = T_c_m.q.toRotationMatrix();
    const double inv_sigma = 1.0 / m_.sigma_px;
    for (size_t k = 0; k < m_.p_t.size(); ++k) {
      const Eigen::Vector3d& p = m_.p_t[k];
      Eigen::Matrix<J, 3, 1> p_c = T_c_m.t;
      for (int r = 0; r < 3; ++r) p_c[r] += R(r, 0) * p.x() + R(r, 1) * p.y() + R(r, 2) * p.z();
      const Eigen::Vector3d p_c_value(p_c[0].a, p_c[1].a, p_c[2].a);
      if (!(p_c_value.z() > kMinProjectionDepth)) return false;
      Eigen::Matrix<double, 2, 3> J_pixel;
      const Eigen::Vector2d pixel =
          ProjectWithJacobians(camera_, p_c_value, jacobians ? &J_pixel : nullptr, nullptr);
      residuals[2 * k] = (pixel.x() - m_.pixels[k].x()) * inv_sigma;
      residuals[2 * k + 1] = (pixel.y() - m_.pixels[k].y()) * inv_sigma;
      if (!jacobians) continue;
      Eigen::Matrix<double, 3, N> dp;
      for (int r = 0; r < 3; ++r) dp.row(r) = p_c[r].v.transpose();
      const Eigen::Matrix<double, 2, N> rows = inv_sigma * J_pixel * dp;
      int offset = 0;
      for (size_t b = 0; b < sizes.size(); ++b) {
        if (jacobians[b]) {
          for (int r = 0; r < 2; ++r) {
            for (int i = 0; i < sizes[b]; ++i) jacobians[b][(2 * k + r) * sizes[b] + i] = rows(r, offset + i);
          }
        }
        offset += sizes[b];
      }
    }
    return true;
  }

 private:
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
}

ceres::CostFunction* MakeMarkerPointsFactor(const TargetPointsMeasurement& measurement,
                                            const PinholeRadtand& camera,
                                            const std::optional<Rigid3d>& T_w_m) {
  CheckMeasurement(measurement);
  if (T_w_m) return new MarkerPointsCost<3 * kPoseSize + 1>(measurement, camera, T_w_m);
  return new MarkerPointsCost<4 * kPoseSize + 1>(measurement, camera, std::nullopt);
}

ceres::CostFunction* MakeTargetPointsFactor(const TargetPointsMeasurement& measurement) {
  CheckMeasurement(measurement);
  return new ceres::AutoDiffCostFunction<TargetPointsResidual, ceres::DYNAMIC, kPoseSize, kPoseSize,
                                         kPoseSize, 1, kPoseSize, kPoseSize, kTargetPointIntrinsicsSize>(
      new TargetPointsResidual{measurement, HasCorrection(measurement)},
      2 * static_cast<int>(measurement.p_t.size()));
}

}  // namespace freedog
