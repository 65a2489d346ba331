#include "kinematics/leg_ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "kinematics/leg_kinematics.h"

namespace freedog {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Structure checks: rotations and axes must match the roll-pitch-pitch pattern to this
// precision (URDF numbers are written with a handful of digits, so anything above round-off
// is a genuinely different structure).
constexpr double kStructureTolerance = 1e-9;
// Relative slack on the reach tests (cosines of 1 + 1e-12 are clamped, not rejected), so that
// targets computed by FK exactly at full reach or at the roll singularity are not lost.
constexpr double kCosineSlack = 1e-10;

double WrapToPi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a - kPi;
}

bool InLimits(const LegModel& leg, const Eigen::Vector3d& q, double slack) {
  for (int i = 0; i < 3; ++i) {
    if (q(i) < leg.joints[i].lower - slack || q(i) > leg.joints[i].upper + slack) return false;
  }
  return true;
}

double FkError(const LegModel& leg, const Eigen::Vector3d& q, const Eigen::Vector3d& target) {
  return (FootPosition<double>(leg, q) - target).norm();
}

std::string FormatVector(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out.precision(6);
  out << "(" << v(0) << ", " << v(1) << ", " << v(2) << ")";
  return out.str();
}

std::string LimitViolation(const LegModel& leg, const Eigen::Vector3d& q, double slack) {
  std::ostringstream out;
  out.precision(6);
  bool first = true;
  for (int i = 0; i < 3; ++i) {
    const JointModel& j = leg.joints[i];
    if (q(i) < j.lower - slack || q(i) > j.upper + slack) {
      out << (first ? "" : ", ") << j.name << " = " << q(i) << " outside [" << j.lower << ", " << j.upper
          << "]";
      first = false;
    }
  }
  return out.str();
}

// Newton iterations on the foot position. With `clamp` the iterate is projected onto the
// limits after every step (the fallback solver); Levenberg-Marquardt damping keeps steps
// finite near the straight-knee singularity.
Eigen::Vector3d NewtonRefine(const LegModel& leg, const Eigen::Vector3d& target, Eigen::Vector3d q,
                             const LegIkOptions& options, bool clamp, double* error_out) {
  double error = FkError(leg, q, target);
  double lambda = 1e-9;
  for (int it = 0; it < options.max_iterations && error > options.tolerance; ++it) {
    const Eigen::Vector3d e = target - FootPosition<double>(leg, q);
    const Eigen::Matrix3d J = FootJacobian<double>(leg, q);
    const Eigen::Matrix3d H = J.transpose() * J + lambda * Eigen::Matrix3d::Identity();
    Eigen::Vector3d q_new = q + H.ldlt().solve(J.transpose() * e);
    if (!q_new.allFinite()) break;
    if (clamp) {
      for (int i = 0; i < 3; ++i) q_new(i) = std::clamp(q_new(i), leg.joints[i].lower, leg.joints[i].upper);
    }
    const double new_error = FkError(leg, q_new, target);
    if (new_error < error) {
      q = q_new;
      error = new_error;
      lambda = std::max(lambda * 0.1, 1e-15);
    } else {
      lambda *= 100.0;
      if (lambda > 1e6) break;
    }
  }
  *error_out = error;
  return q;
}

