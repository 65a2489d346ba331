#ifndef FREEDOG_DATASETS_MEASUREMENTS_H_
#define FREEDOG_DATASETS_MEASUREMENTS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace freedog {

// One sample per sensor reading, time-stamped in int64 nanoseconds as on disk
// (docs/architecture.md, "Dataset format"). Vectors indexed by joint or foot follow
// Dataset::joint_names / Dataset::foot_names, which come from the CSV headers.

// joints.csv: t_ns, q_<joint>... [, dq_<joint>...] [, tau_<joint>...]
struct JointSample {
  int64_t t_ns = 0;
  Eigen::VectorXd q;    // joint angles [rad]
  Eigen::VectorXd dq;   // joint velocities [rad/s]; empty when the file has no dq_ columns
  Eigen::VectorXd tau;  // joint torques [N m]; empty when the file has no tau_ columns
};

// imu.csv: t_ns, wx, wy, wz, ax, ay, az [, qw, qx, qy, qz]
struct ImuSample {
  int64_t t_ns = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // angular rate in I [rad/s]
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // specific force in I [m/s^2]
  // The IMU's onboard orientation estimate q_w_i, when the unit provides one. Stored as
  // read (not renormalised) so the file round-trips exactly.
  std::optional<Eigen::Quaterniond> orientation;
};

// feet.csv: t_ns, f_<foot>...   (single-axis foot force [N])
struct FootForceSample {
  int64_t t_ns = 0;
  Eigen::VectorXd force;
};

// mocap.csv: t_ns, object, px, py, pz, qw, qx, qy, qz
// `object` is "body" for the robot (the pose T_w_b) and the rig's name for other tracked
// objects (calibration boards, marker rigs).
struct MocapSample {
  int64_t t_ns = 0;
  std::string object;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

// The mocap object name of the robot's body.
inline constexpr const char* kMocapBodyObject = "body";

// cam0/frames.csv: t_ns, file [, t_arrival_ns]
// Without t_arrival_ns the rows are in stamp order (t_ns strictly increases). With it (every
// row or none) the rows are in arrival order: t_arrival_ns strictly increases and t_ns may
// repeat or go backwards, because a camera driver may hand over an old frame again with its
// old stamp (§5.2.3); such a row names the earlier row's file (or a copy of it).
struct CameraFrame {
  int64_t t_ns = 0;  // camera stamp; the true exposure time is t_ns + td (calibration.yaml)
  std::string file;  // PNG file name relative to cam0/, e.g. "000012.png"
  // When the host received the frame [ns], on the clock of the other streams.
  std::optional<int64_t> t_arrival_ns;
};

// One measurement of any sensor, pointing at a sample owned elsewhere (a Dataset, or an
// online process's receive buffer) that must outlive it: what an Estimator's Add takes. The
// alternative's index is the sensor's tie-break rank at equal stamps (replay.h).
using Measurement = std::variant<const ImuSample*, const JointSample*, const FootForceSample*,
                                 const MocapSample*, const CameraFrame*>;

// Time stamp of a measurement [ns] (the camera's stamp for frames, not corrected by td).
int64_t MeasurementTime(const Measurement& measurement);

// The time at which a measurement is delivered [ns]: its stamp, except for camera frames
// that carry an arrival time (CameraFrame::t_arrival_ns), which arrive when the host
// received them.
int64_t ReplayTime(const Measurement& measurement);

// --- Simulator truth (truth/, all optional) -------------------------------------------

// truth/body.csv: t_ns, px, py, pz, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz
struct BodyStateSample {
  int64_t t_ns = 0;
  Eigen::Vector3d p_w_b = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_w_b = Eigen::Vector3d::Zero();  // body velocity in W [m/s]
  Eigen::Vector3d w_b = Eigen::Vector3d::Zero();    // body angular velocity in B [rad/s]
};

// truth/contacts.csv: t_ns, c_<foot>... (0 or 1), slip_<foot>... [m], roll_<foot>... [m]
// (the roll_ columns are optional: datasets written before they existed lack them).
struct ContactSample {
  int64_t t_ns = 0;
  std::vector<bool> contact;  // per foot: in contact with the ground
  // Per foot, cumulative since the start [m]: the distance the foot's material contact point
  // slid over the ground, and the distance the contact point rolled (datasets/sim/
  // contact_truth.h defines both). roll_m is empty when the dataset does not carry it.
  Eigen::VectorXd slip_m;
  Eigen::VectorXd roll_m;
};

// truth/stances.csv: foot, t_start_ns, t_end_ns, slide_m, roll_m, centre_motion_m, slip.
// One row per stance phase of a foot (touchdown to lift-off), in order of lift-off.
struct StanceSample {
  std::string foot;
  int64_t t_start_ns = 0;
  int64_t t_end_ns = 0;
  double slide_m = 0.0;          // farthest the loaded material contact point slid from where it stood
  double roll_m = 0.0;           // rolled distance of the contact point
  double centre_motion_m = 0.0;  // horizontal displacement of the foot centre, start to end
  bool slip = false;             // a slip event: slide_m above the truth's threshold (2 mm)
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_MEASUREMENTS_H_
