#include "tests/estimation/odometry/synthetic_crawl.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "kinematics/foot_contact.h"
#include "kinematics/leg_ik.h"
#include "kinematics/leg_kinematics.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace testing_util {
namespace {

constexpr int kFL = 0, kFR = 1, kHL = 2, kHR = 3;

double SmoothStep(double u) {
  u = std::min(1.0, std::max(0.0, u));
  return u * u * (3.0 - 2.0 * u);
}

class Generator {
 public:
  Generator(const RobotModel& robot, const SyntheticCrawlOptions& o) : robot_(robot), o_(o) {
    const bool crawl = o_.gait == SyntheticCrawlOptions::Gait::kCrawl;
    body_speed_ = o_.step_length_m / (crawl ? 4.0 : 2.0) / o_.step_duration_s;
    nominal_ = robot_.NominalStanceFeet(o_.foot_depth_m);
    radius_ = robot_.leg(0).foot_radius;
    body_height_ = o_.foot_depth_m + radius_;
  }

  // Leg swinging during step s (crawl) and whether leg i swings in step s (both gaits).
  int CrawlLeg(int s) const {
    static const int order[4] = {kHR, kFR, kHL, kFL};
    return order[((s % 4) + 4) % 4];
  }
  bool SwingsInStep(int leg, int s) const {
    if (o_.gait == SyntheticCrawlOptions::Gait::kCrawl) return CrawlLeg(s) == leg;
    const bool pair_a = leg == kFL || leg == kHR;
    return (s % 2 == 0) == pair_a;
  }
  // Swing phase of leg i at time t in [0, 1), or -1 in stance.
  double SwingPhase(int leg, double t) const {
    const int s = static_cast<int>(std::floor(t / o_.step_duration_s));
    if (s < 0 || s >= o_.num_steps || !SwingsInStep(leg, s)) return -1.0;
    const double u = t / o_.step_duration_s - s;
    const double start = o_.gait == SyntheticCrawlOptions::Gait::kCrawl ? o_.shift_fraction : 0.0;
    if (u < start) return -1.0;
    return (u - start) / (1.0 - start);
  }

  double LateralTarget(int s) const {
    if (o_.gait != SyntheticCrawlOptions::Gait::kCrawl || s < 0) return 0.0;
    const int leg = CrawlLeg(s);
    return (leg == kFL || leg == kHL) ? -o_.body_shift_m : o_.body_shift_m;
  }

  Rigid3d BodyPose(double t) const {
    Eigen::Vector3d p(body_speed_ * std::min(t, o_.num_steps * o_.step_duration_s), 0.0, body_height_);
    if (o_.gait == SyntheticCrawlOptions::Gait::kCrawl) {
      const int s = std::min(o_.num_steps - 1, static_cast<int>(std::floor(t / o_.step_duration_s)));
      const double u = (t / o_.step_duration_s - s) / o_.shift_fraction;
      p.y() = LateralTarget(s - 1) + SmoothStep(u) * (LateralTarget(s) - LateralTarget(s - 1));
    }
    const double w = 2.0 * M_PI / o_.wiggle_period_s;
    const double roll = o_.roll_amplitude_rad * std::sin(w * t);
    const double pitch = o_.pitch_amplitude_rad * std::sin(1.3 * w * t + 1.0);
    const double yaw = o_.yaw_amplitude_rad * std::sin(0.7 * w * t + 2.0);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    return Rigid3d(Eigen::Quaterniond(R), p);
  }

  Eigen::Vector3d Ik(int leg, const Rigid3d& T_w_b, const Eigen::Vector3d& p_w_f) {
    const LegIkResult ik = SolveLegIk(robot_.leg(leg), T_w_b.Inverse() * p_w_f, q_[leg]);
    if (ik.status != LegIkStatus::kOk) {
      throw std::runtime_error("synthetic crawl: IK failed for leg " + std::to_string(leg) + ": " +
                               ik.message);
    }
    q_[leg] = ik.q;
    return ik.q;
  }

