#include "estimation/evaluation/trajectory_metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <Eigen/Geometry>

#include "kinematics/rotation.h"

namespace freedog {
namespace {

Rigid3d ToRigid(const StampedPose& pose) { return Rigid3d(pose.q.normalized(), pose.p); }

double RotationAngle(const Eigen::Quaterniond& q) {
  // 2 atan2(|v|, |w|) is accurate for small and large angles alike, unlike acos(w).
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

void RequireSorted(const std::vector<StampedPose>& poses, const char* which) {
  for (size_t i = 1; i < poses.size(); ++i) {
    if (poses[i].t_ns <= poses[i - 1].t_ns) {
      throw std::invalid_argument(std::string("AssociatePoses: ") + which +
                                  " trajectory is not strictly increasing in time at pose " +
                                  std::to_string(i));
    }
  }
}

}  // namespace

bool AssociationOptions::IsValid(std::string* error) const {
  if (!(max_reference_gap_s > 0.0) || !std::isfinite(max_reference_gap_s)) {
    if (error) *error = "max_reference_gap_s must be positive and finite";
    return false;
  }
  if (!std::isfinite(time_offset_s)) {
    if (error) *error = "time_offset_s must be finite";
    return false;
  }
  return true;
}

std::vector<PosePair> AssociatePoses(const std::vector<StampedPose>& estimate,
                                     const std::vector<StampedPose>& reference,
                                     const AssociationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("AssociationOptions: " + error);
  RequireSorted(estimate, "estimated");
  RequireSorted(reference, "reference");
  const int64_t offset_ns = static_cast<int64_t>(std::llround(options.time_offset_s * 1e9));
  const int64_t max_gap_ns = static_cast<int64_t>(std::llround(options.max_reference_gap_s * 1e9));

  std::vector<PosePair> pairs;
  pairs.reserve(estimate.size());
  size_t k = 0;  // reference[k] is the last sample at or before t (both lists are sorted)
  for (const StampedPose& est : estimate) {
    const int64_t t = est.t_ns + offset_ns;
    while (k + 1 < reference.size() && reference[k + 1].t_ns <= t) ++k;
    if (reference.empty() || t < reference[k].t_ns) continue;
    Rigid3d ref;
    if (reference[k].t_ns == t) {
      ref = ToRigid(reference[k]);
    } else if (k + 1 < reference.size() && reference[k + 1].t_ns - reference[k].t_ns <= max_gap_ns) {
      const double s = static_cast<double>(t - reference[k].t_ns) /
                       static_cast<double>(reference[k + 1].t_ns - reference[k].t_ns);
      ref = Interpolate(ToRigid(reference[k]), ToRigid(reference[k + 1]), s);
    } else {
      continue;  // past the end of the reference, or inside a gap in it
    }
    pairs.push_back({t, ToRigid(est), ref});
  }
  return pairs;
}

Rigid3d AlignTrajectories(const std::vector<PosePair>& pairs, Alignment alignment) {
  if (pairs.empty()) throw std::invalid_argument("AlignTrajectories: no associated poses");
  switch (alignment) {
    case Alignment::kNone:
      return Rigid3d::Identity();
    case Alignment::kFirstPose:
      return pairs.front().reference * pairs.front().estimate.Inverse();
    case Alignment::kSE3: {
      if (pairs.size() < 3) {
        throw std::invalid_argument("AlignTrajectories: SE(3) alignment needs at least 3 poses");
      }
      Eigen::Matrix3Xd est(3, pairs.size()), ref(3, pairs.size());
      for (size_t i = 0; i < pairs.size(); ++i) {
        est.col(i) = pairs[i].estimate.t;
        ref.col(i) = pairs[i].reference.t;
      }
      // Umeyama (1991) without scale: the closed-form least-squares rigid transform, the
      // same as Horn's method that evaluate_ate.py uses.
      const Eigen::Matrix4d T = Eigen::umeyama(est, ref, /*with_scaling=*/false);
      return Rigid3d::FromMatrix(T);
    }
  }
  return Rigid3d::Identity();
}

ErrorStatistics ComputeStatistics(std::vector<double> errors) {
  ErrorStatistics s;
  s.count = errors.size();
  if (errors.empty()) return s;
  const double n = static_cast<double>(errors.size());
  double sum = 0.0, sum_sq = 0.0;
  for (double e : errors) {
    sum += e;
    sum_sq += e * e;
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  // Population standard deviation, as numpy.std in the TUM scripts.
  s.std = std::sqrt(std::max(0.0, sum_sq / n - s.mean * s.mean));
  std::sort(errors.begin(), errors.end());
  s.min = errors.front();
  s.max = errors.back();
  const size_t mid = errors.size() / 2;
  s.median = errors.size() % 2 ? errors[mid] : 0.5 * (errors[mid - 1] + errors[mid]);
  return s;
}

AbsoluteError ComputeAbsoluteError(const std::vector<PosePair>& pairs, Alignment alignment) {
  AbsoluteError result;
  result.T_ref_est = AlignTrajectories(pairs, alignment);
  for (const PosePair& pair : pairs) {
    const Rigid3d aligned = result.T_ref_est * pair.estimate;
    result.translation_m.push_back((pair.reference.t - aligned.t).norm());
    result.rotation_rad.push_back(RotationAngle(pair.reference.q.conjugate() * aligned.q));
  }
  result.translation = ComputeStatistics(result.translation_m);
  result.rotation = ComputeStatistics(result.rotation_rad);
  return result;
}

std::vector<double> DistanceAlongPath(const std::vector<Eigen::Vector3d>& points, double min_step_m) {
  std::vector<double> along(points.size(), 0.0);
  if (points.empty()) return along;
  double counted = 0.0;
  Eigen::Vector3d last = points.front();
  for (size_t i = 1; i < points.size(); ++i) {
    const double step = (points[i] - last).norm();
    if (step >= min_step_m) {
      counted += step;
      last = points[i];
    }
    // Between counted points, the partial chord so far (exact on a straight segment);
    // held non-decreasing against noise.
    along[i] = std::max(along[i - 1], counted + (points[i] - last).norm());
  }
  return along;
}

double PathLength(const std::vector<Eigen::Vector3d>& points, double min_step_m) {
  return points.empty() ? 0.0 : DistanceAlongPath(points, min_step_m).back();
}

namespace {
std::vector<Eigen::Vector3d> ReferencePositions(const std::vector<PosePair>& pairs) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(pairs.size());
  for (const PosePair& pair : pairs) points.push_back(pair.reference.t);
  return points;
}
}  // namespace

double ReferenceDistance(const std::vector<PosePair>& pairs) { return PathLength(ReferencePositions(pairs)); }

RelativeError ComputeRelativeError(const std::vector<PosePair>& pairs, RelativeDelta kind, double delta) {
  if (!(delta > 0.0) || !std::isfinite(delta)) {
    throw std::invalid_argument("ComputeRelativeError: delta must be positive and finite");
  }
  RelativeError result;
  result.kind = kind;
  result.delta = delta;
  // Position of every pose along the chosen axis: time [s] or distance travelled [m].
  std::vector<double> along(pairs.size(), 0.0);
  if (kind == RelativeDelta::kDistance) {
    along = DistanceAlongPath(ReferencePositions(pairs));
  } else {
    for (size_t i = 1; i < pairs.size(); ++i) {
      along[i] = 1e-9 * static_cast<double>(pairs[i].t_ns - pairs[0].t_ns);
    }
  }
  // Separations are sums of rounded numbers: a pose that is delta away up to round-off
  // counts as at the separation, or the pair would jump to the next pose.
  const double slack = 1e-9 * std::max(1.0, delta);
  double pct_sum = 0.0;
  size_t j = 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < pairs.size() && along[j] + slack < along[i] + delta) ++j;
    if (j >= pairs.size()) break;
    const Rigid3d ref_motion = pairs[i].reference.Inverse() * pairs[j].reference;
    const Rigid3d est_motion = pairs[i].estimate.Inverse() * pairs[j].estimate;
    const Rigid3d e = ref_motion.Inverse() * est_motion;
    result.translation_m.push_back(e.t.norm());
    result.rotation_rad.push_back(RotationAngle(e.q));
    if (kind == RelativeDelta::kDistance) pct_sum += 100.0 * e.t.norm() / (along[j] - along[i]);
  }
  result.translation = ComputeStatistics(result.translation_m);
  result.rotation = ComputeStatistics(result.rotation_rad);
  if (kind == RelativeDelta::kDistance && !result.translation_m.empty()) {
    result.translation_pct = pct_sum / static_cast<double>(result.translation_m.size());
  }
  return result;
}

DriftSummary ComputeDrift(const std::vector<PosePair>& pairs) {
  if (pairs.empty()) throw std::invalid_argument("ComputeDrift: no associated poses");
  DriftSummary d;
  d.distance_m = ReferenceDistance(pairs);
  d.duration_s = 1e-9 * static_cast<double>(pairs.back().t_ns - pairs.front().t_ns);
  for (const PosePair& pair : pairs) {
    d.max_error_m = std::max(d.max_error_m, (pair.reference.t - pair.estimate.t).norm());
  }
  const PosePair& last = pairs.back();
  d.final_error_m = (last.reference.t - last.estimate.t).norm();
  d.displacement_m = (pairs.back().reference.t - pairs.front().reference.t).norm();
  d.drift_pct = d.distance_m > 0.0 ? 100.0 * d.final_error_m / d.distance_m : 0.0;
  d.drift_pct_of_displacement = d.displacement_m > 0.0 ? 100.0 * d.final_error_m / d.displacement_m : 0.0;
  const Eigen::Matrix3d R = (last.reference.q.conjugate() * last.estimate.q).toRotationMatrix();
  d.final_yaw_error_rad = std::atan2(R(1, 0), R(0, 0));
  return d;
}

}  // namespace freedog
