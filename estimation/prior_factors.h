// Gaussian priors on single blocks, and the stand-in for a missing IMU interval.
//
// Pose prior: r = L (x [-] x0) with [-] the PoseManifold's Minus, [dp; dphi] (state_blocks.h):
// the known start of §4.4, or any external pose fix. Speed-bias prior: r = L (x - x0), e.g.
// "at rest, biases near zero" at the start. Gap factor: when the IMU went silent between two
// nodes (dropout), velocity and biases are tied by random walks instead of preintegration so
// the window stays connected; the legs then carry the motion alone.
#ifndef FREEDOG_ESTIMATION_PRIOR_FACTORS_H_
#define FREEDOG_ESTIMATION_PRIOR_FACTORS_H_

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "kinematics/rigid_transform.h"

namespace freedog {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector9d = Eigen::Matrix<double, 9, 1>;

// Over [pose (7)], 6 residuals. sqrt_information = L with L^T L = Sigma^-1 ([dp; dphi] order).
ceres::CostFunction* MakePosePriorFactor(const Rigid3d& T_w_b, const Matrix6d& sqrt_information);

// Over [speed_bias (9)], 9 residuals.
ceres::CostFunction* MakeSpeedBiasPriorFactor(const Vector9d& speed_bias, const Matrix9d& sqrt_information);

// Over [speed_bias_i (9), speed_bias_j (9)], 9 residuals: v, b_g and b_a random walks over
// dt seconds with the given densities (velocity [m/s/sqrt(s)], biases as the IMU's).
ceres::CostFunction* MakeImuGapFactor(double dt, double velocity_random_walk, double gyro_bias_random_walk,
                                      double accel_bias_random_walk);

// L with L^T L = covariance^-1 (upper Cholesky factor of the information).
Eigen::MatrixXd SqrtInformation(const Eigen::MatrixXd& covariance);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_PRIOR_FACTORS_H_