  // Newton steps from the leg's last solution: inside the rolling fixed point the target
  // moves by < 0.1 mm, where Newton converges quadratically and is several times cheaper than
  // the full SolveLegIk (which still produces every tick's joint angles).
  Eigen::Vector3d NewtonIk(int leg, const Rigid3d& T_w_b, const Eigen::Vector3d& p_w_f) {
    const Eigen::Vector3d p_b = T_w_b.Inverse() * p_w_f;
    Eigen::Vector3d q = q_[leg];
    for (int it = 0; it < 5; ++it) {
      const Eigen::Vector3d error = p_b - FootPosition<double>(robot_.leg(leg), q);
      if (error.norm() < 1e-14) {
        q_[leg] = q;
        return q;
      }
      q += FootJacobian<double>(robot_.leg(leg), q).lu().solve(error);
    }
    return Ik(leg, T_w_b, p_w_f);  // not converged: the checked solver decides
  }

  Eigen::Matrix3d FootRotation(int leg, const Rigid3d& T_w_b, const Eigen::Vector3d& q_leg) const {
    return T_w_b.Rotation() * FootPose<double>(robot_.leg(leg), q_leg).Rotation();
  }

  // Rolling without slip over one sub-step ending at body pose T1: the new centre solves
  // p1 = p0 + Log(R_w_f(p1) R_w_f0^T) x (r n), found by fixed-point iteration (contraction
  // ~ r / leg length ~ 0.07 per iteration).
  // Also returns the foot orientation at the solution in *R_w_f1 (from the last iterate,
  // within the 1e-13 m tolerance).
  Eigen::Vector3d RollFoot(int leg, const Rigid3d& T1, const Eigen::Vector3d& p0,
                           const Eigen::Matrix3d& R_w_f0, Eigen::Matrix3d* R_w_f1) {
    const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
    // Warm start from the previous sub-step's displacement (the roll rate changes slowly).
    Eigen::Vector3d p1 = p0 + last_roll_[leg];
    for (int it = 0; it < 30; ++it) {
      *R_w_f1 = FootRotation(leg, T1, NewtonIk(leg, T1, p1));
      const Eigen::Vector3d dphi = LogSO3<double>(Eigen::Matrix3d(*R_w_f1 * R_w_f0.transpose()));
      const Eigen::Vector3d next = p0 + RollingCentreDisplacement<double>(dphi, n, radius_);
      const double change = (next - p1).norm();
      p1 = next;
      if (change < 1e-13) break;
    }
    last_roll_[leg] = p1 - p0;
    return p1;
  }