// All closed-form solutions (possibly outside the limits) of a roll-pitch-pitch leg.
// Returns false with a message if the target is out of reach.
bool AnalyticBranches(const LegModel& leg, const Eigen::Vector3d& target, const Eigen::Vector3d& q_seed,
                      std::vector<Eigen::Vector3d>* solutions, std::string* why) {
  // Axis signs: rotating by q about -x is rotating by -q about +x.
  const double s0 = leg.joints[0].axis.x() > 0 ? 1.0 : -1.0;
  const double s1 = leg.joints[1].axis.y() > 0 ? 1.0 : -1.0;
  const double s2 = leg.joints[2].axis.y() > 0 ? 1.0 : -1.0;
  const Eigen::Vector3d t0 = leg.joints[0].T_parent_joint.t;
  const Eigen::Vector3d t1 = leg.joints[1].T_parent_joint.t;
  const Eigen::Vector3d t2 = leg.joints[2].T_parent_joint.t;
  const Eigen::Vector3d t3 = leg.T_lower_foot.t;

  // p = t0 + Rx(th0) [t1 + Ry(th1) (t2 + Ry(th2) t3)]; rotations about y keep y, so the
  // y coordinate of Rx(th0)^T (p - t0) is the chain's lateral offset d.
  const Eigen::Vector3d p = target - t0;
  const double d = t1.y() + t2.y() + t3.y();
  const double rho = std::hypot(p.y(), p.z());
  std::vector<double> rolls;
  if (rho < 1e-12) {
    if (std::abs(d) > 1e-12) {
      *why = "target on the hip-roll axis, but the leg is offset " + std::to_string(d) + " m from it";
      return false;
    }
    rolls.push_back(s0 * q_seed(0));  // any roll works; keep the seed's
  } else {
    double ratio = d / rho;
    if (std::abs(ratio) > 1.0 + kCosineSlack) {
      std::ostringstream out;
      out << "target inside the hip: its distance from the hip-roll axis (" << rho
          << " m) is below the leg's lateral offset (" << std::abs(d) << " m)";
      *why = out.str();
      return false;
    }
    ratio = std::clamp(ratio, -1.0, 1.0);
    const double alpha = std::atan2(p.z(), p.y());
    const double beta = std::acos(ratio);
    rolls.push_back(alpha + beta);
    if (beta > 0.0) rolls.push_back(alpha - beta);
  }

  // Leg plane (x-z of the hip-pitch frame): knee by the law of cosines,
  // |w|^2 = |t2|^2 + |t3|^2 + 2 (A cos th2 + B sin th2).
  const double A = t2.x() * t3.x() + t2.z() * t3.z();
  const double B = t2.x() * t3.z() - t2.z() * t3.x();
  const double Rk = std::hypot(A, B);
  const double l2 = t2.x() * t2.x() + t2.z() * t2.z();
  const double l3 = t3.x() * t3.x() + t3.z() * t3.z();
  if (Rk < 1e-12) {
    *why = "degenerate leg: upper and lower leg vectors have no extent in the leg plane";
    return false;
  }
  std::string reach_message;
  for (double th0 : rolls) {
    const double c0 = std::cos(th0), sn0 = std::sin(th0);
    // Rx(th0)^T p.
    const Eigen::Vector3d pr(p.x(), c0 * p.y() + sn0 * p.z(), -sn0 * p.y() + c0 * p.z());
    const double wx = pr.x() - t1.x();
    const double wz = pr.z() - t1.z();
    const double C = 0.5 * (wx * wx + wz * wz - l2 - l3);
    double ratio = C / Rk;
    if (std::abs(ratio) > 1.0 + kCosineSlack) {
      std::ostringstream out;
      const double dist = std::hypot(wx, wz);
      out << "target " << (ratio > 0 ? "beyond reach" : "too close to the hip pitch joint") << ": " << dist
          << " m from the hip-pitch joint in the leg plane, reachable range ["
          << std::sqrt(std::max(0.0, l2 + l3 - 2 * Rk)) << ", " << std::sqrt(l2 + l3 + 2 * Rk) << "] m";
      reach_message = out.str();
      continue;
    }
    ratio = std::clamp(ratio, -1.0, 1.0);
    const double phi = std::atan2(B, A);
    const double gamma = std::acos(ratio);
    std::vector<double> knees = {phi + gamma};
    if (gamma > 0.0) knees.push_back(phi - gamma);
    for (double th2 : knees) {
      const double c2 = std::cos(th2), sn2 = std::sin(th2);
      // u = t2 + Ry(th2) t3 in (x, z); Ry(a) maps (x, z) to (c x + s z, -s x + c z).
      const double ux = t2.x() + c2 * t3.x() + sn2 * t3.z();
      const double uz = t2.z() - sn2 * t3.x() + c2 * t3.z();
      // Ry(th1) u = w  <=>  atan2(w_z, w_x) = atan2(u_z, u_x) - th1.
      const double th1 = std::atan2(uz, ux) - std::atan2(wz, wx);
      const Eigen::Vector3d base(WrapToPi(s0 * th0), WrapToPi(s1 * th1), WrapToPi(s2 * th2));
      // The wide hip-pitch and knee ranges (up to 5.9 rad) admit the 2 pi copies too.
      for (int k0 = -1; k0 <= 1; ++k0) {
        for (int k1 = -1; k1 <= 1; ++k1) {
          for (int k2 = -1; k2 <= 1; ++k2) {
            solutions->push_back(base + 2.0 * kPi * Eigen::Vector3d(k0, k1, k2));
          }
        }
      }
    }
  }
  if (solutions->empty()) {
    *why = reach_message;
    return false;
  }
  return true;
}

