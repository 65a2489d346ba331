// On-manifold IMU preintegration (Forster, Carlone, Dellaert, Scaramuzza, "On-Manifold
// Preintegration for Real-Time Visual-Inertial Odometry", T-RO 2017; "Forster" below).
//
// Between two nodes i and j the gyro and accelerometer samples are summarised by the
// preintegrated deltas (Forster eq. 33), which do not depend on the states at i and j:
//     dR_ij = prod_k Exp((w_k - b_g) dt_k)
//     dv_ij = sum_k dR_ik (a_k - b_a) dt_k
//     dp_ij = sum_k dv_ik dt_k + 1/2 dR_ik (a_k - b_a) dt_k^2
// so that  R_j = R_i dR_ij,  v_j = v_i + g dt_ij + R_i dv_ij,
//          p_j = p_i + v_i dt_ij + 1/2 g dt_ij^2 + R_i dp_ij   (Forster eq. 35-37).
// Each delta is integrated about fixed linearisation biases; a change of bias is applied to
// first order through the bias Jacobians (Forster eq. 44 and Appendix B), and Repropagate
// re-integrates the stored samples when the bias has moved too far for that.
//
// One deliberate difference from Forster's Euler step (eq. 38): the velocity and position
// increments rotate the specific force with the rotation at the middle of the sample
// interval, dR_ik Exp(w dt/2), instead of dR_ik. With the rate held constant over the
// interval this removes the velocity error of order |w| |a| dt / 2 per second that the Euler
// step accumulates (2.5 mm/s per second for |w| = 0.5 rad/s, gravity in the specific force and
// 1 kHz samples; ten times more at the 100 Hz of LittleDog's IMU). The bias Jacobians and the covariance
// below are derived for this step (comments in imu_preintegration.cc), so they stay exact for it.
//
// Frames: rate and specific force are in the body frame B (the IMU frame of LittleDog),
// specific force f = R_w_b^T (a - g) with g_w = GravityW() (kinematics/gravity.h) (datasets/sim/imu_model.h).
// Error states use the right perturbation of state_blocks.h: dR_true = dR Exp(dphi).
#ifndef FREEDOG_ESTIMATION_IMU_PREINTEGRATION_H_
#define FREEDOG_ESTIMATION_IMU_PREINTEGRATION_H_

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datasets/calibration.h"
#include "kinematics/gravity.h"
#include "kinematics/rigid_transform.h"

namespace freedog {

// Continuous-time IMU noise figures, the names (and units) of calibration.yaml's `noise`
// map and of ImuOptions in datasets/sim/imu_model.h.
struct ImuNoiseOptions {
  double gyro_noise_density = 1.7e-3;    // rad/s/sqrt(Hz)
  double accel_noise_density = 2e-3;     // m/s^2/sqrt(Hz)
  double gyro_bias_random_walk = 2e-5;   // rad/s^2/sqrt(Hz)
  double accel_bias_random_walk = 1e-4;  // m/s^3/sqrt(Hz)

  // All four finite and > 0 (a zero density would make the covariance singular).

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("gyro_noise_density", gyro_noise_density, "[rad/s/sqrt(Hz)] (calibration.yaml wins)");
    v.Field("accel_noise_density", accel_noise_density, "[m/s^2/sqrt(Hz)] (calibration.yaml wins)");
    v.Field("gyro_bias_random_walk", gyro_bias_random_walk, "[rad/s^2/sqrt(Hz)] (calibration.yaml wins)");
    v.Field("accel_bias_random_walk", accel_bias_random_walk, "[m/s^3/sqrt(Hz)] (calibration.yaml wins)");
  }

  bool IsValid(std::string* error) const;
  // Takes those four keys (same names) from calibration.noise when present; defaults
  // otherwise. Other keys are ignored.
  static ImuNoiseOptions FromCalibration(const Calibration& calibration, const ImuNoiseOptions& defaults);
};

// Index of each error-state block in covariance() and in the IMU factor's residual.
inline constexpr int kImuDp = 0;
inline constexpr int kImuDphi = 3;
inline constexpr int kImuDv = 6;
inline constexpr int kImuDbg = 9;
inline constexpr int kImuDba = 12;

class ImuPreintegration {
 public:
  // One stored sample: held-constant rate and specific force over dt seconds.
  struct Sample {
    double dt;
    Eigen::Vector3d gyro;
    Eigen::Vector3d accel;
  };

