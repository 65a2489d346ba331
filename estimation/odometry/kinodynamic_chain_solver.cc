#include "estimation/odometry/kinodynamic_chain_solver.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "kinematics/leg_kinematics.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

// RMS distance of three points from their best-fit line.
double SpreadAboutLine(const std::array<Eigen::Vector3d, 3>& r) {
  const Eigen::Vector3d c = (r[0] + r[1] + r[2]) / 3.0;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& p : r) S += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S / 3.0);
  return std::sqrt(std::max(0.0, eig.eigenvalues()(0) + eig.eigenvalues()(1)));
}

}  // namespace

bool KinodynamicChainOptions::IsValid(std::string* error) const {
  for (const auto& r : body_points_b) {
    if (!r.allFinite()) {
      if (error) *error = "body points must be finite";
      return false;
    }
  }
  if (!(min_point_spread_m > 0.0) || SpreadAboutLine(body_points_b) < min_point_spread_m) {
    if (error) *error = "body points must not be collinear";
    return false;
  }
  if (!(rigid_constraint_weight > 0.0) || !std::isfinite(rigid_constraint_weight)) {
    if (error) *error = "rigid_constraint_weight must be finite and > 0";
    return false;
  }
  if (!(foot_rate_damping >= 0.0) || !std::isfinite(foot_rate_damping)) {
    if (error) *error = "foot_rate_damping must be finite and >= 0";
    return false;
  }
  return true;
}

KinodynamicChainSolver::KinodynamicChainSolver(const RobotModel& robot,
                                               const KinodynamicChainOptions& options)
    : robot_(robot), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("KinodynamicChainSolver: " + error);
  if (robot_.num_legs() != kOdometryLegs) {
    throw std::invalid_argument("KinodynamicChainSolver: the robot must have 4 legs");
  }
  // v_j = v_c + omega_c x r_j = [I, -Hat(r_j)] [v_c; omega_c], least squares over j.
  Eigen::Matrix<double, 9, 6> A;
  for (int j = 0; j < 3; ++j) {
    A.block<3, 3>(3 * j, 0).setIdentity();
    A.block<3, 3>(3 * j, 3) = -Hat<double>(options_.body_points_b[j]);
  }
  twist_from_points_ = (A.transpose() * A).ldlt().solve(A.transpose());
}

int KinodynamicChainSolver::Assemble(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                                     const FootFlags& support, const Eigen::Vector3d& n_b,
                                     NormalMatrixFixed* N_out, NormalVectorFixed* g_out) const {
  const std::array<Eigen::Vector3d, 3>& r = options_.body_points_b;
  // Per stance leg: pivot c_i and the joint-rate part b_ij = -sum_k qdot_k a_k x (r_j - o_k).
  std::array<Eigen::Vector3d, kOdometryLegs> pivot;
  std::array<std::array<Eigen::Vector3d, 3>, kOdometryLegs> b;
  for (int i = 0; i < kOdometryLegs; ++i) {
    if (!support[i]) continue;
    const LegModel& leg = robot_.leg(i);
    const Eigen::Vector3d q_leg = q.segment<3>(leg.first_joint_index);
    const Eigen::Vector3d qd_leg = qdot.segment<3>(leg.first_joint_index);
    const LegFrames<double> frames = ComputeLegFrames<double>(leg, q_leg);
    pivot[i] = frames.T_b_f.t;
    if (options_.pivot == KinodynamicChainOptions::Pivot::kContactPoint) pivot[i] -= leg.foot_radius * n_b;
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d bij = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) bij -= qd_leg(k) * frames.axis_b[k].cross(r[j] - frames.T_b_link[k].t);
      b[i][j] = bij;
    }
  }

  // Which (foot, point) chains enter the system.
  std::array<std::array<bool, 3>, kOdometryLegs> use{};
  if (options_.chains == KinodynamicChainOptions::Chains::kAllChains) {
    for (int i = 0; i < kOdometryLegs; ++i) use[i] = {support[i], support[i], support[i]};
  } else {
    // §4.3.2: every stance foot to r_1; "h and k are the two feet respectively nearest to
    // body points 2 and 3" (k chosen among the feet other than h).
    int nearest[3] = {-1, -1, -1};
    for (int j = 1; j < 3; ++j) {
      double best = std::numeric_limits<double>::infinity();
      for (int i = 0; i < kOdometryLegs; ++i) {
        if (!support[i] || i == nearest[1]) continue;
        const double d = (pivot[i] - r[j]).squaredNorm();
        if (d < best) {
          best = d;
          nearest[j] = i;
        }
      }
    }
    for (int i = 0; i < kOdometryLegs; ++i) use[i][0] = support[i];
    use[nearest[1]][1] = true;
    use[nearest[2]][2] = true;
  }

  // Normal equations N x = g, x = [v_1; v_2; v_3; omega_f_0 .. omega_f_3]. Chain rows
  // v_j + Hat(r_j - c_i) omega_f_i = b_ij (from v_j = -Hat(r_j - c_i) omega_f_i + b_ij).
  NormalMatrixFixed& N = *N_out;
  NormalVectorFixed& g = *g_out;
  N.setZero();
  g.setZero();
  int equations = 0;
  for (int i = 0; i < kOdometryLegs; ++i) {
    if (!support[i]) continue;
    const int wi = 9 + 3 * i;
    for (int j = 0; j < 3; ++j) {
      if (!use[i][j]) continue;
      const Eigen::Matrix3d H = Hat<double>(Eigen::Vector3d(r[j] - pivot[i]));
      const int vj = 3 * j;
      N.block<3, 3>(vj, vj) += Eigen::Matrix3d::Identity();
      N.block<3, 3>(vj, wi) += H;
      N.block<3, 3>(wi, vj) += H.transpose();
      N.block<3, 3>(wi, wi) += H.transpose() * H;
      g.segment<3>(vj) += b[i][j];
      g.segment<3>(wi) += H.transpose() * b[i][j];
      equations += 3;
    }
  }
  // Rigid pairs: e.(v_a - v_b) = 0 with e = w (r_a - r_b) / |r_a - r_b|.
  for (int a = 0; a < 3; ++a) {
    for (int c = a + 1; c < 3; ++c) {
      const Eigen::Vector3d e = options_.rigid_constraint_weight * (r[a] - r[c]).normalized();
      const Eigen::Matrix3d E = e * e.transpose();
      N.block<3, 3>(3 * a, 3 * a) += E;
      N.block<3, 3>(3 * c, 3 * c) += E;
      N.block<3, 3>(3 * a, 3 * c) -= E;
      N.block<3, 3>(3 * c, 3 * a) -= E;
      ++equations;
    }
  }
  return equations;
}