LegIkResult SolveAnalytic(const LegModel& leg, const Eigen::Vector3d& target, const Eigen::Vector3d& q_seed,
                          const LegIkOptions& options) {
  LegIkResult result;
  result.q = q_seed;
  std::vector<Eigen::Vector3d> candidates;
  std::string why;
  if (!AnalyticBranches(leg, target, q_seed, &candidates, &why)) {
    result.status = LegIkStatus::kOutOfReach;
    result.error_m = FkError(leg, q_seed, target);
    result.message = "leg " + leg.name + ": " + why + "; target " + FormatVector(target);
    return result;
  }
  // Order by distance to the seed; keep the nearest in-limit one (or the nearest overall).
  std::sort(candidates.begin(), candidates.end(), [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return (a - q_seed).squaredNorm() < (b - q_seed).squaredNorm();
  });
  const Eigen::Vector3d* chosen = nullptr;
  for (const Eigen::Vector3d& c : candidates) {
    if (!options.respect_limits || InLimits(leg, c, options.limit_slack)) {
      chosen = &c;
      break;
    }
  }
  if (chosen == nullptr) {
    result.status = LegIkStatus::kJointLimits;
    result.q = candidates.front();
    result.error_m = FkError(leg, result.q, target);
    result.message = "leg " + leg.name + ": target " + FormatVector(target) +
                     " reachable only outside the joint limits; nearest solution has " +
                     LimitViolation(leg, result.q, options.limit_slack);
    return result;
  }
  // Newton polish of the closed form (it is exact up to round-off in atan2/acos, which can
  // reach 1e-10 m near full reach); keep the polished value only if it stays in the limits.
  double error = 0.0;
  Eigen::Vector3d q = NewtonRefine(leg, target, *chosen, options, /*clamp=*/false, &error);
  if (options.respect_limits && !InLimits(leg, q, options.limit_slack)) {
    q = *chosen;
    error = FkError(leg, q, target);
  }
  result.q = q;
  result.error_m = error;
  if (!(error <= options.max_error_m)) {
    result.status = LegIkStatus::kOutOfReach;
    std::ostringstream out;
    out << "leg " << leg.name << ": best solution misses target " << FormatVector(target) << " by " << error
        << " m (accepting " << options.max_error_m << " m)";
    result.message = out.str();
    return result;
  }
  result.status = LegIkStatus::kOk;
  return result;
}

LegIkResult SolveNumerical(const LegModel& leg, const Eigen::Vector3d& target, const Eigen::Vector3d& q_seed,
                           const LegIkOptions& options) {
  LegIkResult result;
  Eigen::Vector3d seed = q_seed;
  if (options.respect_limits) {
    for (int i = 0; i < 3; ++i) seed(i) = std::clamp(seed(i), leg.joints[i].lower, leg.joints[i].upper);
  }
  double error = 0.0;
  result.q = NewtonRefine(leg, target, seed, options, options.respect_limits, &error);
  result.error_m = error;
  if (error <= options.max_error_m) {
    result.status = LegIkStatus::kOk;
    return result;
  }
  std::ostringstream out;
  out << "leg " << leg.name << ": Newton from the seed stopped " << error << " m from target "
      << FormatVector(target);
  if (options.respect_limits) {
    double free_error = 0.0;
    NewtonRefine(leg, target, q_seed, options, /*clamp=*/false, &free_error);
    if (free_error <= options.max_error_m) {
      result.status = LegIkStatus::kJointLimits;
      result.message = out.str() + "; reachable only outside the joint limits";
      return result;
    }
  }
  result.status = LegIkStatus::kOutOfReach;
  result.message = out.str() + " (local solver: out of reach, or a better seed is needed)";
  return result;
}

bool IsIdentityRotation(const Rigid3d& T) {
  return QuaternionLog<double>(T.q.normalized()).norm() < kStructureTolerance;
}

}  // namespace

bool LegIkOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(tolerance > 0.0)) return fail("tolerance must be > 0");
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(max_error_m > 0.0)) return fail("max_error_m must be > 0");
  if (!(limit_slack >= 0.0)) return fail("limit_slack must be >= 0");
  return true;
}

const char* LegIkStatusName(LegIkStatus status) {
  switch (status) {
    case LegIkStatus::kOk:
      return "ok";
    case LegIkStatus::kOutOfReach:
      return "out of reach";
    case LegIkStatus::kJointLimits:
      return "joint limits";
  }
  return "unknown";
}

bool IsRollPitchPitchLeg(const LegModel& leg) {
  for (int i = 0; i < 3; ++i) {
    if (!IsIdentityRotation(leg.joints[i].T_parent_joint)) return false;
  }
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY();
  auto along = [](const Eigen::Vector3d& a, const Eigen::Vector3d& u) {
    return (a - u).norm() < kStructureTolerance || (a + u).norm() < kStructureTolerance;
  };
  return along(leg.joints[0].axis, x) && along(leg.joints[1].axis, y) && along(leg.joints[2].axis, y);
}

LegIkResult SolveLegIk(const LegModel& leg, const Eigen::Vector3d& p_b_f, const Eigen::Vector3d& q_seed,
                       const LegIkOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("LegIkOptions: " + error);
  if (!p_b_f.allFinite() || !q_seed.allFinite()) {
    LegIkResult result;
    result.q = Eigen::Vector3d::Zero();
    result.error_m = std::numeric_limits<double>::infinity();
    result.message = "leg " + leg.name + ": non-finite target or seed";
    return result;
  }
  if (options.use_analytic && IsRollPitchPitchLeg(leg)) return SolveAnalytic(leg, p_b_f, q_seed, options);
  return SolveNumerical(leg, p_b_f, q_seed, options);
}

}  // namespace freedog
