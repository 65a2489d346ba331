#include "datasets/sim/trot_gait.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace freedog {
namespace {

// Smooth 0 -> 1 with zero velocity at both ends (cubic smoothstep).
double Smooth(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

Eigen::Vector2d Rotate(double yaw, const Eigen::Vector2d& v) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return Eigen::Vector2d(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

}  // namespace

bool TrotGaitOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "TrotGaitOptions: " + what;
    return false;
  };
  if (cycles < 0) return fail("cycles must be >= 0");
  if (!std::isfinite(cycle_duration_s) || cycle_duration_s < 0.2 || cycle_duration_s > 5.0)
    return fail("cycle_duration_s must be in [0.2, 5]");
  if (!std::isfinite(step_length_m) || std::abs(step_length_m) > 0.1)
    return fail("step_length_m must be in [-0.1, 0.1] (each foot sweeps it under the hip)");
  if (!std::isfinite(step_height_m) || step_height_m < 0.0 || step_height_m > 0.06)
    return fail("step_height_m must be in [0, 0.06]");
  if (!(swing_fraction > 0.1) || !(swing_fraction <= 1.0)) return fail("swing_fraction must be in (0.1, 1]");
  if (!std::isfinite(ramp_cycles) || ramp_cycles < 0.0 || 2.0 * ramp_cycles > std::max(cycles, 0))
    return fail("ramp_cycles must be in [0, cycles / 2]");
  if (!std::isfinite(max_turn_rate_rad_s) || max_turn_rate_rad_s < 0.0 || max_turn_rate_rad_s > 3.0)
    return fail("max_turn_rate_rad_s must be in [0, 3]");
  if (!std::isfinite(turn_rate_rad_s) || std::abs(turn_rate_rad_s) > max_turn_rate_rad_s)
    return fail("turn_rate_rad_s must be within +-max_turn_rate_rad_s");
  if (!std::isfinite(settle_s) || settle_s < 0.0) return fail("settle_s must be >= 0");
  if (!std::isfinite(foot_depth_m) || foot_depth_m < 0.08 || foot_depth_m > 0.17)
    return fail("foot_depth_m must be in [0.08, 0.17]");
  return true;
}

TrotGait::TrotGait(const RobotModel& robot, const TrotGaitOptions& options,
                   const Eigen::Vector3d& com_offset_b)
    : robot_(robot), options_(options), com_offset_b_(com_offset_b) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  if (robot_.num_legs() != 4) throw std::invalid_argument("TrotGait: needs a four-legged robot");
  radius_ = robot_.leg(0).foot_radius;
  body_height_ = options_.foot_depth_m + radius_;
  // Footholds relative to the centre of mass (the path below is the centre of mass's): the
  // nominal stance pattern, so that the centre of mass (behind the body origin: the camera
  // boom) and not the body origin sits at the centroid of the feet, on both diagonals.
  stance_b_ = robot_.NominalStanceFeet(options_.foot_depth_m);
  // Legs in FL, FR, HL, HR order (the convention everywhere): FL and HR form one diagonal.
  pair_ = {0, 1, 1, 0};
  turn_rate_ = options_.turn_rate_rad_s;
  path_.resize(static_cast<size_t>(std::ceil(duration_s() / path_dt_)) + 2);
  IntegratePath(0, turn_rate_);
  footholds_.assign(4, std::vector<Eigen::Vector2d>(options_.cycles + 1));
  for (int l = 0; l < 4; ++l) footholds_[l][0] = stance_b_[l].head<2>();
  PlanFootholds(-1.0);
}

double TrotGait::duration_s() const {
  return 2.0 * options_.settle_s + options_.cycles * options_.cycle_duration_s;
}

Eigen::Vector3d TrotGait::initial_body_position() const {
  return Eigen::Vector3d(-com_offset_b_.x(), -com_offset_b_.y(), body_height_);
}

double TrotGait::SwingDuration() const { return 0.5 * options_.cycle_duration_s * options_.swing_fraction; }

double TrotGait::SwingStart(int leg, int k) const {
  return options_.settle_s + (2 * k + pair_[leg]) * 0.5 * options_.cycle_duration_s;
}

double TrotGait::SpeedAt(double t_s) const {
  const double walk = options_.cycles * options_.cycle_duration_s;
  const double t = t_s - options_.settle_s;
  if (t <= 0.0 || t >= walk || options_.cycles == 0) return 0.0;
  const double full = options_.step_length_m / options_.cycle_duration_s;
  const double ramp = options_.ramp_cycles * options_.cycle_duration_s;
  if (ramp <= 0.0) return full;
  return full * Smooth(t / ramp) * Smooth((walk - t) / ramp);
}

