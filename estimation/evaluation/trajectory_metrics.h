// Trajectory accuracy metrics with the definitions of the TUM RGB-D benchmark tools
// (Sturm et al., IROS 2012: evaluate_ate.py, evaluate_rpe.py) so that figures compare with
// published ones, plus the plain "error from a known start" that the thesis plots (§4.4,
// Fig. 4.5) and drift as a percentage of the distance travelled.
//
// Vocabulary: `reference` is the ground truth (mocap or simulator truth), `estimate` the
// trajectory under test; both are T_w_b poses (StampedPose: p = p_w_b, q = q_w_b).
#ifndef FREEDOG_ESTIMATION_EVALUATION_TRAJECTORY_METRICS_H_
#define FREEDOG_ESTIMATION_EVALUATION_TRAJECTORY_METRICS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "datasets/tum_trajectory.h"
#include "kinematics/rigid_transform.h"

namespace freedog {

// One estimated pose and the reference pose at the same instant.
struct PosePair {
  int64_t t_ns = 0;
  Rigid3d estimate;   // T_w_b estimated
  Rigid3d reference;  // T_w_b true
};

struct AssociationOptions {
  // The reference is interpolated at each estimate time (slerp / linear) when the two
  // reference samples around it are at most this far apart; estimates in longer gaps, or
  // outside the reference's time span, are dropped. 0.1 s bridges a few lost 120 Hz mocap
  // frames but never a real tracking outage.
  double max_reference_gap_s = 0.1;
  // Estimate times are shifted by this before association (a known clock offset) [s].
  double time_offset_s = 0.0;

  bool IsValid(std::string* error) const;
};

// Pairs each estimated pose with the reference interpolated at its time stamp. Both
// trajectories must be sorted by time (as the TUM reader guarantees).
std::vector<PosePair> AssociatePoses(const std::vector<StampedPose>& estimate,
                                     const std::vector<StampedPose>& reference,
                                     const AssociationOptions& options = {});

enum class Alignment {
  kNone,       // compare as they are: the thesis's error from a known start (§4.4)
  kFirstPose,  // move the estimate rigidly so that its first pose equals the reference's
  kSE3,        // least-squares rigid alignment of the positions (Horn 1987 / Umeyama 1991)
};

// Rigid transform T_ref_est that maps the estimate's world into the reference's world
// under `alignment`: the estimate compared is T_ref_est * T_w_b(estimate).
Rigid3d AlignTrajectories(const std::vector<PosePair>& pairs, Alignment alignment);

// Summary statistics of a list of errors, as evaluate_ate.py prints them.
struct ErrorStatistics {
  size_t count = 0;
  double rmse = 0.0, mean = 0.0, median = 0.0, std = 0.0, min = 0.0, max = 0.0;
};
ErrorStatistics ComputeStatistics(std::vector<double> errors);

struct AbsoluteError {
  Rigid3d T_ref_est;                  // the alignment applied
  std::vector<double> translation_m;  // per pair, |p_ref - p_est aligned|
  std::vector<double> rotation_rad;   // per pair, angle of R_ref^T R_est aligned
  ErrorStatistics translation;        // of translation_m
  ErrorStatistics rotation;           // of rotation_rad
};

// Absolute trajectory error (ATE) after `alignment`.
AbsoluteError ComputeAbsoluteError(const std::vector<PosePair>& pairs, Alignment alignment);

// Relative pose error (RPE) over pairs of poses separated by `delta` in time [s] or in
// distance travelled along the reference [m]: E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j) for reference
// Q and estimate P (evaluate_rpe.py). Pairs are formed from every pose i to the first pose j
// at or beyond the separation. Per-distance errors are also given as a percentage of delta
// (the KITTI-style drift figure).
enum class RelativeDelta { kTime, kDistance };
struct RelativeError {
  RelativeDelta kind = RelativeDelta::kTime;
  double delta = 0.0;
  std::vector<double> translation_m;
  std::vector<double> rotation_rad;
  ErrorStatistics translation;
  ErrorStatistics rotation;
  // mean translational error over the actual separation, in percent (per-distance only:
  // per pair |e_t| / distance travelled between i and j * 100, averaged).
  double translation_pct = 0.0;
};
RelativeError ComputeRelativeError(const std::vector<PosePair>& pairs, RelativeDelta kind, double delta);

// Length of a measured path [m]. Summing every step of a noisy track inflates it (0.3 mm
// of mocap noise per 120 Hz sample adds metres over a minute), so the length is measured
// in chords of at least `min_step_m`: a point counts once it is that far from the last
// counted one. 1 cm chords keep the inflation from 0.3 mm noise near 0.5 % and shorten a
// path curving at 0.1 m radius by less than 0.05 % (chord c, radius R: c^2 / 24 R^2).
inline constexpr double kPathChordM = 0.01;
double PathLength(const std::vector<Eigen::Vector3d>& points, double min_step_m = kPathChordM);
// Distance travelled along the path at every point (non-decreasing, 0 at the first point),
// measured in the same chords.
std::vector<double> DistanceAlongPath(const std::vector<Eigen::Vector3d>& points,
                                      double min_step_m = kPathChordM);

// Path length of the reference over the pairs [m] (PathLength of its positions).
double ReferenceDistance(const std::vector<PosePair>& pairs);

// The thesis's headline figures (§4.4): with no alignment, the error at the last pose and
// the largest error along the way, and the final error as a percentage of the distance
// the reference travelled.
struct DriftSummary {
  // Path length of the reference (PathLength). A crawl sways sideways over each support
  // triangle, so its path is longer than its progress: the thesis's 40-step trial "travels
  // 0.8 m" in displacement, about 1.3 m in path.
  double distance_m = 0.0;
  // Straight-line distance from the first to the last reference position (m).
  double displacement_m = 0.0;
  double duration_s = 0.0;
  double final_error_m = 0.0;
  double max_error_m = 0.0;
  double drift_pct = 0.0;                  // final_error_m / distance_m * 100
  double drift_pct_of_displacement = 0.0;  // final_error_m / displacement_m * 100 (the thesis's basis)
  double final_yaw_error_rad = 0.0;        // yaw of R_ref^T R_est at the last pose
};
DriftSummary ComputeDrift(const std::vector<PosePair>& pairs);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_EVALUATION_TRAJECTORY_METRICS_H_