  // Starts an empty interval (identity deltas, zero covariance) linearised about the given
  // biases. Throws std::invalid_argument if `noise` is not valid.
  ImuPreintegration(const Eigen::Vector3d& gyro_bias, const Eigen::Vector3d& accel_bias,
                    const ImuNoiseOptions& noise);

  // One interval of dt > 0 seconds with body-frame rate and specific force held constant
  // (the caller passes e.g. the mean of two consecutive samples). Updates deltas, the bias
  // Jacobians and the 15x15 covariance (discrete noise: sigma^2 / dt for white noise,
  // sigma^2 * dt for the bias random walk). Stores the sample for Repropagate.
  // Throws std::invalid_argument for dt <= 0 or non-finite inputs.
  void Integrate(double dt, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel);

  // Re-integrates all stored samples about new linearisation biases.
  void Repropagate(const Eigen::Vector3d& gyro_bias, const Eigen::Vector3d& accel_bias);

  double sum_dt() const { return sum_dt_; }
  const Eigen::Quaterniond& delta_q() const { return delta_q_; }
  const Eigen::Vector3d& delta_v() const { return delta_v_; }
  const Eigen::Vector3d& delta_p() const { return delta_p_; }
  const Eigen::Vector3d& linearization_gyro_bias() const { return gyro_bias_; }
  const Eigen::Vector3d& linearization_accel_bias() const { return accel_bias_; }

  // d(delta)/d(bias) at the linearisation biases (Forster Appendix B), rotation on the
  // right: dR(b_g + d) ~= dR Exp(dR_dbg d).
  const Eigen::Matrix3d& dR_dbg() const { return dR_dbg_; }
  const Eigen::Matrix3d& dv_dbg() const { return dv_dbg_; }
  const Eigen::Matrix3d& dv_dba() const { return dv_dba_; }
  const Eigen::Matrix3d& dp_dbg() const { return dp_dbg_; }
  const Eigen::Matrix3d& dp_dba() const { return dp_dba_; }

  // Covariance of [dp, dphi, dv, dbg, dba] (15x15, that order, matching the residual order).
  // The bias blocks hold the random walk over the interval, i.e. the covariance of
  // b_j - b_i, correlated with the deltas through the bias Jacobians.
  const Eigen::Matrix<double, 15, 15>& covariance() const { return covariance_; }

  // The deltas corrected to first order for the biases (b_g, b_a) (Forster eq. 44).
  Eigen::Quaterniond CorrectedDeltaQ(const Eigen::Vector3d& gyro_bias) const;
  Eigen::Vector3d CorrectedDeltaV(const Eigen::Vector3d& gyro_bias, const Eigen::Vector3d& accel_bias) const;
  Eigen::Vector3d CorrectedDeltaP(const Eigen::Vector3d& gyro_bias, const Eigen::Vector3d& accel_bias) const;

  // Predicts the state at the end of the interval from the state at its start with the given
  // biases (first-order bias correction), for output at the IMU rate between solves.
  void Predict(const Rigid3d& T_w_bi, const Eigen::Vector3d& v_w_i, const Eigen::Vector3d& gyro_bias,
               const Eigen::Vector3d& accel_bias, Rigid3d* T_w_bj, Eigen::Vector3d* v_w_j) const;

  size_t num_samples() const { return samples_.size(); }
  const std::vector<Sample>& samples() const { return samples_; }
  const ImuNoiseOptions& noise() const { return noise_; }

 private:
  void Reset(const Eigen::Vector3d& gyro_bias, const Eigen::Vector3d& accel_bias);
  void Propagate(const Sample& sample);

  ImuNoiseOptions noise_;
  Eigen::Vector3d gyro_bias_;
  Eigen::Vector3d accel_bias_;
  double sum_dt_ = 0.0;
  Eigen::Quaterniond delta_q_;
  Eigen::Vector3d delta_v_;
  Eigen::Vector3d delta_p_;
  // d(error state)/d(bias error at i), the 15x6 right block of the error-state transition
  // matrix; the five 3x3 bias Jacobians are copied out of it after every step.
  Eigen::Matrix<double, 15, 6> bias_jacobian_;
  Eigen::Matrix3d dR_dbg_, dv_dbg_, dv_dba_, dp_dbg_, dp_dba_;
  Eigen::Matrix<double, 15, 15> covariance_;
  std::vector<Sample> samples_;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_IMU_PREINTEGRATION_H_
