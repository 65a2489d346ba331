// The IMU front end of the fused estimator: what the IMU says between two nodes of the
// sliding-window smoother, and about the newest node until the next one.
//
//   * Samples are checked (a non-finite, a duplicate or an out-of-order sample is counted,
//     noted and ignored) and rotated from the IMU frame into B (T_b_i is at the body origin
//     on LittleDog: no lever arm).
//   * Accepted samples are preintegrated since the newest node (Forster et al. 2017; see
//     imu_preintegration.h): each held over the interval it averages, or the midpoint of two
//     point samples (imu_interval_mean), and the last one held up to the next node's stamp.
//   * An interval between samples longer than max_imu_gap_s, or no sample for that long
//     before a node, makes the node interval a gap: the smoother bridges it with its
//     random-walk factor instead of the preintegration.
//   * The newest node is propagated through the samples integrated since (the output
//     between solves, at the IMU rate).
//   * The unit's onboard orientation estimate (imu.csv qw..qz) gives a relative-attitude
//     factor between consecutive nodes (attitude_factor.h).
#ifndef FREEDOG_ESTIMATION_IMU_FRONT_END_H_
#define FREEDOG_ESTIMATION_IMU_FRONT_END_H_

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datasets/measurements.h"
#include "estimation/attitude_factor.h"
#include "estimation/estimator.h"
#include "estimation/imu_preintegration.h"
#include "estimation/sliding_window_smoother.h"
#include "kinematics/rigid_transform.h"

namespace freedog {

// The fused estimator fills these from FusedLegImuOptions, whose comments explain them.
struct ImuFrontEndOptions {
  bool use_imu = true;              // false: every sample is ignored, every interval a gap
  bool use_imu_orientation = true;  // relative-attitude factors from the onboard orientation
  AttitudeNoiseOptions attitude;
  bool imu_interval_mean = true;  // a sample is the mean over the interval before its stamp
  double max_imu_gap_s = 0.05;    // longest interval integrated [s]
};

class ImuFrontEnd {
 public:
  // Counts of what the samples showed.
  struct Health {
    size_t duplicates = 0;
    size_t out_of_order = 0;
    size_t non_finite = 0;
    size_t gaps = 0;
  };

  explicit ImuFrontEnd(const ImuFrontEndOptions& options = {}) : options_(options) {}

  // Forgets every sample. q_b_i rotates the IMU frame into B; attitude is the onboard
  // orientation's noise (from the calibration). Rejected samples and notes go to *health
  // (not owned; it must outlive this front end's use).
  void Reset(const Eigen::Quaterniond& q_b_i, const AttitudeNoiseOptions& attitude, EstimatorHealth* health);

  // One sample, in time order.
  void Add(const ImuSample& raw);

  // --- Around a node --------------------------------------------------------------------
  // Starts the interval after `node` (just added to the smoother): a new preintegration at
  // its bias estimate, from its stamp.
  void StartInterval(const NodeState& node, const ImuNoiseOptions& noise);
  // Completes the interval up to the next node's stamp t_ns: the last sample held up to it,
  // or, if none came for max_imu_gap_s, the interval marked as a gap.
  void ExtendTo(int64_t t_ns);
  // The interval has a gap (or the IMU is not used): the smoother bridges it.
  bool gap_in_interval() const { return gap_in_interval_; }
  // The preintegration since the newest node (valid unless gap_in_interval()).
  std::shared_ptr<const ImuPreintegration> preintegration() const { return preint_; }
  // `node` (the newest) propagated through the samples integrated since; `node` itself in
  // a gap or before any sample.
  NodeState Propagate(const NodeState& node) const;
  // The same, stamped at the newest sample integrated (at `node`'s stamp in a gap).
  NodeState PropagateToNewestSample(const NodeState& node) const;
  // The body's motion from node `a` (a window node, with its velocity and biases) to each of
  // `times` (ascending, none before a.t_ns), integrated from the samples of the last
  // kMotionHistoryS held as preintegrated (gravity from kinematics/gravity.h): T_a_t, the pose
  // at t in a's body frame. For what happens between nodes (a camera image's pose); nullopt
  // when the samples do not cover a time or a gap interrupts them.
  static constexpr double kMotionHistoryS = 2.0;
  std::optional<std::vector<Rigid3d>> MotionSince(const NodeState& a,
                                                  const std::vector<int64_t>& times) const;
  // The newest gyro sample (in B) while the IMU is live in this interval; nullopt in a gap.
  std::optional<Eigen::Vector3d> RecentGyro() const;

  // --- Onboard orientation --------------------------------------------------------------
  // The first node at t_ns: its orientation anchors the first relative-attitude factor.
  void AnchorOrientation(int64_t t_ns) { node_orientation_ = OrientationAt(t_ns); }
  // The node at t_ns has just been added after the one at previous_t_ns: the rotation the
  // onboard estimate saw between them joins their poses, if it saw both.
  void AddRelativeAttitude(int64_t t_ns, int64_t previous_t_ns, SlidingWindowSmoother* smoother);
  // The onboard orientation R_w_b at t_ns (the newest one, if no older than max_imu_gap_s).
  std::optional<Eigen::Quaterniond> OrientationAt(int64_t t_ns) const;

  const Health& health() const { return health_; }
  const ImuFrontEndOptions& options() const { return options_; }

 private:
  void Rejected(const std::string& note);

  ImuFrontEndOptions options_;
  Eigen::Quaterniond q_b_i_ = Eigen::Quaterniond::Identity();
  AttitudeNoiseOptions attitude_;
  EstimatorHealth* estimator_health_ = nullptr;
  Health health_;

  std::optional<ImuSample> last_imu_;          // last accepted sample (gyro, accel in B)
  std::deque<ImuSample> recent_;               // accepted samples (in B) of the last kMotionHistoryS
  std::shared_ptr<ImuPreintegration> preint_;  // since the newest node
  int64_t preint_end_ns_ = 0;                  // integrated up to here
  bool gap_in_interval_ = false;
  bool imu_silent_ = false;  // in a dropout already counted

  struct TimedOrientation {
    int64_t t_ns = 0;
    Eigen::Quaterniond q_w_b;
  };
  std::optional<TimedOrientation> latest_orientation_;  // onboard estimate, as R_w_b
  std::optional<Eigen::Quaterniond> node_orientation_;  // ... at the newest node
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_IMU_FRONT_END_H_
