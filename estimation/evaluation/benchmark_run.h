// Runs one estimator over one dataset and scores it against the dataset's reference
// trajectory: what freedog-bench does for every (dataset, estimator) pair.
#ifndef FREEDOG_ESTIMATION_EVALUATION_BENCHMARK_RUN_H_
#define FREEDOG_ESTIMATION_EVALUATION_BENCHMARK_RUN_H_

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "datasets/dataset.h"
#include "estimation/estimator.h"
#include "estimation/evaluation/trajectory_metrics.h"
#include "kinematics/robot_model.h"

namespace freedog {

struct BenchmarkOptions {
  AssociationOptions association;
  // RPE separation along the reference path [m]. 0.2 m is 2.5 steps of the thesis's 8 cm
  // crawl: long enough to average over the gait cycle, short against the 0.8 m trial.
  double rpe_distance_m = 0.2;
  bool IsValid(std::string* error) const;
};

// Slip decisions against the truth's slip events (truth/stances.csv, stances with slip set),
// per stance: a decision matches a stance of its foot whose interval, extended by
// `late_s` after lift-off (a release waits for the solve that sees the slip), contains it.
// precision = decisions in slipping stances / decisions matched to any stance or none,
// recall = slipping stances with a decision / slipping stances; NaN where undefined (no
// decisions, no events). Truth without stances leaves everything NaN and events 0.
struct SlipScore {
  size_t events = 0;     // truth slip events
  size_t decisions = 0;  // slip decisions
  double precision = std::nan("");
  double recall = std::nan("");
};

// An estimated (not surveyed) marker against truth/markers.yaml.
struct MarkerError {
  std::string family;
  int id = -1;
  size_t observations = 0;
  double position_error_m = std::nan("");
  double rotation_error_rad = std::nan("");
  double position_nees = std::nan("");  // 3-dof, with the estimate's position covariance
};

// An online camera calibration and marker map against the dataset's truth (estimators that
// report them): the final estimate, its errors (NaN without truth) and its NEES, and the
// first time after which the errors stayed within the convergence bounds.
struct CameraScore {
  bool reported = false;
  Eigen::Vector3d p_b_c = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_b_c = Eigen::Quaterniond::Identity();
  double td_s = std::nan("");
  double T_b_c_position_error_m = std::nan("");
  double T_b_c_rotation_error_rad = std::nan("");
  double td_error_s = std::nan("");
  double nees = std::nan("");  // 7-dof, of the final estimate with its covariance
  // Bounds: 3 mm, 0.3 deg, 2 ms (the online calibration's targets).
  double converged_after_s = std::nan("");  // since the first estimate; NaN when never
  // Unaligned position error RMS over the poses within 0.2 s of an image whose markers
  // entered the estimate, and over the others (drift between markers).
  double error_with_markers_rms_m = std::nan("");
  double error_without_markers_rms_m = std::nan("");
  double seconds_with_markers = 0.0;  // share of the run within 0.2 s of such an image [s]
  size_t markers = 0;                 // marker landmarks reported
  size_t markers_scored = 0;          // estimated (not surveyed) ones with truth
  double marker_position_error_max_m = std::nan("");
  double marker_position_error_median_m = std::nan("");
  double marker_rotation_error_max_rad = std::nan("");
  std::vector<MarkerError> marker_errors;  // one per scored marker, in the estimator's order
};

// One row of results.json.
struct BenchmarkRecord {
  std::string dataset;   // dataset folder name
  std::string scenario;  // dataset.yaml
  uint64_t seed = 0;     // dataset.yaml
  std::string estimator;
  std::string reference;        // "mocap" or "truth"
  size_t poses = 0;             // associated pose pairs
  double distance_m = 0.0;      // reference path length (DriftSummary)
  double displacement_m = 0.0;  // reference start-to-end distance
  double duration_s = 0.0;
  double final_error_m = 0.0;
  double max_error_m = 0.0;
  double drift_pct = 0.0;                  // final error, % of distance_m
  double drift_pct_of_displacement = 0.0;  // final error, % of displacement_m
  double yaw_drift_rad = 0.0;
  double ate_rmse_m = 0.0;     // after SE(3) alignment (TUM ATE)
  double rpe_trans_pct = 0.0;  // per rpe_distance_m of travel
  // Contact decisions against truth/contacts.csv (when both exist), per foot in the robot's
  // order, and the worst over feet; NaN when not scored.
  std::vector<double> contact_precision;
  std::vector<double> contact_recall;
  double contact_min_precision = std::nan("");
  double contact_min_recall = std::nan("");
  // Slip decisions against truth slip events (estimators that report them; ScoreSlips).
  SlipScore slips;
  // Consistency of the reported pose covariance (estimators that report one): mean NEES of
  // the 6-dof pose and of the 3-dof position over nees_samples instants; NaN otherwise.
  size_t nees_samples = 0;
  double nees_pose_mean = std::nan("");
  double nees_position_mean = std::nan("");
  double wall_s = 0.0;           // estimator time only (Initialize … Finish)
  double realtime_factor = 0.0;  // dataset duration / wall_s
  CameraScore camera;
  EstimatorHealth health;
  // The estimator's effective options (estimator_registry.h), recorded with the result;
  // null when the caller made the estimator itself.
  nlohmann::ordered_json options;
};

// The error of a camera calibration estimate against the truth, in the estimate's
// covariance tangent: [p_true - p (B); Log(q^-1 q_true) (C); td_true - td].
Eigen::Matrix<double, 7, 1> CameraCalibrationError(const CameraCalibrationEstimate& estimate,
                                                   const StoredTransform& T_b_c_true, double td_true_s);

// Scores an estimator's camera calibration and markers against dataset.truth (calibration,
// markers) into *score.
// `pairs` are the run's estimate-reference pairs.
void ScoreCamera(const Estimator& estimator, const Dataset& dataset, const std::vector<PosePair>& pairs,
                 CameraScore* score);

// The result of one run, with the series needed for plots.
struct BenchmarkRun {
  BenchmarkRecord record;
  std::vector<StampedPose> trajectory;  // the estimate, for the TUM file
  // The estimator's online camera calibration over time (empty when it has none).
  std::vector<CameraCalibrationEstimate> camera_calibrations;
  std::vector<double> error_time_s;  // time since the start of the reference
  std::vector<double> error_m;       // unaligned position error (the thesis's plot)
};

// NEES of pose covariances against a reference: the error d = [p_ref - p; Log(q^-1 q_ref)]
// (the covariance's tangent), d^T Sigma^-1 d for the pose (6 dof) and for the position
// block (3 dof), averaged over the instants the reference covers. Sets *samples.
void PoseNees(const std::vector<StampedPoseCovariance>& covariances,
              const std::vector<StampedPose>& reference, size_t* samples, double* pose_mean,
              double* position_mean);

// Two-sided 95 % bounds of the mean of n independent chi-square(dof) variables,
// chi2_{n dof}(0.025, 0.975) / n (Wilson-Hilferty approximation, Bar-Shalom et al. 2001 §5.4).
void MeanChiSquareBounds(int dof, size_t n, double* lower, double* upper);

// The reference T_w_b trajectory of a dataset: mocap poses of object "body" if there are
// any, else truth/body.csv. Sets *source to "mocap" or "truth". Throws std::invalid_argument
// naming the dataset when it has neither.
std::vector<StampedPose> ReferenceTrajectory(const Dataset& dataset, std::string* source);

// Precision and recall of contact decisions against the truth, per foot of `foot_names`
// (matched to the truth's foot names), each decision compared with the latest truth sample at
// or before it. Feet absent from the truth get NaN.
void ScoreContacts(const std::vector<ContactDecision>& decisions, const std::vector<std::string>& foot_names,
                   const Dataset& dataset, std::vector<double>* precision, std::vector<double>* recall);

// Slip decisions scored against the truth stances (SlipScore above).
SlipScore ScoreSlips(const std::vector<SlipDecision>& decisions, const std::vector<std::string>& foot_names,
                     const std::vector<StanceSample>& stances, double late_s = 0.1);

// Runs `estimator` (fresh, not yet initialised) on every measurement of `dataset` in time
// order, starting from the reference pose at the first joint sample, and scores it.
// `dataset_name` labels the record. A dataset whose columns are not in the robot's order is
// mapped first (on a copy; datasets/robot_order.h). Throws std::invalid_argument for a
// dataset without joints or reference, or an estimator that produces no pose overlapping
// the reference; DatasetError for a dataset that lacks one of the robot's joints.
BenchmarkRun RunBenchmark(const Dataset& dataset, const std::string& dataset_name, const RobotModel& robot,
                          const std::string& estimator_name, Estimator& estimator,
                          const BenchmarkOptions& options = {});

// What an estimator is told about a recorded run in the robot's order: its calibration,
// joint and foot names, markers, the camera's images, and the known start (the reference
// interpolated at the first joint sample). freedog-bench's setup, and freedog-estimator's
// (--setup). The setup reads images from `dataset`, which must outlive it. Throws
// std::invalid_argument, naming the dataset, when it has no joints or its reference does not
// cover the first joint sample.
EstimatorSetup DatasetEstimatorSetup(const Dataset& dataset, const std::string& dataset_name,
                                     const RobotModel& robot, const AssociationOptions& association = {});

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_EVALUATION_BENCHMARK_RUN_H_
