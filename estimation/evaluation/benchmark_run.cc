#include "estimation/evaluation/benchmark_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <opencv2/imgcodecs.hpp>

#include "datasets/replay.h"
#include "datasets/robot_order.h"
#include "kinematics/rotation.h"

namespace freedog {

bool BenchmarkOptions::IsValid(std::string* error) const {
  if (!association.IsValid(error)) return false;
  if (!(rpe_distance_m > 0.0) || !std::isfinite(rpe_distance_m)) {
    if (error) *error = "rpe_distance_m must be positive and finite";
    return false;
  }
  return true;
}

std::vector<StampedPose> ReferenceTrajectory(const Dataset& dataset, std::string* source) {
  std::vector<StampedPose> reference;
  for (const MocapSample& m : dataset.mocap) {
    if (m.object == kMocapBodyObject) reference.push_back({m.t_ns, m.p, m.q});
  }
  if (!reference.empty()) {
    if (source) *source = "mocap";
    return reference;
  }
  for (const BodyStateSample& b : dataset.truth.body) reference.push_back({b.t_ns, b.p_w_b, b.q_w_b});
  if (!reference.empty()) {
    if (source) *source = "truth";
    return reference;
  }
  throw std::invalid_argument("dataset has no reference trajectory (no mocap object '" +
                              std::string(kMocapBodyObject) + "' and no truth/body.csv)");
}

SlipScore ScoreSlips(const std::vector<SlipDecision>& decisions, const std::vector<std::string>& foot_names,
                     const std::vector<StanceSample>& stances, double late_s) {
  SlipScore score;
  if (stances.empty()) return score;
  const int64_t late_ns = static_cast<int64_t>(late_s * 1e9);
  std::vector<bool> found(stances.size(), false);
  size_t true_decisions = 0;
  for (const SlipDecision& d : decisions) {
    if (d.foot < 0 || d.foot >= static_cast<int>(foot_names.size())) continue;
    ++score.decisions;
    for (size_t i = 0; i < stances.size(); ++i) {
      const StanceSample& s = stances[i];
      if (s.foot != foot_names[d.foot] || d.t_ns < s.t_start_ns || d.t_ns > s.t_end_ns + late_ns) continue;
      if (s.slip) {
        ++true_decisions;
        found[i] = true;
      }
      break;
    }
  }
  size_t recalled = 0;
  for (size_t i = 0; i < stances.size(); ++i) {
    if (!stances[i].slip) continue;
    ++score.events;
    if (found[i]) ++recalled;
  }
  if (score.decisions > 0) score.precision = static_cast<double>(true_decisions) / score.decisions;
  if (score.events > 0) score.recall = static_cast<double>(recalled) / score.events;
  return score;
}

void ScoreContacts(const std::vector<ContactDecision>& decisions, const std::vector<std::string>& foot_names,
                   const Dataset& dataset, std::vector<double>* precision, std::vector<double>* recall) {
  const size_t n = foot_names.size();
  precision->assign(n, std::nan(""));
  recall->assign(n, std::nan(""));
  const std::vector<ContactSample>& truth = dataset.truth.contacts;
  if (truth.empty()) return;
  std::vector<int> column(n, -1);
  for (size_t k = 0; k < n; ++k) {
    for (size_t c = 0; c < dataset.foot_names.size(); ++c) {
      if (dataset.foot_names[c] == foot_names[k]) column[k] = static_cast<int>(c);
    }
  }
  std::vector<double> tp(n, 0), fp(n, 0), fn(n, 0);
  size_t i = 0;
  for (const ContactDecision& d : decisions) {
    if (d.t_ns < truth.front().t_ns) continue;
    while (i + 1 < truth.size() && truth[i + 1].t_ns <= d.t_ns) ++i;
    for (size_t k = 0; k < n && k < d.contact.size(); ++k) {
      if (column[k] < 0) continue;
      const bool true_contact = truth[i].contact[column[k]];
      if (d.contact[k] && true_contact) ++tp[k];
      if (d.contact[k] && !true_contact) ++fp[k];
      if (!d.contact[k] && true_contact) ++fn[k];
    }
  }
  for (size_t k = 0; k < n; ++k) {
    if (column[k] < 0) continue;
    if (tp[k] + fp[k] > 0) (*precision)[k] = tp[k] / (tp[k] + fp[k]);
    if (tp[k] + fn[k] > 0) (*recall)[k] = tp[k] / (tp[k] + fn[k]);
  }
}

EstimatorSetup DatasetEstimatorSetup(const Dataset& dataset, const std::string& dataset_name,
                                     const RobotModel& robot, const AssociationOptions& association) {
  if (dataset.joints.empty())
    throw std::invalid_argument("dataset " + dataset_name + " has no joint samples");
  std::string source;
  const std::vector<StampedPose> reference = ReferenceTrajectory(dataset, &source);
  // The known start: the reference interpolated at the first joint sample.
  StampedPose first_joint_time;
  first_joint_time.t_ns = dataset.joints.front().t_ns;
  const std::vector<PosePair> start = AssociatePoses({first_joint_time}, reference, association);
  if (start.empty()) {
    throw std::invalid_argument("dataset " + dataset_name +
                                ": the reference does not cover the first joint sample");
  }
  EstimatorSetup setup;
  setup.robot = &robot;
  setup.calibration = dataset.calibration;
  if (!dataset.frames.empty()) {
    // The frame's pixels: decoded in memory (a simulated dataset) or read from its PNG.
    setup.load_image = [&dataset](const CameraFrame& frame) -> cv::Mat {
      const std::ptrdiff_t k = &frame - dataset.frames.data();
      if (k < 0 || k >= static_cast<std::ptrdiff_t>(dataset.frame_images.size())) return cv::Mat();
      const FrameImage& image = dataset.frame_images[static_cast<size_t>(k)];
      if (!image.pixels.empty()) return image.pixels;
      return image.source_png.empty() ? cv::Mat() : cv::imread(image.source_png, cv::IMREAD_COLOR);
    };
  }
  setup.markers = dataset.markers;
  setup.joint_names = dataset.joint_names;
  setup.foot_names = dataset.foot_names;
  setup.initial_pose = {start.front().t_ns, start.front().reference.t, start.front().reference.q};
  return setup;
}

BenchmarkRun RunBenchmark(const Dataset& recorded, const std::string& dataset_name, const RobotModel& robot,
                          const std::string& estimator_name, Estimator& estimator,
                          const BenchmarkOptions& options) {
  // Estimators read robot order; a dataset in another order is mapped here, on a copy
  // (freedog-bench maps each dataset once when it reads it, so this is a no-op there).
  const bool in_order = InRobotOrder(recorded, robot);
  Dataset mapped;
  if (!in_order) {
    mapped = recorded;
    MapToRobotOrder(robot, &mapped);
  }
  const Dataset& dataset = in_order ? recorded : mapped;
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("BenchmarkOptions: " + error);
  const EstimatorSetup setup = DatasetEstimatorSetup(dataset, dataset_name, robot, options.association);
  BenchmarkRun run;
  BenchmarkRecord& r = run.record;
  r.dataset = dataset_name;
  r.scenario = dataset.info.scenario;
  r.seed = dataset.info.seed;
  r.estimator = estimator_name;
  const std::vector<StampedPose> reference = ReferenceTrajectory(dataset, &r.reference);

  const auto wall_start = std::chrono::steady_clock::now();
  estimator.Initialize(setup);
  DatasetReplay replay(dataset);
  Measurement m;
  while (replay.Next(&m)) estimator.Add(m);
  estimator.Finish();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  run.trajectory = estimator.trajectory();
  if (const std::vector<CameraCalibrationEstimate>* history = estimator.camera_calibrations())
    run.camera_calibrations = *history;
  r.health = estimator.health();
  const std::vector<PosePair> pairs = AssociatePoses(run.trajectory, reference, options.association);
  if (pairs.size() < 3) {
    throw std::invalid_argument("estimator " + estimator_name + " on " + dataset_name +
                                ": fewer than 3 estimated poses overlap the reference");
  }
  r.poses = pairs.size();
  const DriftSummary drift = ComputeDrift(pairs);
  r.distance_m = drift.distance_m;
  r.displacement_m = drift.displacement_m;
  r.drift_pct_of_displacement = drift.drift_pct_of_displacement;
  r.duration_s = drift.duration_s;
  r.final_error_m = drift.final_error_m;
  r.max_error_m = drift.max_error_m;
  r.drift_pct = drift.drift_pct;
  r.yaw_drift_rad = drift.final_yaw_error_rad;
  r.ate_rmse_m = ComputeAbsoluteError(pairs, Alignment::kSE3).translation.rmse;
  if (drift.distance_m > options.rpe_distance_m) {
    r.rpe_trans_pct =
        ComputeRelativeError(pairs, RelativeDelta::kDistance, options.rpe_distance_m).translation_pct;
  } else {
    r.rpe_trans_pct = std::nan("");  // too short a path for this separation
  }
  const double data_span_s =
      1e-9 * static_cast<double>(dataset.joints.back().t_ns - dataset.joints.front().t_ns);
  r.realtime_factor = r.wall_s > 0.0 ? data_span_s / r.wall_s : 0.0;

  if (const std::vector<ContactDecision>* decisions = estimator.contact_decisions()) {
    ScoreContacts(*decisions, robot.foot_names(), dataset, &r.contact_precision, &r.contact_recall);
    for (size_t k = 0; k < r.contact_precision.size(); ++k) {
      if (std::isnan(r.contact_min_precision) || r.contact_precision[k] < r.contact_min_precision) {
        r.contact_min_precision = r.contact_precision[k];
      }
      if (std::isnan(r.contact_min_recall) || r.contact_recall[k] < r.contact_min_recall) {
        r.contact_min_recall = r.contact_recall[k];
      }
    }
  }

  if (const std::vector<SlipDecision>* slips = estimator.slip_decisions()) {
    r.slips = ScoreSlips(*slips, robot.foot_names(), dataset.truth.stances);
  }

  if (const std::vector<StampedPoseCovariance>* covariances = estimator.pose_covariances()) {
    PoseNees(*covariances, reference, &r.nees_samples, &r.nees_pose_mean, &r.nees_position_mean);
  }
  ScoreCamera(estimator, dataset, pairs, &r.camera);

  const int64_t t0 = reference.front().t_ns;
  for (const PosePair& pair : pairs) {
    run.error_time_s.push_back(1e-9 * static_cast<double>(pair.t_ns - t0));
    run.error_m.push_back((pair.reference.t - pair.estimate.t).norm());
  }
  return run;
}

void PoseNees(const std::vector<StampedPoseCovariance>& covariances,
              const std::vector<StampedPose>& reference, size_t* samples, double* pose_mean,
              double* position_mean) {
  std::vector<StampedPose> at;
  for (const StampedPoseCovariance& c : covariances) at.push_back({c.t_ns, c.p, c.q});
  const std::vector<PosePair> pairs = AssociatePoses(at, reference);
  double pose_sum = 0.0, position_sum = 0.0;
  size_t n = 0;
  for (const PosePair& pair : pairs) {
    const auto it = std::find_if(covariances.begin(), covariances.end(),
                                 [&](const StampedPoseCovariance& c) { return c.t_ns == pair.t_ns; });
    if (it == covariances.end() || !it->covariance.allFinite()) continue;
    Eigen::Matrix<double, 6, 1> d;
    d.head<3>() = pair.reference.t - pair.estimate.t;
    d.tail<3>() = QuaternionLog<double>(Eigen::Quaterniond(pair.estimate.q.conjugate() * pair.reference.q));
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> full(it->covariance);
    const Eigen::LDLT<Eigen::Matrix3d> position(it->covariance.topLeftCorner<3, 3>());
    if (full.info() != Eigen::Success || position.info() != Eigen::Success) continue;
    pose_sum += d.dot(full.solve(d));
    position_sum += d.head<3>().dot(position.solve(Eigen::Vector3d(d.head<3>())));
    ++n;
  }
  *samples = n;
  *pose_mean = n > 0 ? pose_sum / static_cast<double>(n) : std::nan("");
  *position_mean = n > 0 ? position_sum / static_cast<double>(n) : std::nan("");
}

void MeanChiSquareBounds(int dof, size_t n, double* lower, double* upper) {
  // Wilson-Hilferty: (X/k)^(1/3) ~ N(1 - 2/(9k), 2/(9k)) for X ~ chi2(k), k = n dof.
  const double k = static_cast<double>(dof) * static_cast<double>(std::max<size_t>(n, 1));
  const double z = 1.959963984540054;
  const double m = 1.0 - 2.0 / (9.0 * k), s = std::sqrt(2.0 / (9.0 * k));
  *lower = k * std::pow(m - z * s, 3) / static_cast<double>(std::max<size_t>(n, 1));
  *upper = k * std::pow(m + z * s, 3) / static_cast<double>(std::max<size_t>(n, 1));
}

Eigen::Matrix<double, 7, 1> CameraCalibrationError(const CameraCalibrationEstimate& estimate,
                                                   const StoredTransform& T_b_c_true, double td_true_s) {
  Eigen::Matrix<double, 7, 1> d;
  d.head<3>() = T_b_c_true.translation - estimate.p_b_c;
  const Eigen::AngleAxisd aa(estimate.q_b_c.conjugate() * T_b_c_true.rotation.normalized());
  d.segment<3>(3) = aa.angle() * aa.axis();
  d(6) = td_true_s - estimate.td_s;
  return d;
}

void ScoreCamera(const Estimator& estimator, const Dataset& dataset, const std::vector<PosePair>& pairs,
                 CameraScore* score) {
  *score = CameraScore();
  if (const std::vector<int64_t>* seen = estimator.marker_observation_times(); seen && !pairs.empty()) {
    constexpr int64_t kNear = 200000000;  // 0.2 s
    double sum_with = 0.0, sum_without = 0.0;
    size_t n_with = 0, n_without = 0;
    size_t j = 0;
    for (const PosePair& p : pairs) {
      while (j < seen->size() && (*seen)[j] < p.t_ns - kNear) ++j;
      const bool near = j < seen->size() && (*seen)[j] <= p.t_ns + kNear;
      const double e2 = (p.reference.t - p.estimate.t).squaredNorm();
      (near ? sum_with : sum_without) += e2;
      ++(near ? n_with : n_without);
    }
    if (n_with > 0) score->error_with_markers_rms_m = std::sqrt(sum_with / static_cast<double>(n_with));
    if (n_without > 0)
      score->error_without_markers_rms_m = std::sqrt(sum_without / static_cast<double>(n_without));
    const double span = 1e-9 * static_cast<double>(pairs.back().t_ns - pairs.front().t_ns);
    score->seconds_with_markers = span * static_cast<double>(n_with) / static_cast<double>(pairs.size());
  }
  const std::vector<CameraCalibrationEstimate>* history = estimator.camera_calibrations();
  if (!history || history->empty()) return;
  score->reported = true;
  const CameraCalibrationEstimate& last = history->back();
  score->p_b_c = last.p_b_c;
  score->q_b_c = last.q_b_c;
  score->td_s = last.td_s;
  const std::optional<Calibration>& truth = dataset.truth.calibration;
  if (truth && truth->T_b_c && truth->td_s) {
    const auto errors = [&](const CameraCalibrationEstimate& e) {
      return CameraCalibrationError(e, *truth->T_b_c, *truth->td_s);
    };
    const Eigen::Matrix<double, 7, 1> d = errors(last);
    score->T_b_c_position_error_m = d.head<3>().norm();
    score->T_b_c_rotation_error_rad = d.segment<3>(3).norm();
    score->td_error_s = std::abs(d(6));
    if (last.covariance.allFinite()) {
      const Eigen::LDLT<Eigen::Matrix<double, 7, 7>> ldlt(last.covariance);
      if (ldlt.info() == Eigen::Success) score->nees = d.dot(ldlt.solve(d));
    }
    // Convergence: the first estimate after which every later one stays within the bounds.
    constexpr double kPosition = 3e-3, kRotation = 0.3 * M_PI / 180.0, kTd = 2e-3;
    std::optional<int64_t> since;
    for (const CameraCalibrationEstimate& e : *history) {
      const Eigen::Matrix<double, 7, 1> de = errors(e);
      const bool within =
          de.head<3>().norm() <= kPosition && de.segment<3>(3).norm() <= kRotation && std::abs(de(6)) <= kTd;
      if (!within) {
        since.reset();
      } else if (!since) {
        since = e.t_ns;
      }
    }
    if (since) score->converged_after_s = 1e-9 * static_cast<double>(*since - history->front().t_ns);
  }
  if (const std::vector<MarkerEstimate>* markers = estimator.marker_estimates()) {
    score->markers = markers->size();
    std::vector<double> position_errors;
    double rotation_max = 0.0;
    for (const MarkerEstimate& m : *markers) {
      if (m.surveyed || m.observations == 0 || !dataset.truth.markers) continue;
      const MapLandmark* t = dataset.truth.markers->Find(m.family, m.id);
      if (!t) continue;
      MarkerError e;
      e.family = m.family;
      e.id = m.id;
      e.observations = m.observations;
      const Eigen::Vector3d dp = t->T_w_m.translation - m.p_w_m;
      e.position_error_m = dp.norm();
      e.rotation_error_rad = Eigen::AngleAxisd(m.q_w_m.conjugate() * t->T_w_m.rotation.normalized()).angle();
      const Eigen::Matrix3d P = m.covariance.topLeftCorner<3, 3>();
      if (P.allFinite()) {
        const Eigen::LDLT<Eigen::Matrix3d> ldlt(P);
        if (ldlt.info() == Eigen::Success && ldlt.isPositive()) e.position_nees = dp.dot(ldlt.solve(dp));
      }
      score->marker_errors.push_back(e);
      position_errors.push_back(e.position_error_m);
      rotation_max = std::max(rotation_max, e.rotation_error_rad);
    }
    score->markers_scored = position_errors.size();
    if (!position_errors.empty()) {
      std::sort(position_errors.begin(), position_errors.end());
      score->marker_position_error_max_m = position_errors.back();
      score->marker_position_error_median_m = position_errors[position_errors.size() / 2];
      score->marker_rotation_error_max_rad = rotation_max;
    }
  }
}

}  // namespace freedog
