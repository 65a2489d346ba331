#include "datasets/sim/crawl_gait.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>

#include "kinematics/leg_ik.h"

namespace freedog {
namespace {

double Cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// How far a foothold may move from its nominal place to find flat ground on rough terrain [m]:
// a quarter of the step, so the gait's support triangles keep their shape.
constexpr double kFootholdSearchRadius = 0.02;

// On rough ground a foot in a trough while the body shifts away from it can lie beyond the
// leg's reach (0.177 m from the hip pitch): the front left foot of walk_rough seed 0 at
// steps 19 and 39 (23 IK failures, the leg then keeps its last angles). The body goes lower
// for such a step, in steps of 2 mm, until every foot before and after the step is reachable
// with this much to spare below it [m]; by at most 3 cm.
constexpr double kReachMargin = 0.005;
constexpr double kBodyLoweringStep = 0.002;
constexpr double kMaxBodyLowering = 0.03;

Eigen::Vector2d Rotate2(double a, const Eigen::Vector2d& v) {
  return Eigen::Vector2d(std::cos(a) * v.x() - std::sin(a) * v.y(),
                         std::sin(a) * v.x() + std::cos(a) * v.y());
}

// Heading of a stance (hind-feet midpoint to front-feet midpoint), feet in FL, FR, HL, HR order.
double StanceHeading(const std::vector<Eigen::Vector3d>& f) {
  const Eigen::Vector2d d = 0.5 * (f[0] + f[1] - f[2] - f[3]).head<2>();
  return std::atan2(d.y(), d.x());
}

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
  if (!(swing_lift_fraction >= 0.0 && swing_lift_fraction < 0.5))
    return fail("swing_lift_fraction must be in [0, 0.5)");
  if (!std::isfinite(foot_depth_m) || foot_depth_m < 0.08 || foot_depth_m > 0.17)
    return fail("foot_depth_m must be in [0.08, 0.17]");
  if (leg_order.empty()) return fail("leg_order must name at least one leg");
  for (const Footstep& f : footsteps) {
    if (!f.p_w.allFinite()) return fail("footstep targets must be finite");
  }
  return true;
}

CrawlGait::CrawlGait(const RobotModel& robot, const CrawlGaitOptions& options,
                     const Eigen::Vector3d& com_offset_b, const Terrain* terrain)
    : robot_(robot), options_(options), com_offset_b_(com_offset_b), terrain_(terrain) {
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
  for (int i = 0; i < options_.steps; ++i) {
    order_.push_back(order[i % order.size()]);
    order_slot_.push_back(given ? 0 : i % static_cast<int>(order.size()));
  }
  stance_b_ = robot_.NominalStanceFeet(options_.foot_depth_m);
  q_nominal_ = robot_.NominalStanceJoints(options_.foot_depth_m);
  body_height_ = options_.foot_depth_m + robot_.leg(0).foot_radius;
  heading0_ = StanceHeading(InitialFeet());
  PlanSteps(0, 0.0);
}

Eigen::Vector3d CrawlGait::FootOnGround(const Eigen::Vector2d& p) const {
  const double r = robot_.leg(0).foot_radius;
  return Eigen::Vector3d(p.x(), p.y(), terrain_ ? terrain_->SphereCentreHeight(p, r) : r);
}

std::vector<Eigen::Vector3d> CrawlGait::InitialFeet() const {
  std::vector<Eigen::Vector3d> feet;
  for (const Eigen::Vector3d& p : stance_b_) feet.push_back(FootOnGround(p.head<2>()));
  return feet;
}

double CrawlGait::BodyHeightOver(const std::vector<Eigen::Vector3d>& feet) const {
  // The legs keep their nominal length on average: the body rides the feet's mean height.
  double mean = 0.0;
  for (const Eigen::Vector3d& f : feet) mean += (f.z() - robot_.leg(0).foot_radius) / feet.size();
  return body_height_ + mean;
}

double CrawlGait::ReachableBodyHeight(double z, const Eigen::Vector2d& body, double yaw,
                                      const std::vector<Eigen::Vector3d>& before,
                                      const std::vector<Eigen::Vector3d>& after) const {
  if (!terrain_ || !terrain_->rough()) return z;
  const Eigen::Quaterniond q_b_w(Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()));
  for (double lowered = 0.0; lowered <= kMaxBodyLowering; lowered += kBodyLoweringStep) {
    const Eigen::Vector3d p_w_b(body.x(), body.y(), z - lowered);
    bool reachable = true;
    for (int l = 0; l < robot_.num_legs() && reachable; ++l) {
      const LegModel& leg = robot_.leg(l);
      const Eigen::Vector3d seed = q_nominal_.segment<3>(leg.first_joint_index);
      for (const Eigen::Vector3d* f : {&before[l], &after[l]}) {
        const Eigen::Vector3d p_b_f = q_b_w * (*f - p_w_b) - Eigen::Vector3d(0.0, 0.0, kReachMargin);
        reachable = reachable && SolveLegIk(leg, p_b_f, seed).status == LegIkStatus::kOk;
      }
    }
    if (reachable) return z - lowered;
  }
  return z;
}

