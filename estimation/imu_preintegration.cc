#include "estimation/imu_preintegration.h"

#include <cmath>
#include <stdexcept>

#include "kinematics/rotation.h"

namespace freedog {
namespace {

bool CheckPositive(double value, const char* name, std::string* error) {
  if (std::isfinite(value) && value > 0.0) return true;
  if (error) *error = std::string(name) + " must be finite and > 0, got " + std::to_string(value);
  return false;
}

}  // namespace

bool ImuNoiseOptions::IsValid(std::string* error) const {
  return CheckPositive(gyro_noise_density, "gyro_noise_density", error) &&
         CheckPositive(accel_noise_density, "accel_noise_density", error) &&
         CheckPositive(gyro_bias_random_walk, "gyro_bias_random_walk", error) &&
         CheckPositive(accel_bias_random_walk, "accel_bias_random_walk", error);
}

ImuNoiseOptions ImuNoiseOptions::FromCalibration(const Calibration& calibration,
                                                 const ImuNoiseOptions& defaults) {
  ImuNoiseOptions options = defaults;
  ReadNoise(calibration, "gyro_noise_density", &options.gyro_noise_density);
  ReadNoise(calibration, "accel_noise_density", &options.accel_noise_density);
  ReadNoise(calibration, "gyro_bias_random_walk", &options.gyro_bias_random_walk);
  ReadNoise(calibration, "accel_bias_random_walk", &options.accel_bias_random_walk);
  return options;
}

ImuPreintegration::ImuPreintegration(const Eigen::Vector3d& gyro_bias, const Eigen::Vector3d& accel_bias,
                                     const ImuNoiseOptions& noise)
    : noise_(noise) {
  std::string error;
  if (!noise.IsValid(&error)) throw std::invalid_argument("ImuPreintegration: " + error);
  Reset(gyro_bias, accel_bias);
}

void ImuPreintegration::Reset(const Eigen::Vector3d& gyro_bias, const Eigen::Vector3d& accel_bias) {
  gyro_bias_ = gyro_bias;
  accel_bias_ = accel_bias;
  sum_dt_ = 0.0;
  delta_q_.setIdentity();
  delta_v_.setZero();
  delta_p_.setZero();
  bias_jacobian_.setZero();
  bias_jacobian_.bottomRows<6>().setIdentity();
  dR_dbg_.setZero();
  dv_dbg_.setZero();
  dv_dba_.setZero();
  dp_dbg_.setZero();
  dp_dba_.setZero();
  covariance_.setZero();
}

void ImuPreintegration::Integrate(double dt, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("ImuPreintegration::Integrate: dt must be finite and > 0");
  }
  if (!gyro.allFinite() || !accel.allFinite()) {
    throw std::invalid_argument("ImuPreintegration::Integrate: non-finite sample");
  }
  samples_.push_back(Sample{dt, gyro, accel});
  Propagate(samples_.back());
}

void ImuPreintegration::Repropagate(const Eigen::Vector3d& gyro_bias, const Eigen::Vector3d& accel_bias) {
  Reset(gyro_bias, accel_bias);
  for (const Sample& sample : samples_) Propagate(sample);
}

