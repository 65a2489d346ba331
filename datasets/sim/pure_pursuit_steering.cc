#include "datasets/sim/pure_pursuit_steering.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace freedog {

bool PurePursuitOptions::IsValid(std::string* error) const {
  if (!(lookahead_m > 0.01 && lookahead_m < 10.0) || !std::isfinite(gain) || gain < 0.0) {
    if (error) *error = "PurePursuitOptions: lookahead must be in (0.01, 10) m and gain >= 0";
    return false;
  }
  return true;
}

double PurePursuitTurnRate(const std::vector<Eigen::Vector2d>& line_w, const Eigen::Vector3d& p_w_b,
                           const Eigen::Quaterniond& q_w_b, double speed_m_s,
                           const PurePursuitOptions& options) {
  return PurePursuitTurnRate(line_w, p_w_b, q_w_b, speed_m_s, options, nullptr);
}

double PurePursuitTurnRate(const std::vector<Eigen::Vector2d>& line_w, const Eigen::Vector3d& p_w_b,
                           const Eigen::Quaterniond& q_w_b, double speed_m_s,
                           const PurePursuitOptions& options, double* arc_length_m) {
  if (line_w.size() < 2) return 0.0;
  const double window_lo = arc_length_m ? *arc_length_m - 0.1 : -std::numeric_limits<double>::infinity();
  const double window_hi = arc_length_m ? *arc_length_m + 0.5 : std::numeric_limits<double>::infinity();
  const Eigen::Vector2d p = p_w_b.head<2>();
  // Nearest point of the polyline: segment index and arc length up to it.
  double best = std::numeric_limits<double>::infinity(), best_s = 0.0, s = 0.0;
  for (size_t i = 0; i + 1 < line_w.size(); ++i) {
    const Eigen::Vector2d a = line_w[i], d = line_w[i + 1] - line_w[i];
    const double len = d.norm();
    double u = len > 0.0 ? std::clamp((p - a).dot(d) / (len * len), 0.0, 1.0) : 0.0;
    if (s + len < window_lo || s > window_hi) {
      s += len;
      continue;
    }
    if (len > 0.0) u = std::clamp(u, (window_lo - s) / len, (window_hi - s) / len);
    u = std::clamp(u, 0.0, 1.0);
    const double dist = (a + u * d - p).norm();
    if (dist < best) {
      best = dist;
      best_s = s + u * len;
    }
    s += len;
  }
  if (arc_length_m) *arc_length_m = best_s;
  // The point lookahead further along; past the end, on the extension of the last segment
  // (so that a robot that walks on beyond the end keeps its heading instead of turning back).
  const double target_s = best_s + options.lookahead_m;
  const Eigen::Vector2d last_dir = (line_w.back() - line_w[line_w.size() - 2]).normalized();
  Eigen::Vector2d target = line_w.back() + std::max(0.0, target_s - s) * last_dir;
  s = 0.0;
  for (size_t i = 0; i + 1 < line_w.size(); ++i) {
    const double len = (line_w[i + 1] - line_w[i]).norm();
    if (s + len >= target_s && len > 0.0) {
      target = line_w[i] + (target_s - s) / len * (line_w[i + 1] - line_w[i]);
      break;
    }
    s += len;
  }
  const Eigen::Vector3d target_b =
      q_w_b.conjugate() * Eigen::Vector3d(target.x() - p.x(), target.y() - p.y(), 0.0);
  const double l2 = target_b.head<2>().squaredNorm();
  if (l2 < 1e-8) return 0.0;
  return options.gain * speed_m_s * 2.0 * target_b.y() / l2;
}

}  // namespace freedog
