// The instantaneous closed-chain velocity model of §4.3.2 (Odometry III).
//
// Each stance foot is a ball joint whose angular velocity omega_f_i (that of the lower leg
// it is fixed to) is unknown. Three non-collinear body points r_j in the hip plane are
// picked; the segment from stance foot i to body point j is a 6-DOF chain (three foot
// angles, hip roll, hip pitch, knee) with the 3x6 Jacobian J_ij, v_j = J_ij Omega_i,
// Omega_i = [qdot_hx, qdot_hy, qdot_k, omega_fx, omega_fy, omega_fz]. Expressed in the body
// frame B (moving with the body, velocities are world velocities resolved in B):
//     v_j = omega_f_i x (r_j - c_i) - sum_k qdot_k a_k x (r_j - o_k),
// a_k, o_k the joint axes and origins in B. The pivot c_i is where the foot does not move:
// with the ball joint at the foot centre (the thesis' wording, kFootCentre) c_i = p_b_f_i;
// rolling without slip makes the instantaneous centre the contact point (kContactPoint,
// c_i = p_b_f_i - r n_b), which is the same thing as adding the rolling centre velocity
// omega_f x (r n) of §4.3.3 inside the chain.
//
// Unknowns: v_1, v_2, v_3 and omega_f_i of the stance feet (18 for three feet, 21 for four).
// Equations (kThesis, §4.3.2): v_1 from every stance foot's chain, v_2 from the stance foot
// nearest r_2, v_3 from the nearest remaining one to r_3, and the three rigid-body pair
// constraints (v_a - v_b).(r_a - r_b) = 0: 18 equations for three feet, 21 for four. That
// system is rank deficient (rank 16 of 18 for three feet, 18 of 21 for four): the spin of
// each foot chained to r_1 only, about the line c_i -> r_1, is free (J_i1 has rank 2 in
// omega_f), and so is a body rotation about the line c_h -> r_1, because it moves r_2
// perpendicular to the plane (c_h, r_1, r_2) and keeps every pairwise distance. The damping
// below then picks the minimum-norm answer, which misses part of the body rotation: on a
// noise-free crawl it drifts by decimetres. kAllChains (the default) chains every stance
// foot to every body point (27 + 3 or 36 + 3 equations), which has full rank; its residuals
// are consistent for exact data, so least squares changes nothing there and averages noise
// otherwise.
//
// Solved by least squares (normal equations, LLT) with unit weight on every chain equation
// (all in m/s) and `rigid_constraint_weight` on the rigid rows (scaled to m/s by the pair
// distance). The body twist then follows from v_j = v_c + omega_c x r_j in least squares; for
// points whose centroid is the body origin (the default) v_c = (v_1 + v_2 + v_3) / 3 as in
// the thesis.
#ifndef FREEDOG_ESTIMATION_ODOMETRY_KINODYNAMIC_CHAIN_SOLVER_H_
#define FREEDOG_ESTIMATION_ODOMETRY_KINODYNAMIC_CHAIN_SOLVER_H_

#include <array>
#include <string>

#include <Eigen/Core>

#include "estimation/odometry/leg_odometry.h"
#include "kinematics/robot_model.h"

namespace freedog {

struct KinodynamicChainOptions {
  enum class Chains {
    kThesis,     // §4.3.2 as written: rank deficient (see above), kept for comparison
    kAllChains,  // every stance foot to every body point: full rank
  };
  enum class Pivot {
    kContactPoint,  // rolling without slip: the contact point is the instantaneous centre
    kFootCentre,    // the thesis' ball joint at the foot centre (ignores the centre's roll)
  };