// One step of the preintegration and of its error state
//     e = [dp, dphi, dv, dbg, dba],  dR_true = dR Exp(dphi),  dv_true = dv + dv_err, ...
// with bias errors b_true = b_lin + db. The true rate is w_true = w - db_g - n_g with
// w = gyro - b_g (ImuModel: gyro = w_true + b_g + n_g), and likewise for the accelerometer.
//
// Step (midpoint rotation, see the header):
//     E = Exp(w dt),  H = Exp(w dt / 2),  Rm = dR H
//     dp' = dp + dv dt + 1/2 Rm a dt^2,   dv' = dv + Rm a dt,   dR' = dR E.
// Linearising (Forster §VI-A / Appendix A, with Exp(x + d) ~= Exp(x) Exp(Jr(x) d)):
//     dphi' = E^T dphi - Jr(w dt) dt (db_g + n_g)                       (Forster eq. 59)
//     Rm_true ~= Rm Exp(theta),  theta = H^T dphi - Jr(w dt/2) dt/2 (db_g + n_g)
//     dv_err' = dv_err - Rm [a]x theta dt - Rm (db_a + n_a) dt           (cf. eq. 60)
//     dp_err' = dp_err + dv_err dt - 1/2 Rm [a]x theta dt^2 - 1/2 Rm (db_a + n_a) dt^2
//     db' = db + n_bw  (random walk)
// i.e. e' = A e + B n. The same A carries d(e)/d(db at i) = the bias Jacobians of Forster
// Appendix B (eq. 69-70, here for the midpoint step): J' = A J with J = [0; I] initially,
// so Jacobians and covariance come from one linearisation and cannot disagree.
// Discrete noise (Forster eq. 47 and the footnote to it): white noise of density sigma
// sampled over dt has variance sigma^2 / dt; the bias random walk accumulates sigma^2 dt.
void ImuPreintegration::Propagate(const Sample& sample) {
  const double dt = sample.dt;
  const Eigen::Vector3d w = sample.gyro - gyro_bias_;
  const Eigen::Vector3d a = sample.accel - accel_bias_;
  const Eigen::Vector3d phi = w * dt;
  const Eigen::Vector3d half_phi = 0.5 * phi;
  const Eigen::Quaterniond E = QuaternionExp<double>(phi);
  const Eigen::Quaterniond H = QuaternionExp<double>(half_phi);
  const Eigen::Matrix3d Jr = RightJacobianSO3<double>(phi);
  const Eigen::Matrix3d Jr_half = RightJacobianSO3<double>(half_phi);
  const Eigen::Matrix3d R = delta_q_.toRotationMatrix();
  const Eigen::Matrix3d Rm = R * H.toRotationMatrix();
  const Eigen::Matrix3d Ht = H.toRotationMatrix().transpose();
  const Eigen::Matrix3d Rm_ax = Rm * Hat<double>(a);
  const Eigen::Vector3d Rm_a = Rm * a;

  // Error-state transition A and noise input B (noise order n_g, n_a, n_bg, n_ba).
  Eigen::Matrix<double, 15, 15> A = Eigen::Matrix<double, 15, 15>::Identity();
  Eigen::Matrix<double, 15, 12> B = Eigen::Matrix<double, 15, 12>::Zero();
  // d theta / d dphi = H^T, d theta / d(db_g + n_g) = -Jr_half dt / 2.
  const Eigen::Matrix3d dtheta_dbg = -0.5 * dt * Jr_half;
  // Position.
  A.block<3, 3>(kImuDp, kImuDphi) = -0.5 * dt * dt * Rm_ax * Ht;
  A.block<3, 3>(kImuDp, kImuDv) = dt * Eigen::Matrix3d::Identity();
  A.block<3, 3>(kImuDp, kImuDbg) = -0.5 * dt * dt * Rm_ax * dtheta_dbg;
  A.block<3, 3>(kImuDp, kImuDba) = -0.5 * dt * dt * Rm;
  // Rotation.
  A.block<3, 3>(kImuDphi, kImuDphi) = E.toRotationMatrix().transpose();
  A.block<3, 3>(kImuDphi, kImuDbg) = -dt * Jr;
  // Velocity.
  A.block<3, 3>(kImuDv, kImuDphi) = -dt * Rm_ax * Ht;
  A.block<3, 3>(kImuDv, kImuDbg) = -dt * Rm_ax * dtheta_dbg;
  A.block<3, 3>(kImuDv, kImuDba) = -dt * Rm;
  // The white noise enters exactly as the bias errors do; the random walk drives the biases.
  B.block<15, 3>(0, 0) = A.block<15, 3>(0, kImuDbg);
  B.block<15, 3>(0, 3) = A.block<15, 3>(0, kImuDba);
  B.block<15, 3>(0, 3).bottomRows<6>().setZero();
  B.block<15, 3>(0, 0).bottomRows<6>().setZero();
  B.block<3, 3>(kImuDbg, 6).setIdentity();
  B.block<3, 3>(kImuDba, 9).setIdentity();

  Eigen::Matrix<double, 12, 1> q;
  const double sg = noise_.gyro_noise_density, sa = noise_.accel_noise_density;
  const double sbg = noise_.gyro_bias_random_walk, sba = noise_.accel_bias_random_walk;
  q << Eigen::Vector3d::Constant(sg * sg / dt), Eigen::Vector3d::Constant(sa * sa / dt),
      Eigen::Vector3d::Constant(sbg * sbg * dt), Eigen::Vector3d::Constant(sba * sba * dt);

  covariance_ = A * covariance_ * A.transpose() + B * q.asDiagonal() * B.transpose();
  covariance_ = 0.5 * (covariance_ + covariance_.transpose()).eval();  // keep it symmetric
  bias_jacobian_ = (A * bias_jacobian_).eval();

  // Nominal state, from the old values (the A above was built from them).
  delta_p_ += delta_v_ * dt + 0.5 * dt * dt * Rm_a;
  delta_v_ += dt * Rm_a;
  delta_q_ = (delta_q_ * E).normalized();
  sum_dt_ += dt;

  dp_dbg_ = bias_jacobian_.block<3, 3>(kImuDp, 0);
  dp_dba_ = bias_jacobian_.block<3, 3>(kImuDp, 3);
  dR_dbg_ = bias_jacobian_.block<3, 3>(kImuDphi, 0);
  dv_dbg_ = bias_jacobian_.block<3, 3>(kImuDv, 0);
  dv_dba_ = bias_jacobian_.block<3, 3>(kImuDv, 3);
}

