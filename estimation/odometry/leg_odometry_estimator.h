// Runs one of the leg-odometry models of §4.1–4.3 on a dataset's measurement stream, as a
// robot would: a tick per joint sample (100 Hz), feet in stance from the contact detector
// (drift-compensated foot force fused with kinematic cues, never the simulator's truth),
// and, for rolling contact, the body orientation from the IMU's onboard estimate or from
// mocap.
#ifndef FREEDOG_ESTIMATION_ODOMETRY_LEG_ODOMETRY_ESTIMATOR_H_
#define FREEDOG_ESTIMATION_ODOMETRY_LEG_ODOMETRY_ESTIMATOR_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimation/estimator.h"
#include "estimation/odometry/backlash_compensation.h"
#include "estimation/odometry/contact_detection.h"
#include "estimation/odometry/joint_force_pairing.h"
#include "estimation/odometry/leg_odometry.h"

namespace freedog {

struct LegOdometryEstimatorOptions {
  enum class Orientation {
    kNone,   // the model needs none (naive, kinodynamic)
    kImu,    // the IMU's onboard estimate, yaw-aligned to the known start (§4.2, "IMU orient")
    kMocap,  // the mocap body orientation (§4.2's "Mocap orient" comparison)
  };
  Orientation orientation = Orientation::kNone;
  ContactDetectorOptions contact;
  // Remove the gear backlash from the encoder readings where the dataset reports actuator
  // torques (joints.csv tau_ columns) whose sign gives the flank (kinematics/
  // backlash_compensation.h; deadband from calibration.yaml encoder_backlash). Off by
  // default, the thesis's models on raw encoders: it helps the crawl (rolling 4.5 -> 2.1 cm)
  // but hurts the trot (4.3 -> 6.5 cm), whose torques hover near zero where the flank is
  // ambiguous and every misjudged flank is integrated as a step. The flank is weighed by its
  // probability when calibration.yaml states joint_torque_sigma (soft), else thresholded at
  // backlash_torque_nm. (A hysteretic flank tracker was tried and was worse on both gaits.)
  bool compensate_backlash = false;
  double backlash_torque_nm = 0.06;
  // Use the foot-force cue when the dataset has feet.csv (the kinematic cue is always used).
  bool use_foot_force = true;
  // A foot-force sample older than this at a joint tick is not used for that tick (s).
  double max_force_age_s = 0.02;
  // An orientation sample older than this at a joint tick is not used: the model then sees
  // no orientation and holds its pose (s). 0.05 s covers a dropped 100 Hz IMU sample or two.
  double max_orientation_age_s = 0.05;

  // The fields for datasets/options_io.h (YAML, --set, the options record).
  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Enum("orientation", orientation,
           {{"none", Orientation::kNone}, {"imu", Orientation::kImu}, {"mocap", Orientation::kMocap}},
           "orientation source of the model");
    v.Group("contact", contact);
    v.Field("compensate_backlash", compensate_backlash,
            "take the gear backlash out of the encoders (torque flank)");
    v.Field("backlash_torque_nm", backlash_torque_nm, "torque above which the flank is trusted [N m]");
    v.Field("use_foot_force", use_foot_force, "use the foot force sensors in contact detection");
    v.Field("max_force_age_s", max_force_age_s, "longest a joint tick waits for its foot force [s]");
    v.Field("max_orientation_age_s", max_orientation_age_s, "oldest orientation sample used [s]");
  }

  bool IsValid(std::string* error) const;
};

class LegOdometryEstimator : public Estimator {
 public:
  using ModelFactory = std::function<std::unique_ptr<LegOdometry>(const RobotModel&)>;

  LegOdometryEstimator(ModelFactory make_model, const LegOdometryEstimatorOptions& options);

  void Initialize(const EstimatorSetup& setup) override;
  void Add(const Measurement& measurement) override;
  void Finish() override;
  const std::vector<StampedPose>& trajectory() const override { return trajectory_; }
  const EstimatorHealth& health() const override { return health_; }

  // Contact decisions per processed tick (for plots and the contact benchmark).
  const std::vector<ContactDecision>* contact_decisions() const override { return &contacts_; }

 private:
  struct TimedQuaternion {
    int64_t t_ns = 0;
    Eigen::Quaterniond q;
  };

  void ProcessTick(const JointSample& joints);
  std::optional<Eigen::Quaterniond> OrientationAt(int64_t t_ns) const;
  void Degraded(const std::string& note);

  ModelFactory make_model_;
  LegOdometryEstimatorOptions options_;
  const RobotModel* robot_ = nullptr;
  std::unique_ptr<LegOdometry> model_;
  ContactDetector contact_detector_;
  StampedPose initial_pose_;
  Eigen::Quaterniond q_i_b_ = Eigen::Quaterniond::Identity();  // IMU -> body rotation
  BacklashModel backlash_;

  JointForcePairing pairing_;  // joint ticks wait for their foot-force sample
  std::optional<TimedQuaternion> latest_imu_;
  std::optional<TimedQuaternion> latest_mocap_;
  std::optional<Eigen::Quaterniond> imu_alignment_;  // R_w_b0 (R_imu0 R_i_b)^-1
  bool initialized_ = false;
  Eigen::VectorXd q_prev_;
  Rigid3d T_w_b_prev_;
  int64_t t_prev_ns_ = 0;
  std::optional<Eigen::Quaterniond> q_prev_cue_;  // orientation used for the last tick's cues

  std::vector<StampedPose> trajectory_;
  std::vector<ContactDecision> contacts_;
  EstimatorHealth health_;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_ODOMETRY_LEG_ODOMETRY_ESTIMATOR_H_
