// The IMU factor between two nodes i and j (Forster et al. T-RO 2017, §VII, eq. 45).
//
// Parameter blocks (estimation/state_blocks.h): [pose_i (7), speed_bias_i (9), pose_j (7),
// speed_bias_j (9)]; the pose blocks must be given the PoseManifold. 15 residuals
// [r_p, r_phi, r_v, r_bg, r_ba] (the order of ImuPreintegration::covariance()):
//   r_phi = Log( (dR Exp(dR_dbg dbg))^T R_i^T R_j ),
//   r_v   = R_i^T (v_j - v_i - g dt) - (dv + dv_dbg dbg + dv_dba dba),
//   r_p   = R_i^T (p_j - p_i - v_i dt - g dt^2/2) - (dp + dp_dbg dbg + dp_dba dba),
//   r_bg  = bg_j - bg_i,  r_ba = ba_j - ba_i,
// with dbg = bg_i - linearisation gyro bias (same for ba), whitened by the inverse square
// root of covariance() (regularised, see ImuSqrtInformation).
#ifndef FREEDOG_ESTIMATION_IMU_FACTOR_H_
#define FREEDOG_ESTIMATION_IMU_FACTOR_H_

#include <memory>

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "estimation/imu_preintegration.h"

namespace freedog {

// Eigenvalue floor applied to covariance() before it is inverted [SI units squared]. An
// interval with few or no samples has a (nearly) singular covariance: with no sample it is
// zero, and with one sample dp and dv are driven by the same accelerometer noise (rank 12).
// Clamping the eigenvalues at this floor keeps the whitening finite (at most
// 1 / sqrt(floor) = 1e8) while leaving intervals of a few samples or more untouched: one
// 1 ms sample already gives a position variance of sigma_a^2 dt^3 / 4 ~ 1e-15 m^2 and a
// gyro-bias variance of sigma_bg^2 dt ~ 4e-13 (rad/s)^2 with the default noise figures.
inline constexpr double kImuCovarianceFloor = 1e-16;

// W with W^T W = (covariance regularised)^-1, from the eigendecomposition cov = V D V^T:
// W = max(D, floor)^-1/2 V^T. The eigendecomposition (rather than a Cholesky factor) is
// what allows the clamping, and a covariance with rounding-level negative eigenvalues is
// handled the same way.
Eigen::Matrix<double, 15, 15> ImuSqrtInformation(const ImuPreintegration& preintegration);

// The unwhitened residual above at the given blocks (the functor of the factor with
// T = double), e.g. to inspect a solution in physical units.
Eigen::Matrix<double, 15, 1> ImuResidual(const ImuPreintegration& preintegration, const double* pose_i,
                                         const double* speed_bias_i, const double* pose_j,
                                         const double* speed_bias_j);

// A new ceres::CostFunction (Ceres's Problem may own it) over the blocks above, with
// automatic derivatives. The preintegration is shared (kept alive by the cost function);
// the whitening is computed once here, so a later Repropagate of the same object changes
// the deltas the factor sees but not its weight - build a new factor after repropagating.
ceres::CostFunction* MakeImuFactor(std::shared_ptr<const ImuPreintegration> preintegration);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_IMU_FACTOR_H_
