// The interface every pose estimator implements so that freedog-bench (and later the
// online process) can run it on any dataset: measurements go in one at a time in time
// order, exactly as a robot would deliver them, and a T_w_b trajectory comes out.
#ifndef FREEDOG_ESTIMATION_ESTIMATOR_H_
#define FREEDOG_ESTIMATION_ESTIMATOR_H_

#include <cstdint>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "datasets/calibration.h"
#include "datasets/measurements.h"
#include "datasets/tum_trajectory.h"
#include "kinematics/robot_model.h"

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
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ESTIMATOR_H_
