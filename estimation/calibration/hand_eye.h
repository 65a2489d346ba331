// Hand-eye calibration: the rigid transform between a camera and the body that carries it,
// from paired absolute poses, in the two classical forms.
//
//  - AX = XB (eye-in-hand; Shiu & Ahmad 1989, Tsai & Lenz 1989): the body (gripper) poses
//    T_w_b_i in the world (robot base) and the target poses T_c_t_i seen by the camera give
//    relative motions A = T_b_i_b_j and B = T_c_i_c_j with A X = X B, X = T_b_c.
//  - AX = ZB (robot-world hand-eye; Zhuang et al. 1994, Shah 2013, Tabb & Ahmad Yousef 2017):
//    A_i X = Z B_i with two unknowns, solved from the absolute poses directly.
//
// Both start from a closed form implemented here (Park & Martin 1994 for AX = XB; Shah 2013's
// Kronecker-product least squares for AX = ZB) and end in one Ceres refinement over every
// stop, A_i X = Z B_i with the rotations on the quaternion manifold. For AX = XB that is the
// same problem with Z = T_w_t (the fixed target in the world) as a second unknown: the
// relative motions of the closed form share their stops, so their errors are correlated,
// while one residual per stop keeps each measurement's noise independent (Strobl & Hirzinger
// 2006 and Tabb 2017 argue the same), and the refinement is a weighted least-squares fit of
// what was measured.
//
// This lives in estimation/ (freedog::calibration) rather than vision/: it is a nonlinear
// least-squares estimate on poses, uses no camera model or image, and sits above datasets/
// (whose number parsers the pose-file readers use), like the other Ceres estimators.
//
// Units: metres and radians. Which residual the refinement minimises is an option
// (HandEyeResidual); the reported residual statistics are always those of A_i X = Z B_i,
// ‖t(A_i X) − t(Z B_i)‖ and the angle of R(Z B_i)ᵀ R(A_i X), the figures Tabb reports.
#ifndef FREEDOG_ESTIMATION_CALIBRATION_HAND_EYE_H_
#define FREEDOG_ESTIMATION_CALIBRATION_HAND_EYE_H_

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinematics/rigid_transform.h"

namespace ceres {
class CostFunction;
class Manifold;
}  // namespace ceres

