// Running an odometry model over a synthetic trial and scoring it against the truth.
#ifndef FREEDOG_TESTS_ESTIMATION_ODOMETRY_ODOMETRY_TEST_UTIL_H_
#define FREEDOG_TESTS_ESTIMATION_ODOMETRY_ODOMETRY_TEST_UTIL_H_

#include <algorithm>
#include <random>

#include "estimation/odometry/leg_odometry.h"
#include "tests/estimation/odometry/synthetic_crawl.h"

namespace freedog {
namespace testing_util {

struct OdometryScore {
  double final_error_m = 0.0;  // |p_w_b - truth| at the last tick
  double max_error_m = 0.0;    // max over ticks
  double final_rotation_error_rad = 0.0;
  double max_foot_error_m = 0.0;  // stance-foot centres vs truth, max over ticks
  int not_ok_ticks = 0;
  LegOdometryStatus last_status = LegOdometryStatus::kOk;
};

inline LegOdometryInput InputFor(const SyntheticTick& tick, bool with_orientation) {
  LegOdometryInput in;
  in.t_ns = tick.t_ns;
  in.q = tick.q;
  in.stance = tick.stance;
  in.q_w_b = tick.T_w_b.q;
  in.has_orientation = with_orientation;
  return in;
}

// Initialises at the first tick's true pose and feeds every further tick.
inline OdometryScore RunOdometry(LegOdometry* model, const SyntheticTrial& trial, bool with_orientation) {
  OdometryScore score;
  const SyntheticTick& first = trial.ticks.front();
  score.last_status = model->Initialize(first.t_ns, first.T_w_b, first.q, first.stance);
  if (score.last_status != LegOdometryStatus::kOk) {
    score.not_ok_ticks = static_cast<int>(trial.ticks.size());
    return score;
  }
  for (size_t k = 1; k < trial.ticks.size(); ++k) {
    const SyntheticTick& tick = trial.ticks[k];
    const LegOdometryStatus status = model->Update(InputFor(tick, with_orientation));
    if (status != LegOdometryStatus::kOk) ++score.not_ok_ticks;
    score.last_status = status;
    const LegOdometryState& s = model->state();
    const double e = (s.T_w_b.t - tick.T_w_b.t).norm();
    score.max_error_m = std::max(score.max_error_m, e);
    score.final_error_m = e;
    score.final_rotation_error_rad = tick.T_w_b.q.angularDistance(s.T_w_b.q);
    for (int i = 0; i < kOdometryLegs; ++i) {
      if (tick.stance[i])
        score.max_foot_error_m = std::max(score.max_foot_error_m, (s.p_w_f[i] - tick.p_w_f[i]).norm());
    }
  }
  return score;
}

// Copy of the trial with N(0, sigma) added to every joint angle (fixed seed).
inline SyntheticTrial WithJointNoise(const SyntheticTrial& trial, double sigma, unsigned seed) {
  SyntheticTrial noisy = trial;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (auto& tick : noisy.ticks) {
    for (int j = 0; j < tick.q.size(); ++j) tick.q(j) += noise(rng);
  }
  return noisy;
}

}  // namespace testing_util
}  // namespace freedog

#endif  // FREEDOG_TESTS_ESTIMATION_ODOMETRY_ODOMETRY_TEST_UTIL_H_
