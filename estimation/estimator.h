// The interface every pose estimator implements so that freedog-bench (and later the
// online process) can run it on any dataset: measurements go in one at a time in time
// order, exactly as a robot would deliver them, and a T_w_b trajectory comes out.
#ifndef FREEDOG_ESTIMATION_ESTIMATOR_H_
#define FREEDOG_ESTIMATION_ESTIMATOR_H_

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "datasets/calibration.h"
#include "datasets/marker_map.h"
#include "datasets/measurements.h"
#include "datasets/tum_trajectory.h"
#include "kinematics/robot_model.h"
#include "vision/marker_detection.h"

namespace freedog {

// What an estimator is told before the first measurement.
struct EstimatorSetup {
  const RobotModel* robot = nullptr;
  // Nominal calibration as the dataset states it (never the simulator's truth).
  Calibration calibration;
  // Joint and foot column names of the measurements. They must be the robot's order
  // (RobotModel::joint_names(), foot_names(); feet may be empty): a dataset is mapped once at
  // the boundary (datasets/robot_order.h), not by each estimator on every tick.
  std::vector<std::string> joint_names;
  std::vector<std::string> foot_names;
  // The known start (§4.4: every odometry model starts from a known pose): T_w_b at
  // initial_pose.t_ns, taken from the reference trajectory.
  StampedPose initial_pose;
  // The camera's images, for estimators that use them: the pixels of a frame (CV_8UC3 BGR),
  // or an empty matrix when it cannot be read (the estimator counts and skips it). Unset: the
  // estimator has no camera. freedog-bench reads the dataset's cam0/ PNGs; an online process
  // hands over its receive buffer.
  std::function<cv::Mat(const CameraFrame&)> load_image;
  // Or the markers found in a frame by a detector elsewhere (a detector process, a cache of
  // detections): used instead of load_image and the estimator's own detectors when set.
  std::function<std::vector<MarkerDetection>(const CameraFrame&)> frame_detections;
  // The markers to look for and, when surveyed, where they are (the dataset's markers.yaml).
  std::optional<MarkerMap> markers;
};

// Counts of what an estimator met along the way, for the report.
struct EstimatorHealth {
  size_t measurements = 0;         // passed to Add
  size_t rejected = 0;             // ignored as invalid (NaN, out of order, duplicate, …)
  size_t degraded = 0;             // ticks where the estimator ran with reduced information
  std::vector<std::string> notes;  // the first few reasons, human-readable

  // Records a note, keeping at most kMaxNotes so that a long faulty run stays readable.
  static constexpr size_t kMaxNotes = 20;
  void Note(const std::string& note) {
    if (notes.size() < kMaxNotes) notes.push_back(note);
  }
  // A stamp as the notes print it: seconds to the millisecond, "12.345 s".
  static std::string Seconds(int64_t t_ns) {
    std::ostringstream out;
    out.precision(3);
    out << std::fixed << 1e-9 * static_cast<double>(t_ns) << " s";
    return out.str();
  }
};

// The feet an estimator took to be on the ground at one instant, in the robot's leg order
// (RobotModel::foot_names()).
struct ContactDecision {
  int64_t t_ns = 0;
  std::vector<bool> contact;
};

// A foot the estimator found slipping (e.g. a released foothold): when, and which foot in
// the robot's leg order.
struct SlipDecision {
  int64_t t_ns = 0;
  int foot = 0;
};

// A pose estimate with its covariance, [dp (W); dphi (B)] with q_true = q * Exp(dphi): the
// PoseManifold tangent of state_blocks.h. For consistency checks (NEES).
struct StampedPoseCovariance {
  int64_t t_ns = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
};

// The camera's extrinsic and time offset as an estimator holds them at t_ns, with their 1σ
// covariance [dp (B); dphi; dtd] (T_b_c's PoseManifold tangent, then td), NaN when not computed.
struct CameraCalibrationEstimate {
  int64_t t_ns = 0;
  Eigen::Vector3d p_b_c = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_b_c = Eigen::Quaterniond::Identity();
  double td_s = 0.0;
  Eigen::Matrix<double, 7, 7> covariance = Eigen::Matrix<double, 7, 7>::Constant(std::nan(""));
  bool extrinsic_held = false;  // held at its value in the latest solve (not excited)
  bool td_held = false;
};

// A marker landmark as an estimator holds it (T_w_m, [dp (W); dphi (M)] covariance, NaN when
// not computed).
struct MarkerEstimate {
  std::string family;
  int id = -1;
  Eigen::Vector3d p_w_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_w_m = Eigen::Quaterniond::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Constant(std::nan(""));
  bool surveyed = false;  // its pose came from the map (fixed, or held by the survey's prior)
  size_t observations = 0;
};

class Estimator {
 public:
  virtual ~Estimator() = default;

  // Prepares for a run. Throws std::invalid_argument when the setup cannot be used
  // (e.g. joint names that do not match the robot), naming the problem.
  virtual void Initialize(const EstimatorSetup& setup) = 0;
  // One measurement, in time order as DatasetReplay yields them. Invalid measurements are
  // counted in health() and skipped, never fatal.
  virtual void Add(const Measurement& measurement) = 0;
  // Called once after the last measurement (batch estimators solve here).
  virtual void Finish() {}
  // The estimated T_w_b trajectory so far.
  virtual const std::vector<StampedPose>& trajectory() const = 0;
  virtual const EstimatorHealth& health() const = 0;
  // Contact decisions per tick, for estimators that make them (scored against truth by
  // freedog-bench); nullptr otherwise.
  virtual const std::vector<ContactDecision>* contact_decisions() const { return nullptr; }
  // Slips found, for estimators that look for them (scored against truth/stances.csv);
  // nullptr otherwise.
  virtual const std::vector<SlipDecision>* slip_decisions() const { return nullptr; }
  // Pose covariances at some instants, for estimators that report them; nullptr otherwise.
  virtual const std::vector<StampedPoseCovariance>* pose_covariances() const { return nullptr; }
  // For estimators that calibrate a camera online: the estimate over time (the last entry is
  // the final one); nullptr otherwise.
  virtual const std::vector<CameraCalibrationEstimate>* camera_calibrations() const { return nullptr; }
  // For estimators with marker landmarks: each marker at the end of the run; nullptr otherwise.
  virtual const std::vector<MarkerEstimate>* marker_estimates() const { return nullptr; }
  // For estimators with a camera: the true times (t_stamp + td) of the images whose markers
  // entered the estimate, for scoring the pose while a marker is in view; nullptr otherwise.
  virtual const std::vector<int64_t>* marker_observation_times() const { return nullptr; }
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ESTIMATOR_H_