void TrotGait::IntegratePath(size_t first, double rate) {
  const double full = options_.step_length_m / options_.cycle_duration_s;
  for (size_t i = first; i + 1 < path_.size(); ++i) {
    const double t_mid = (i + 0.5) * path_dt_;
    const double v = SpeedAt(t_mid);
    const double yaw_rate = full != 0.0 ? rate * std::abs(v / full) : 0.0;
    const PathSample& a = path_[i];
    PathSample& b = path_[i + 1];
    const double yaw_mid = a.yaw + 0.5 * yaw_rate * path_dt_;
    b.x = a.x + v * path_dt_ * std::cos(yaw_mid);
    b.y = a.y + v * path_dt_ * std::sin(yaw_mid);
    b.yaw = a.yaw + yaw_rate * path_dt_;
    b.s = a.s + std::abs(v) * path_dt_;
  }
}

TrotGait::PathSample TrotGait::PathAt(double t_s) const {
  const double u = std::clamp(t_s, 0.0, duration_s()) / path_dt_;
  const size_t i = std::min(static_cast<size_t>(std::floor(u)), path_.size() - 2);
  const double f = std::clamp(u - i, 0.0, 1.0);
  const PathSample& a = path_[i];
  const PathSample& b = path_[i + 1];
  PathSample p;
  p.x = a.x + f * (b.x - a.x);
  p.y = a.y + f * (b.y - a.y);
  p.yaw = a.yaw + f * (b.yaw - a.yaw);
  p.s = a.s + f * (b.s - a.s);
  return p;
}

void TrotGait::PlanFootholds(double t_s) {
  for (int l = 0; l < 4; ++l) {
    for (int k = 0; k < options_.cycles; ++k) {
      const double touchdown = SwingStart(l, k) + SwingDuration();
      if (touchdown <= t_s) continue;  // on the ground already: its foothold is fixed
      // The middle of the stance that follows this swing (the last one ends with the walk).
      const double next = k + 1 < options_.cycles ? SwingStart(l, k + 1) : duration_s();
      const PathSample mid = PathAt(0.5 * (touchdown + next));
      footholds_[l][k + 1] = Eigen::Vector2d(mid.x, mid.y) + Rotate(mid.yaw, stance_b_[l].head<2>());
    }
  }
}

void TrotGait::SetTurnRate(double t_s, double turn_rate_rad_s) {
  const double rate =
      std::clamp(turn_rate_rad_s, -options_.max_turn_rate_rad_s, options_.max_turn_rate_rad_s);
  t_s = std::max(t_s, last_steer_s_);
  last_steer_s_ = t_s;
  if (rate == turn_rate_) return;
  turn_rate_ = rate;
  const double u = std::clamp(t_s, 0.0, duration_s()) / path_dt_;
  IntegratePath(std::min(static_cast<size_t>(std::floor(u)), path_.size() - 1), rate);
  PlanFootholds(t_s);
}

double TrotGait::planned_distance_m() const { return path_.back().s; }

int TrotGait::StepsCompletedAt(double t_s) const {
  const double t = t_s - options_.settle_s;
  if (t < 0.0) return 0;
  return std::min(2 * options_.cycles, static_cast<int>(std::floor(t / (0.5 * options_.cycle_duration_s))));
}

MotionPlan TrotGait::PlanAt(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s());
  MotionPlan plan;
  const PathSample com = PathAt(t);
  const Eigen::Vector2d body = Eigen::Vector2d(com.x, com.y) - Rotate(com.yaw, com_offset_b_.head<2>());
  plan.p_w_b = Eigen::Vector3d(body.x(), body.y(), body_height_);
  plan.q_w_b = Eigen::Quaterniond(Eigen::AngleAxisd(com.yaw, Eigen::Vector3d::UnitZ()));
  const double half = 0.5 * options_.cycle_duration_s;
  const double swing = SwingDuration();
  plan.step = t < options_.settle_s
                  ? -1
                  : std::min(2 * options_.cycles - 1, static_cast<int>((t - options_.settle_s) / half));
  if (options_.cycles == 0) plan.step = -1;
  plan.p_w_f.resize(4);
  for (int l = 0; l < 4; ++l) {
    // Swings of this leg that have started by t.
    const double since = t - SwingStart(l, 0);
    int k =
        since < 0.0 ? -1 : std::min(options_.cycles - 1, static_cast<int>(std::floor(since / (2 * half))));
    Eigen::Vector3d foot;
    if (k >= 0 && t < SwingStart(l, k) + swing) {
      const double u = (t - SwingStart(l, k)) / swing;
      const Eigen::Vector2d xy = footholds_[l][k] + Smooth(u) * (footholds_[l][k + 1] - footholds_[l][k]);
      // sin^2 lift: the foot leaves and lands with zero vertical velocity.
      const double lift = std::sin(M_PI * u);
      foot = Eigen::Vector3d(xy.x(), xy.y(), radius_ + options_.step_height_m * lift * lift);
      if (plan.swing_leg < 0) plan.swing_leg = l;
    } else {
      const Eigen::Vector2d& xy = footholds_[l][k + 1];
      foot = Eigen::Vector3d(xy.x(), xy.y(), radius_);
    }
    plan.p_w_f[l] = foot;
  }
  return plan;
}

}  // namespace freedog
