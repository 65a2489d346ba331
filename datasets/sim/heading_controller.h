#ifndef FREEDOG_DATASETS_SIM_HEADING_CONTROLLER_H_
#define FREEDOG_DATASETS_SIM_HEADING_CONTROLLER_H_

#include <cstdint>
#include <deque>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "datasets/measurements.h"

namespace freedog {

// Heading and lateral-offset control of a straight walk, on the pose the host receives from
// motion capture (at the mocap rate, `latency_s` late), as the Learning Locomotion host
// programs steered the LittleDog. The commanded line is the x axis of W (the walk starts at
// the origin facing +x). A walk with stiff, non-creeping contacts turns by itself: the
// crawl's swing and body-shift moments turned the open-loop robot by -25 degrees over 40
// steps (docs/littledog.md, "MuJoCo contact facts"), so both gaits need this loop.
//
// The reference heading points back at the line, psi_ref = -atan(y / lookahead_m), and a PI
// law on psi_ref - psi gives the turn rate the gait executes (BodyMotion::SetTurnRate). The
// integral removes the steady offset a constant turning moment would leave; it stops
// integrating while the output is clamped (anti-windup).
struct HeadingControllerOptions {
  // Distance ahead at which the heading aims back at the line [m]: about three crawl steps.
  double lookahead_m = 0.25;
  // Proportional gain [1/s]: turn rate per radian of heading error. The crawl turns its
  // heading only at the next step and its body's yaw follows the feet over a gait cycle
  // (about 3 s of lag in all): at 0.5 / 0.05 the 40-step walk oscillated with growing
  // amplitude (+-12 degrees); 0.3 / 0.01 ends within 0.15 degrees and 1 mm of the line
  // (0.15 / 0.005: 0.4 degrees, 1 mm; 0.1 / 0.003: 0.7 degrees, 2 mm; walk_straight seeds 0-2).
  double yaw_gain = 0.3;
  // Integral gain [1/s^2].
  double integral_gain = 0.01;
  // Turn rate limit [rad/s].
  double max_turn_rate_rad_s = 0.2;
  // Latency of the mocap pose at the host [s].
  double latency_s = 0.01;

  bool IsValid(std::string* error) const;
};

class HeadingController {
 public:
  explicit HeadingController(const HeadingControllerOptions& options = {});

  // A mocap sample of the body as produced (its t_ns is the capture time). Samples of other
  // objects are ignored.
  void AddMocap(const MocapSample& sample);
  // Turn rate command at time t_ns from the newest pose older than the latency (0 while
  // there is none). Calls come in time order.
  double TurnRate(int64_t t_ns);

 private:
  HeadingControllerOptions options_;
  std::deque<MocapSample> pending_;
  bool has_pose_ = false;
  Eigen::Vector3d p_w_b_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_w_b_ = Eigen::Quaterniond::Identity();
  double integral_ = 0.0;
  int64_t last_t_ns_ = -1;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_HEADING_CONTROLLER_H_