Eigen::MatrixXd KinodynamicChainSolver::NormalMatrix(const Eigen::VectorXd& q, const FootFlags& support,
                                                     const Eigen::Vector3d& n_b) const {
  int num_support = 0;
  for (bool s : support) num_support += s ? 1 : 0;
  if (q.size() != robot_.num_joints() || !q.allFinite() || !n_b.allFinite() || num_support < 3) {
    return Eigen::MatrixXd();
  }
  NormalMatrixFixed N;
  NormalVectorFixed g;
  Assemble(q, Eigen::VectorXd::Zero(q.size()), support, n_b, &N, &g);
  std::vector<int> index = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  for (int i = 0; i < kOdometryLegs; ++i) {
    if (!support[i]) continue;
    for (int k = 0; k < 3; ++k) index.push_back(9 + 3 * i + k);
  }
  Eigen::MatrixXd compact(index.size(), index.size());
  for (size_t a = 0; a < index.size(); ++a) {
    for (size_t c = 0; c < index.size(); ++c) compact(a, c) = N(index[a], index[c]);
  }
  return compact;
}

KinodynamicVelocities KinodynamicChainSolver::Solve(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                                                    const FootFlags& support,
                                                    const Eigen::Vector3d& n_b) const {
  KinodynamicVelocities out;
  for (auto& v : out.v_points_b) v.setZero();
  for (auto& v : out.w_f_b) v.setZero();
  for (auto& v : out.v_fc_b) v.setZero();
  if (q.size() != robot_.num_joints() || qdot.size() != robot_.num_joints() || !q.allFinite() ||
      !qdot.allFinite() || !n_b.allFinite()) {
    out.message = "non-finite or wrongly sized input";
    return out;
  }
  int num_support = 0;
  for (bool s : support) num_support += s ? 1 : 0;
  if (num_support < 3) {
    out.message = std::to_string(num_support) + " stance feet; the closed-chain model needs 3";
    return out;
  }
  NormalMatrixFixed N;
  NormalVectorFixed g;
  const int equations = Assemble(q, qdot, support, n_b, &N, &g);
  for (int i = 0; i < kOdometryLegs; ++i) {
    const int wi = 9 + 3 * i;
    if (support[i]) {
      N.block<3, 3>(wi, wi) += options_.foot_rate_damping * Eigen::Matrix3d::Identity();
    } else {
      N.block<3, 3>(wi, wi).setIdentity();  // absent unknowns pinned to zero
    }
  }
  const Eigen::LLT<NormalMatrixFixed> llt(N);
  if (llt.info() != Eigen::Success) {
    out.message = "closed-chain system is singular";
    return out;
  }
  const NormalVectorFixed x = llt.solve(g);
  if (!x.allFinite()) {
    out.message = "closed-chain solution is not finite";
    return out;
  }
  const Eigen::Matrix<double, 9, 1> v_points = x.head<9>();
  for (int j = 0; j < 3; ++j) out.v_points_b[j] = v_points.segment<3>(3 * j);
  const Eigen::Matrix<double, 6, 1> twist = twist_from_points_ * v_points;
  out.v_b = twist.head<3>();
  out.w_b = twist.tail<3>();
  for (int i = 0; i < kOdometryLegs; ++i) {
    if (!support[i]) continue;
    out.w_f_b[i] = x.segment<3>(9 + 3 * i);
    // §4.3.3: rolling without slip, v_foot = omega_f x (r n) ([r w_y, -r w_x, 0] in ground axes).
    out.v_fc_b[i] = out.w_f_b[i].cross(robot_.leg(i).foot_radius * n_b);
  }
  out.num_equations = equations;
  out.num_unknowns = 9 + 3 * num_support;
  out.ok = true;
  return out;
}

}  // namespace freedog