namespace freedog {

// Input that cannot give a calibration: too few stops, mismatched pose counts, non-finite
// poses, motions whose rotations all share one axis (the message names what is then
// undetermined), invalid options, or a solver failure.
class HandEyeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What one stop's residual compares (6 rows, [translation; rotation vector], then whitened by
// that stop's covariance, HandEyeOptions). Whitened by the full covariance the two forms are
// the same to first order (on Tabb's data their medians differ by 0.06 mm); they differ in
// how the linearisation errs far from the solution.
enum class HandEyeResidual {
  // A_i against its prediction P_i = Z B_i X⁻¹: r = [t_A − t_P; Log(R_Pᵀ R_A)]. With A_i the
  // camera's measurement of the target (T_c_t, as both solvers pose it) this is that
  // measurement's error, in the camera frame, the maximum-likelihood residual when the
  // camera is the noisy side: a board pose's rotation noise then does not leak into the
  // translation rows through a lever arm.
  kPredictA,
  // r = [t(A_i X) − t(Z B_i); Log(R(Z B_i)ᵀ R(A_i X))], the residual of Shah 2013 and Tabb
  // 2017 (their "c1"/"c2" costs up to weighting): the world origin's position in the camera
  // frame, two ways, so rotation errors of A are multiplied by the world origin's distance.
  kAXZB,
};

struct HandEyeOptions {
  HandEyeResidual residual = HandEyeResidual::kPredictA;
  // Noise of the measured poses, 1σ per axis, as a perturbation (Exp(δφ) R̂, t̂ + δt) of each
  // pose as given: the camera's view of the target (A_i in AX = ZB, T_c_t in AX = XB) and the
  // body's pose (B_i in AX = ZB, T_w_b in AX = XB). Defaults: a chessboard pose from about a
  // metre (OpenCV's hand-eye test draws 2 mrad and 5 mm) and an arm's or a motion-capture
  // body pose (1 mrad, 1 mm). The body may be given as exact (0); the camera may not.
  double camera_rotation_sigma_rad = 0.002;
  double camera_translation_sigma_m = 0.005;
  double body_rotation_sigma_rad = 0.001;
  double body_translation_sigma_m = 0.001;
  // Each stop's residual is whitened by its own covariance J_A Σ_A J_Aᵀ + J_B Σ_B J_Bᵀ, both
  // poses' noise carried through the residual at the current estimate: a body rotation error
  // moves the predicted target by the body–target lever arm, metres in a robot cell, which a
  // fixed σ per residual row ignores (OpenCV's protocol at 5–45°, seed 1: median errors
  // 1.83 mrad / 9.5 mm with a fixed σ per row, 1.75 / 9.1 weighted; the largest 23.3 → 23.2
  // mm). Re-evaluated at each solve's answer, this many solves.
  int weighting_passes = 2;
  // Huber loss on each stop's whitened residual (in units of σ; 0 = plain least squares).
  // With a few gross outliers (a mis-detected board) 3 keeps them from pulling the fit.
  double huber_scale = 0.0;
  // Rotation axes of the relative motions must spread at least this much [rad]: with all
  // axes parallel the rotation about that axis and the translation along it are not
  // determined (Tsai & Lenz 1989, Shiu & Ahmad 1989). 2° is well above the spread that
  // noise alone gives motions of a few degrees.
  double min_axis_spread_rad = 2.0 * 3.14159265358979323846 / 180.0;
  // Relative rotations smaller than this carry no axis information and are ignored by the
  // observability check and the AX = XB closed form [rad].
  double min_relative_rotation_rad = 1e-3;
  // Fewest stops accepted: three give two independent relative motions, the minimum for
  // AX = XB.
  int min_stops = 3;
  // Ceres refinement.
  int max_iterations = 100;
  bool refine = true;  // false: return the closed form (residuals and no σ)
  // Scale the covariance by the a-posteriori variance factor σ0² = Σ rᵢᵀrᵢ / (6N − 12)
  // of the whitened residuals, so that the data decide the noise level (as
  // cv::calibrateCamera's stdDeviations do); about 1 when the stated noise is right. False
  // reports the covariance the stated noise implies.
  bool scale_covariance = true;