Eigen::Quaterniond ImuPreintegration::CorrectedDeltaQ(const Eigen::Vector3d& gyro_bias) const {
  // Forster eq. 44: dR(b) ~= dR(b_lin) Exp(dR_dbg (b - b_lin)).
  return (delta_q_ * QuaternionExp<double>(Eigen::Vector3d(dR_dbg_ * (gyro_bias - gyro_bias_)))).normalized();
}

Eigen::Vector3d ImuPreintegration::CorrectedDeltaV(const Eigen::Vector3d& gyro_bias,
                                                   const Eigen::Vector3d& accel_bias) const {
  return delta_v_ + dv_dbg_ * (gyro_bias - gyro_bias_) + dv_dba_ * (accel_bias - accel_bias_);
}

Eigen::Vector3d ImuPreintegration::CorrectedDeltaP(const Eigen::Vector3d& gyro_bias,
                                                   const Eigen::Vector3d& accel_bias) const {
  return delta_p_ + dp_dbg_ * (gyro_bias - gyro_bias_) + dp_dba_ * (accel_bias - accel_bias_);
}

void ImuPreintegration::Predict(const Rigid3d& T_w_bi, const Eigen::Vector3d& v_w_i,
                                const Eigen::Vector3d& gyro_bias, const Eigen::Vector3d& accel_bias,
                                Rigid3d* T_w_bj, Eigen::Vector3d* v_w_j) const {
  // Forster eq. 35-37 with the corrected deltas.
  const Eigen::Quaterniond q_i = T_w_bi.q.normalized();
  const Eigen::Vector3d g = GravityW();
  const double dt = sum_dt_;
  const Eigen::Vector3d dv = CorrectedDeltaV(gyro_bias, accel_bias);
  const Eigen::Vector3d dp = CorrectedDeltaP(gyro_bias, accel_bias);
  const Rigid3d T_j((q_i * CorrectedDeltaQ(gyro_bias)).normalized(),
                    Eigen::Vector3d(T_w_bi.t + v_w_i * dt + 0.5 * dt * dt * g + q_i * dp));
  const Eigen::Vector3d v_j = v_w_i + g * dt + q_i * dv;
  if (T_w_bj) *T_w_bj = T_j;
  if (v_w_j) *v_w_j = v_j;
}

}  // namespace freedog