  Chains chains = Chains::kAllChains;
  Pivot pivot = Pivot::kContactPoint;
  // Body points r_j in B: in the hip plane (z = 0), inside the hips' convex hull
  // (hips at x = +-0.101, y = +-0.036), centroid at the body origin.
  std::array<Eigen::Vector3d, 3> body_points_b = {Eigen::Vector3d(0.06, 0.0, 0.0),
                                                  Eigen::Vector3d(-0.03, 0.025, 0.0),
                                                  Eigen::Vector3d(-0.03, -0.025, 0.0)};
  // Weight of the rigid-body pair rows relative to the chain rows (dimensionless).
  double rigid_constraint_weight = 1.0;
  // Tikhonov damping on the foot angular velocities (m^2, relative to chain rows whose
  // omega blocks are ~0.02 m^2): resolves the undetermined foot spin of kThesis towards zero
  // and biases determined rates by ~5e-9 relative.
  double foot_rate_damping = 1e-10;
  // Body points closer than this to a common line (m) are rejected by IsValid.
  double min_point_spread_m = 1e-3;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Enum("chains", chains, {{"thesis", Chains::kThesis}, {"all_chains", Chains::kAllChains}},
           "closed chains used");
    v.Enum("pivot", pivot, {{"contact_point", Pivot::kContactPoint}, {"foot_centre", Pivot::kFootCentre}},
           "instantaneous centre of a stance foot");
    v.Field("body_point_0", body_points_b[0], "body point r_0 in B [m]");
    v.Field("body_point_1", body_points_b[1], "body point r_1 in B [m]");
    v.Field("body_point_2", body_points_b[2], "body point r_2 in B [m]");
    v.Field("rigid_constraint_weight", rigid_constraint_weight, "rigid-body rows relative to chain rows");
    v.Field("foot_rate_damping", foot_rate_damping, "Tikhonov damping of the foot rates [m^2]");
    v.Field("min_point_spread_m", min_point_spread_m, "body points closer to a line are rejected [m]");
  }

  bool IsValid(std::string* error) const;
};

// Velocities at one instant, all resolved in B.
struct KinodynamicVelocities {
  bool ok = false;
  std::string message;                                // why not ok
  Eigen::Vector3d v_b = Eigen::Vector3d::Zero();      // body-origin velocity
  Eigen::Vector3d w_b = Eigen::Vector3d::Zero();      // body angular velocity
  std::array<Eigen::Vector3d, 3> v_points_b;          // body-point velocities v_j
  std::array<Eigen::Vector3d, kOdometryLegs> w_f_b;   // stance foot angular velocities (0 otherwise)
  std::array<Eigen::Vector3d, kOdometryLegs> v_fc_b;  // stance foot-centre rolling velocity omega_f x (r n)
  int num_equations = 0;
  int num_unknowns = 0;
};

class KinodynamicChainSolver {
 public:
  // Throws std::invalid_argument for invalid options or a robot without 4 legs.
  KinodynamicChainSolver(const RobotModel& robot, const KinodynamicChainOptions& options = {});

  // q, qdot: joint angles and velocities (robot order); support: feet treated as stance
  // (>= 3 needed: two stance feet leave the rotation about the line through their contacts
  // free); n_b: unit ground normal in B. Never throws; !ok with a message otherwise.
  KinodynamicVelocities Solve(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, const FootFlags& support,
                              const Eigen::Vector3d& n_b) const;

  // Gram matrix A^T A of the (undamped, unweighted-by-qdot) linear system for this
  // configuration, over the unknowns actually present: [v_1; v_2; v_3; omega_f of the support
  // feet in leg order]. Its rank is the rank of the equations (diagnostics, tests). Empty if
  // fewer than three support feet or bad input.
  Eigen::MatrixXd NormalMatrix(const Eigen::VectorXd& q, const FootFlags& support,
                               const Eigen::Vector3d& n_b) const;

  const KinodynamicChainOptions& options() const { return options_; }

 private:
  static constexpr int kMaxUnknowns = 9 + 3 * kOdometryLegs;
  using NormalMatrixFixed = Eigen::Matrix<double, kMaxUnknowns, kMaxUnknowns>;
  using NormalVectorFixed = Eigen::Matrix<double, kMaxUnknowns, 1>;
  // Fills the normal equations over all 21 unknowns (rows of non-support feet left zero);
  // returns the number of scalar equations. Inputs must be valid.
  int Assemble(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, const FootFlags& support,
               const Eigen::Vector3d& n_b, NormalMatrixFixed* N, NormalVectorFixed* g) const;

  RobotModel robot_;
  KinodynamicChainOptions options_;
  Eigen::Matrix<double, 6, 9> twist_from_points_;  // [v_c; omega_c] = P [v_1; v_2; v_3]
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_KINODYNAMIC_CHAIN_SOLVER_H_