  bool IsValid(std::string* error) const;
};

// 1σ of a transform: translation [m] and rotation [rad] as a left perturbation,
// T = Exp(δφ) T̂ (the tangent of NewHandEyeRotationManifold), both in the frame the
// transform maps into.
struct TransformSigma {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();
};

struct HandEyeResidualStats {
  double translation_median_m = 0.0;
  double translation_max_m = 0.0;
  double rotation_median_rad = 0.0;
  double rotation_max_rad = 0.0;
};

struct HandEyeResult {
  Rigid3d X;  // AX = XB: T_b_c.   AX = ZB: X as posed (e.g. T_t_w)
  Rigid3d Z;  // AX = XB: T_w_t, the target in the world.  AX = ZB: Z (e.g. T_c_b)
  TransformSigma X_sigma, Z_sigma;
  // Full covariances of [δφ; δt] (rotation first) of X and Z, same tangent as TransformSigma.
  Eigen::Matrix<double, 6, 6> X_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> Z_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Rigid3d X_initial, Z_initial;  // the closed form
  // ‖t(A_i X) − t(Z B_i)‖ and the angle of R(Z B_i)ᵀ R(A_i X) over the stops; for AX = XB
  // with A_i = T_w_b, B_i = T_t_c: where the camera is in the world, by the body and by the
  // target.
  HandEyeResidualStats residuals;
  int num_stops = 0;
  double variance_factor = 1.0;  // σ0², 1 when not scaled
  int iterations = 0;
  bool covariance_ok = false;  // false if ceres::Covariance failed (σ then 0)
};

// AX = XB, eye-in-hand. T_w_b: body (gripper) pose in the world (base) per stop, mapping body
// coordinates into the world; T_c_t: target pose in the camera per stop. Returns X = T_b_c in
// result.X and the target pose in the world T_w_t in result.Z. Park & Martin gives the start;
// the refinement then solves A_i X' = Z' B_i with A_i = T_c_t, B_i = T_b_w, X' = T_t_w,
// Z' = T_c_b (so that kPredictA compares the camera's measurements) and inverts the answer,
// covariance included.
HandEyeResult CalibrateHandEyeAXXB(const std::vector<Rigid3d>& T_w_b, const std::vector<Rigid3d>& T_c_t,
                                   const HandEyeOptions& options = {});

// AX = ZB: A_i X = Z B_i for every stop. With A_i = T_c_t (target in the camera) and
// B_i = T_b_w (the world in the body, the inverse of the body pose), X = T_t_w and
// Z = T_c_b (Tabb's robot-world hand-eye dataset uses exactly this: A_i camera-from-board,
// B_i gripper-from-base).
HandEyeResult CalibrateHandEyeAXZB(const std::vector<Rigid3d>& A, const std::vector<Rigid3d>& B,
                                   const HandEyeOptions& options = {});

// The closed forms alone (also used as the refinement's start).
// Park & Martin 1994 on every pair of stops: R_X from the rotation axes by orthogonal
// Procrustes (their (MᵀM)^(−1/2)Mᵀ, via the SVD so that it holds for any full-rank M), then
// t_X by linear least squares over (R_A − I) t_X = R_X t_B − t_A. A = relative body motions,
// B = relative camera motions.
Rigid3d SolveAXXBParkMartin(const std::vector<Rigid3d>& A, const std::vector<Rigid3d>& B,
                            double min_rotation_rad = 1e-3);
// Shah 2013: vec(R_X), vec(R_Z) as the null vector of [I⊗R_A, −R_Bᵀ⊗I] stacked over stops,
// each projected onto SO(3), then [R_A, −I][t_X; t_Z] = R_Z t_B − t_A in least squares.
void SolveAXZBShah(const std::vector<Rigid3d>& A, const std::vector<Rigid3d>& B, Rigid3d* X, Rigid3d* Z);

// The residual of one stop (HandEyeResidual, rows [translation; rotation vector]) multiplied
// by `sqrt_information` (the whitening L⁻¹ of its covariance L Lᵀ), automatic derivatives.
// Parameter blocks: q_X (x y z w, Eigen's coefficient order, on NewHandEyeRotationManifold),
// t_X, q_Z, t_Z. The caller owns the returned object (or hands it to a ceres::Problem).
ceres::CostFunction* MakeAXZBStopCost(const Rigid3d& A, const Rigid3d& B,
                                      const Eigen::Matrix<double, 6, 6>& sqrt_information,
                                      HandEyeResidual residual = HandEyeResidual::kPredictA);

// The covariance of one stop's unwhitened residual at (X, Z) from the pose noise in
// `options` (J_A Σ_A J_Aᵀ + J_B Σ_B J_Bᵀ, Jacobians by central differences). With
// `body_is_inverse` the body noise applies to B⁻¹ (AX = XB's T_w_b) rather than to B.
Eigen::Matrix<double, 6, 6> AXZBStopCovariance(const Rigid3d& A, const Rigid3d& B, const Rigid3d& X,
                                               const Rigid3d& Z, const HandEyeOptions& options,
                                               bool body_is_inverse = false);

// The manifold the refinement puts q_X and q_Z on: a unit quaternion (x y z w) with the
// rotation vector applied on the left, q ⊞ δ = Exp(δ) q (TransformSigma's tangent). Caller owns.
ceres::Manifold* NewHandEyeRotationManifold();

// Residual statistics of A_i X = Z B_i (as in HandEyeResult::residuals).
HandEyeResidualStats AXZBResiduals(const std::vector<Rigid3d>& A, const std::vector<Rigid3d>& B,
                                   const Rigid3d& X, const Rigid3d& Z);

// Checks the input for AX = ZB (or AX = XB from the poses): counts, finiteness, stops, and the
// spread of the relative rotation axes of B_j B_i⁻¹. Throws HandEyeError naming what cannot
// be determined and why.
void CheckHandEyeObservability(const std::vector<Rigid3d>& A, const std::vector<Rigid3d>& B,
                               const HandEyeOptions& options);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_CALIBRATION_HAND_EYE_H_
