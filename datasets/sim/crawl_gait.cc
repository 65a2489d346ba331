#include "datasets/sim/crawl_gait.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace freedog {
namespace {

double Cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Smooth 0 -> 1 with zero velocity at both ends (cubic smoothstep).
double Smooth(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

}  // namespace

double SupportMargin(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                     const Eigen::Vector2d& c) {
  // Orient the triangle counter-clockwise, then each edge's inward normal is to its left.
  const bool ccw = Cross2(b - a, c - a) > 0.0;
  const Eigen::Vector2d v[3] = {a, ccw ? b : c, ccw ? c : b};
  double margin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d e = v[(i + 1) % 3] - v[i];
    margin = std::min(margin, Cross2(e, p - v[i]) / e.norm());
  }
  return margin;
}

Eigen::Vector2d StableComTarget(const Eigen::Vector2d& preferred, const Eigen::Vector2d& a,
                                const Eigen::Vector2d& b, const Eigen::Vector2d& c, double margin) {
  const double la = (b - c).norm(), lb = (c - a).norm(), lc = (a - b).norm();
  const Eigen::Vector2d incentre = (la * a + lb * b + lc * c) / (la + lb + lc);
  if (SupportMargin(preferred, a, b, c) >= margin) return preferred;
  if (SupportMargin(incentre, a, b, c) <= margin) return incentre;
  // The margin is concave along the segment preferred -> incentre, so bisect for the first
  // point where it reaches the requirement.
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (SupportMargin(preferred + mid * (incentre - preferred), a, b, c) >= margin) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  return preferred + hi * (incentre - preferred);
}

bool CrawlGaitOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "CrawlGaitOptions: " + what;
    return false;
  };
  if (steps < 0) return fail("steps must be >= 0");
  if (!std::isfinite(step_length_m) || std::abs(step_length_m) > 0.15)
    return fail("step_length_m must be in [-0.15, 0.15] (the legs reach about 10 cm)");
  if (!std::isfinite(step_height_m) || step_height_m < 0.0 || step_height_m > 0.08)
    return fail("step_height_m must be in [0, 0.08]");
  if (!std::isfinite(step_duration_s) || step_duration_s < 0.1 || step_duration_s > 60.0)
    return fail("step_duration_s must be in [0.1, 60]");
  if (!(shift_fraction > 0.0) || !(swing_fraction > 0.0) || shift_fraction + swing_fraction > 1.0)
    return fail("shift_fraction and swing_fraction must be > 0 and sum to at most 1");
  if (!std::isfinite(stability_margin_m) || stability_margin_m < 0.0 || stability_margin_m > 0.05)
    return fail("stability_margin_m must be in [0, 0.05]");
  if (!std::isfinite(settle_s) || settle_s < 0.0) return fail("settle_s must be >= 0");
  if (!std::isfinite(foot_depth_m) || foot_depth_m < 0.08 || foot_depth_m > 0.17)
    return fail("foot_depth_m must be in [0.08, 0.17]");
  if (leg_order.empty()) return fail("leg_order must name at least one leg");
  for (const Footstep& f : footsteps) {
    if (!f.p_w.allFinite()) return fail("footstep targets must be finite");
  }
  return true;
}

CrawlGait::CrawlGait(const RobotModel& robot, const CrawlGaitOptions& options,
                     const Eigen::Vector3d& com_offset_b)
    : robot_(robot), options_(options), com_offset_b_(com_offset_b) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  std::vector<int> order;
  for (const std::string& name : options_.leg_order) {
    const int leg = robot_.leg_index(name);
    if (leg < 0) throw std::invalid_argument("CrawlGaitOptions: unknown leg '" + name + "' in leg_order");
    order.push_back(leg);
  }
  const bool given = !options_.footsteps.empty();
  if (given) {
    order.clear();
    for (const Footstep& f : options_.footsteps) {
      const int leg = robot_.leg_index(f.leg);
      if (leg < 0) throw std::invalid_argument("CrawlGaitOptions: unknown leg '" + f.leg + "' in footsteps");
      order.push_back(leg);
    }
    options_.steps = static_cast<int>(order.size());
  }
  if (robot_.num_legs() != 4) throw std::invalid_argument("CrawlGait: needs a four-legged robot");
  stance_b_ = robot_.NominalStanceFeet(options_.foot_depth_m);
  const double radius = robot_.leg(0).foot_radius;
  body_height_ = options_.foot_depth_m + radius;

  // Feet start at the nominal stance under a body at the origin (in x, y).
  std::vector<Eigen::Vector3d> feet;
  for (const Eigen::Vector3d& p : stance_b_) feet.emplace_back(p.x(), p.y(), radius);
  Eigen::Vector2d body = Eigen::Vector2d::Zero();
  const Eigen::Vector2d com_offset = com_offset_b_.head<2>();
  // Heading of the stance (hind-feet midpoint to front-feet midpoint), FL, FR, HL, HR order.
  auto heading = [](const std::vector<Eigen::Vector3d>& f) {
    const Eigen::Vector2d d = 0.5 * (f[0] + f[1] - f[2] - f[3]).head<2>();
    return std::atan2(d.y(), d.x());
  };
  const double heading0 = heading(feet);
  double yaw = 0.0;
  auto rotate = [](double a, const Eigen::Vector2d& v) {
    return Eigen::Vector2d(std::cos(a) * v.x() - std::sin(a) * v.y(),
                           std::sin(a) * v.x() + std::cos(a) * v.y());
  };
  for (int i = 0; i < options_.steps; ++i) {
    Step step;
    step.leg = order[i % order.size()];
    step.feet_before = feet;
    step.body_from = body;
    // The centre of mass would ideally sit at the centroid of all four feet (the body then
    // advances step_length / 4 per step); it moves only as far toward the support triangle
    // as the margin requires.
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const Eigen::Vector3d& f : feet) centroid += f.head<2>() / 4.0;
    std::vector<Eigen::Vector2d> support;
    for (int l = 0; l < 4; ++l) {
      if (l != step.leg) support.push_back(feet[l].head<2>());
    }
    const Eigen::Vector2d com =
        StableComTarget(centroid, support[0], support[1], support[2], options_.stability_margin_m);
    step.foot_from = feet[step.leg];
    step.yaw_from = yaw;
    if (given) {
      const Eigen::Vector2d& target = options_.footsteps[i].p_w;
      step.foot_to = Eigen::Vector3d(target.x(), target.y(), radius);
      std::vector<Eigen::Vector3d> after = feet;
      after[step.leg] = step.foot_to;
      // Unwrapped relative to the current yaw so that the body never turns the long way.
      const double d = std::remainder(heading(after) - heading0 - yaw, 2.0 * M_PI);
      yaw += d;
    } else {
      step.foot_to = feet[step.leg] + Eigen::Vector3d(options_.step_length_m, 0.0, 0.0);
    }
    step.yaw_to = yaw;
    step.body_to = com - (given ? rotate(yaw, com_offset) : com_offset);
    feet[step.leg] = step.foot_to;
    body = step.body_to;
    steps_.push_back(step);
  }
  final_feet_ = feet;
  final_body_ = body;
  // After the last step the body recentres over all four feet while the robot stands.
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector3d& f : feet) centroid += f.head<2>() / 4.0;
  final_yaw_ = yaw;
  centred_body_ =
      options_.steps > 0 ? Eigen::Vector2d(centroid - (given ? rotate(yaw, com_offset) : com_offset)) : body;
}