  SyntheticTrial Run() {
    const bool crawl = o_.gait == SyntheticCrawlOptions::Gait::kCrawl;
    const Rigid3d T0 = BodyPose(0.0);
    std::array<Eigen::Vector3d, 4> p;     // foot centres
    std::array<Eigen::Vector3d, 4> lift;  // centre at lift-off of the current swing
    std::array<Eigen::Matrix3d, 4> R_w_f;
    const Eigen::VectorXd q0 = robot_.NominalStanceJoints(o_.foot_depth_m);
    for (int i = 0; i < 4; ++i) {
      double offset;
      if (crawl) {
        static const int position_in_order[4] = {3, 1, 2, 0};  // FL, FR, HL, HR
        offset = (position_in_order[i] - 1.5) * o_.step_length_m / 4.0;
      } else {
        offset = (i == kFL || i == kHR ? -0.25 : 0.25) * o_.step_length_m;
      }
      p[i] = Eigen::Vector3d(T0.t.x() + nominal_[i].x() + offset, T0.t.y() + nominal_[i].y(), radius_);
      lift[i] = p[i];
      q_[i] = q0.segment<3>(robot_.leg(i).first_joint_index);
      R_w_f[i] = FootRotation(i, T0, Ik(i, T0, p[i]));
    }
    const double duration = o_.num_steps * o_.step_duration_s;
    const int64_t dt_ns = static_cast<int64_t>(std::llround(1e9 / o_.rate_hz));
    const int num_ticks = static_cast<int>(std::floor(duration * o_.rate_hz + 1e-9)) + 1;
    SyntheticTrial trial;
    trial.ticks.reserve(num_ticks);
    Eigen::Vector3d previous_body = T0.t;
    for (int k = 0; k < num_ticks; ++k) {
      const double t_tick = k / o_.rate_hz;
      FootFlags slipping{};
      if (k > 0) {
        for (int sub = 1; sub <= o_.substeps; ++sub) {
          // Written so that the last sub-step ends exactly at t_tick (same stance flags).
          const double t0 = ((k - 1) + static_cast<double>(sub - 1) / o_.substeps) / o_.rate_hz;
          const double t1 = ((k - 1) + static_cast<double>(sub) / o_.substeps) / o_.rate_hz;
          const Rigid3d T1 = BodyPose(t1);
          for (int i = 0; i < 4; ++i) {
            const bool stance_at_t0 = SwingPhase(i, t0) < 0.0;
            const double phase = SwingPhase(i, t1);
            if (!stance_at_t0 && phase < 0.0) {  // touchdown this sub-step: land on the target
              p[i] = lift[i] + Eigen::Vector3d(o_.step_length_m, 0.0, 0.0);
            } else if (!stance_at_t0) {  // swing
              p[i] = lift[i] + Eigen::Vector3d(SmoothStep(phase) * o_.step_length_m, 0.0,
                                               o_.lift_height_m * std::sin(M_PI * phase));
            } else {
              // In contact over the sub-step (a foot lifting off at t1 rolls until then).
              bool have_rotation = false;
              Eigen::Matrix3d R_rolled;
              if (o_.feet == SyntheticCrawlOptions::Feet::kRolling) {
                p[i] = RollFoot(i, T1, p[i], R_w_f[i], &R_rolled);
                have_rotation = true;
              }
              if (i == o_.slip_leg && t1 > o_.slip_start_s && t0 < o_.slip_start_s + o_.slip_duration_s) {
                const double overlap =
                    std::min(t1, o_.slip_start_s + o_.slip_duration_s) - std::max(t0, o_.slip_start_s);
                p[i].x() += o_.slip_distance_m * overlap / o_.slip_duration_s;
                slipping[i] = true;
                have_rotation = false;
              }
              if (phase >= 0.0) {  // lift-off within the sub-step
                lift[i] = p[i];
                p[i] = lift[i] + Eigen::Vector3d(SmoothStep(phase) * o_.step_length_m, 0.0,
                                                 o_.lift_height_m * std::sin(M_PI * phase));
                have_rotation = false;
              }
              if (have_rotation) {
                R_w_f[i] = R_rolled;
                continue;
              }
            }
            R_w_f[i] = FootRotation(i, T1, NewtonIk(i, T1, p[i]));
          }
        }
      }
      SyntheticTick tick;
      tick.t_ns = k * dt_ns;
      tick.T_w_b = BodyPose(t_tick);
      tick.q = Eigen::VectorXd(robot_.num_joints());
      for (int i = 0; i < 4; ++i) {
        tick.q.segment<3>(robot_.leg(i).first_joint_index) = Ik(i, tick.T_w_b, p[i]);
        tick.stance[i] = SwingPhase(i, t_tick) < 0.0;
        tick.p_w_f[i] = p[i];
      }
      tick.slipping = slipping;
      trial.distance_m += (tick.T_w_b.t - previous_body).norm();
      previous_body = tick.T_w_b.t;
      trial.ticks.push_back(tick);
    }
    trial.net_distance_m = (trial.ticks.back().T_w_b.t - trial.ticks.front().T_w_b.t).norm();
    return trial;
  }

 private:
  const RobotModel& robot_;
  SyntheticCrawlOptions o_;
  std::vector<Eigen::Vector3d> nominal_;
  std::array<Eigen::Vector3d, 4> q_;
  std::array<Eigen::Vector3d, 4> last_roll_ = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                               Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double radius_ = 0.0;
  double body_height_ = 0.0;
  double body_speed_ = 0.0;
};

}  // namespace

SyntheticTrial MakeSyntheticCrawl(const RobotModel& robot, const SyntheticCrawlOptions& options) {
  if (robot.num_legs() != 4 || options.num_steps < 1 || options.rate_hz <= 0.0 || options.substeps < 1 ||
      !(options.shift_fraction >= 0.0 && options.shift_fraction < 1.0)) {
    throw std::runtime_error("synthetic crawl: invalid options");
  }
  return Generator(robot, options).Run();
}

}  // namespace testing_util
}  // namespace freedog
