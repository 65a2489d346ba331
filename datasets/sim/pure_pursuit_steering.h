#ifndef FREEDOG_DATASETS_SIM_PURE_PURSUIT_STEERING_H_
#define FREEDOG_DATASETS_SIM_PURE_PURSUIT_STEERING_H_

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace freedog {

// The steering scalar of the thesis' line following (§3.3): there a detector measured the
// line's offset from the image centre in a band across the image and fed it to the trot as
// a steering value. The simulator closes that loop on the true body pose (an ideal line
// detector), so that the steering interface is exercised with a sensible input: pure
// pursuit toward the point of the line `lookahead_m` ahead of the body's nearest point on
// it, curvature 2 y_b / L^2 (y_b: the point's lateral offset in B, L the distance to it),
// turn rate = curvature * speed. Beyond its end the line is continued straight.
struct PurePursuitOptions {
  // Look-ahead along the line [m] (the camera sees the ground from about 0.3 m ahead).
  double lookahead_m = 0.25;
  // Multiplies the pure-pursuit turn rate (1 = geometric pure pursuit).
  double gain = 1.0;

  bool IsValid(std::string* error) const;
};

// Turn rate [rad/s] that steers a body at (p_w_b, q_w_b) moving at speed_m_s onto the
// polyline `line_w` (x-y in W, at least 2 points). 0 for an empty or one-point line.
double PurePursuitTurnRate(const std::vector<Eigen::Vector2d>& line_w, const Eigen::Vector3d& p_w_b,
                           const Eigen::Quaterniond& q_w_b, double speed_m_s,
                           const PurePursuitOptions& options);
// The same along a polyline that retraces itself (a loop walked more than once), where the
// nearest point alone is ambiguous: it is searched only among arc lengths within
// [*arc_length_m - 0.1, *arc_length_m + 0.5] m of the one found by the call before (start
// at 0), and *arc_length_m is updated.
double PurePursuitTurnRate(const std::vector<Eigen::Vector2d>& line_w, const Eigen::Vector3d& p_w_b,
                           const Eigen::Quaterniond& q_w_b, double speed_m_s,
                           const PurePursuitOptions& options, double* arc_length_m);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_PURE_PURSUIT_STEERING_H_