double CrawlGait::duration_s() const {
  return 2.0 * options_.settle_s + options_.steps * options_.step_duration_s;
}

Eigen::Vector3d CrawlGait::initial_body_position() const { return Eigen::Vector3d(0.0, 0.0, body_height_); }

int CrawlGait::StepsCompletedAt(double t_s) const {
  const double t = t_s - options_.settle_s;
  if (t < 0.0) return 0;
  return std::min(options_.steps, static_cast<int>(std::floor(t / options_.step_duration_s)));
}

MotionPlan CrawlGait::PlanAt(double t_s) const {
  MotionPlan plan;
  const double t = t_s - options_.settle_s;
  const int index = t < 0.0 ? -1 : static_cast<int>(std::floor(t / options_.step_duration_s));
  if (index < 0 || steps_.empty()) {
    plan.p_w_b = initial_body_position();
    for (const Eigen::Vector3d& p : stance_b_) plan.p_w_f.emplace_back(p.x(), p.y(), p.z() + body_height_);
    return plan;
  }
  if (index >= options_.steps) {
    const double u =
        options_.settle_s > 0.0 ? (t - options_.steps * options_.step_duration_s) / options_.settle_s : 1.0;
    const Eigen::Vector2d body = final_body_ + Smooth(u) * (centred_body_ - final_body_);
    plan.p_w_b = Eigen::Vector3d(body.x(), body.y(), body_height_);
    plan.q_w_b = Eigen::Quaterniond(Eigen::AngleAxisd(final_yaw_, Eigen::Vector3d::UnitZ()));
    plan.p_w_f = final_feet_;
    plan.step = options_.steps;
    return plan;
  }
  const Step& step = steps_[index];
  const double s = t / options_.step_duration_s - index;  // phase in [0, 1)
  plan.step = index;
  plan.p_w_f = step.feet_before;
  const double shift_end = options_.shift_fraction;
  const double swing_end = options_.shift_fraction + options_.swing_fraction;
  const Eigen::Vector2d body = step.body_from + Smooth(s / shift_end) * (step.body_to - step.body_from);
  plan.p_w_b = Eigen::Vector3d(body.x(), body.y(), body_height_);
  if (step.yaw_to != step.yaw_from) {
    const double yaw = step.yaw_from + Smooth(s / shift_end) * (step.yaw_to - step.yaw_from);
    plan.q_w_b = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  }
  if (s >= shift_end) {
    const double u = std::min(1.0, (s - shift_end) / options_.swing_fraction);
    Eigen::Vector3d foot = step.foot_from + Smooth(u) * (step.foot_to - step.foot_from);
    // sin^2 lift: the foot leaves and lands with zero vertical velocity.
    const double lift = std::sin(M_PI * u);
    foot.z() += options_.step_height_m * lift * lift;
    plan.p_w_f[step.leg] = foot;
    if (s < swing_end) plan.swing_leg = step.leg;
  }
  return plan;
}

Eigen::VectorXd CrawlGait::JointTargetsAt(double t_s, const Eigen::VectorXd& q_seed, int* ik_failures) const {
  return JointTargetsForPlan(robot_, PlanAt(t_s), q_seed, ik_failures);
}

}  // namespace freedog