void CrawlGait::PlanSteps(int first, double turn_rate_rad_s) {
  const bool given = !options_.footsteps.empty();
  const double legs_in_order = static_cast<double>(options_.leg_order.size());
  const double turn =
      std::clamp(turn_rate_rad_s, -kCrawlMaxTurnRate, kCrawlMaxTurnRate) * options_.step_duration_s;
  // The state after step first - 1 (or the initial stance at the origin).
  std::vector<Eigen::Vector3d> feet;
  Eigen::Vector2d body = Eigen::Vector2d::Zero();
  double yaw = 0.0;
  Eigen::Vector2d frame_origin = Eigen::Vector2d::Zero();
  double frame_heading = 0.0;
  std::vector<Eigen::Vector3d> nominal;
  if (first == 0) {
    feet = InitialFeet();
    nominal = feet;
  } else {
    const Step& last = steps_[first - 1];
    feet = last.feet_before;
    feet[last.leg] = last.foot_to;
    nominal = last.nominal_after;
    body = last.body_to;
    yaw = last.yaw_to;
    frame_origin = last.frame_origin;
    frame_heading = last.frame_heading;
  }
  // The body's height where the plan had it at the start of step `first`, kept when the step
  // starts from measured feet (which would otherwise move the planned body at once).
  double body_z = first == 0 ? BodyHeightOver(feet) : steps_[first - 1].body_z_to;
  const bool measured = first == measured_step_ && first < options_.steps;
  std::vector<Eigen::Vector3d> feet_planned;
  if (measured) {
    feet_planned = feet;
    feet = measured_feet_;
  }
  steps_.resize(first);
  const Eigen::Vector2d com_offset = com_offset_b_.head<2>();
  for (int i = first; i < options_.steps; ++i) {
    Step step;
    step.leg = order_[i];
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
      step.foot_to = FootOnGround(options_.footsteps[i].p_w);
    } else {
      // The gait frame advances by a step length per cycle along its heading; the foot of
      // the k-th leg of the order lands (N - 1 - k) / N steps ahead of it, which puts every
      // foot one step ahead of its last foothold when the heading does not turn.
      frame_heading += i == first ? turn : 0.0;
      frame_origin +=
          options_.step_length_m / legs_in_order * Rotate2(frame_heading, Eigen::Vector2d::UnitX());
      const double ahead = options_.step_length_m * (legs_in_order - 1.0 - order_slot_[i]) / legs_in_order;
      Eigen::Vector2d target =
          frame_origin + Rotate2(frame_heading, stance_b_[step.leg].head<2>() + Eigen::Vector2d(ahead, 0.0));
      nominal[step.leg] = FootOnGround(target);
      if (terrain_) target = terrain_->FlattestNear(target, kFootholdSearchRadius);
      step.foot_to = FootOnGround(target);
    }
    if (given) nominal[step.leg] = step.foot_to;
    std::vector<Eigen::Vector3d> after = feet;
    after[step.leg] = step.foot_to;
    if (given) {
      // The body's yaw follows the heading of the feet, unwrapped relative to the current yaw
      // so that the body never turns the long way.
      yaw += std::remainder(StanceHeading(nominal) - heading0_ - yaw, 2.0 * M_PI);
    } else {
      // Straight steps: the body turns with the gait frame, at the step that turns it. The
      // footholds moved to flat ground (up to 2 cm, across the walk too) do not turn it: had
      // the yaw followed them it would swing by up to 11 degrees from step to step (walk_rough
      // seed 0, steps 2-5), which the heading controller then fights.
      yaw = frame_heading;
    }
    step.nominal_after = nominal;
    step.yaw_to = yaw;
    step.body_to = com - Rotate2(yaw, com_offset);
    step.body_z_from = body_z;
    if (i == first && measured) step.feet_planned = feet_planned;
    step.body_z_to = ReachableBodyHeight(BodyHeightOver(after), step.body_to, yaw, feet, after);
    body_z = step.body_z_to;
    step.frame_origin = frame_origin;
    step.frame_heading = frame_heading;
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
  final_body_z_ = body_z;
  centred_body_ = options_.steps > 0 ? Eigen::Vector2d(centroid - Rotate2(yaw, com_offset)) : body;
}

int CrawlGait::StepIndexAt(double t_s) const {
  const double t = t_s - options_.settle_s;
  return t < 0.0 ? -1 : static_cast<int>(std::floor(t / options_.step_duration_s));
}

void CrawlGait::SetTurnRate(double t_s, double turn_rate_rad_s) {
  if (!options_.footsteps.empty()) return;
  const int index = StepIndexAt(t_s);
  if (index < 0 || index >= options_.steps || index <= latched_step_) return;
  latched_step_ = index;
  latched_turn_ = turn_rate_rad_s;
  PlanSteps(index, turn_rate_rad_s);
}

void CrawlGait::SetMeasuredFeet(double t_s, const std::vector<Eigen::Vector3d>& feet_w) {
  if (!options_.measured_feet || feet_w.size() != stance_b_.size()) return;
  const int index = StepIndexAt(t_s);
  if (index < 0 || index >= options_.steps || index <= measured_step_) return;
  measured_step_ = index;
  measured_feet_.clear();
  // All four feet are down at a step's start. The host's terrain map gives each foot's ground
  // height at its measured x-y: a foot that ended its swing a few mm above the ground is then
  // commanded onto it, and the mocap's height noise stays out of the plan.
  for (const Eigen::Vector3d& f : feet_w) measured_feet_.push_back(FootOnGround(f.head<2>()));
  const bool given = !options_.footsteps.empty();
  PlanSteps(index, !given && latched_step_ == index ? latched_turn_ : 0.0);
}

double CrawlGait::duration_s() const {
  return 2.0 * options_.settle_s + options_.steps * options_.step_duration_s;
}

Eigen::Vector3d CrawlGait::initial_body_position() const {
  return Eigen::Vector3d(0.0, 0.0, BodyHeightOver(InitialFeet()));
}

int CrawlGait::StepsCompletedAt(double t_s) const {
  const double t = t_s - options_.settle_s;
  if (t < 0.0) return 0;
  return std::min(options_.steps, static_cast<int>(std::floor(t / options_.step_duration_s)));
}

MotionPlan CrawlGait::PlanAt(double t_s) const {
  MotionPlan plan;
  const double t = t_s - options_.settle_s;
  const int index = StepIndexAt(t_s);
  if (index < 0 || steps_.empty()) {
    plan.p_w_b = initial_body_position();
    plan.p_w_f = InitialFeet();
    return plan;
  }
  if (index >= options_.steps) {
    const double u =
        options_.settle_s > 0.0 ? (t - options_.steps * options_.step_duration_s) / options_.settle_s : 1.0;
    const Eigen::Vector2d body = final_body_ + Smooth(u) * (centred_body_ - final_body_);
    plan.p_w_b = Eigen::Vector3d(body.x(), body.y(), final_body_z_);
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
  const double shift = Smooth(s / shift_end);
  if (!step.feet_planned.empty()) {
    for (size_t l = 0; l < plan.p_w_f.size(); ++l)
      plan.p_w_f[l] = step.feet_planned[l] + shift * (step.feet_before[l] - step.feet_planned[l]);
  }
  const Eigen::Vector2d body = step.body_from + shift * (step.body_to - step.body_from);
  plan.p_w_b =
      Eigen::Vector3d(body.x(), body.y(), step.body_z_from + shift * (step.body_z_to - step.body_z_from));
  if (step.yaw_to != step.yaw_from) {
    const double yaw = step.yaw_from + shift * (step.yaw_to - step.yaw_from);
    plan.q_w_b = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  }
  if (s >= shift_end) {
    const double u = std::min(1.0, (s - shift_end) / options_.swing_fraction);
    const double lift_part = options_.swing_lift_fraction;
    const double forward = Smooth((u - lift_part) / (1.0 - 2.0 * lift_part));
    Eigen::Vector3d foot = step.foot_from + forward * (step.foot_to - step.foot_from);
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
