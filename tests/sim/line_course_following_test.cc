// Line following (§3.3) on the frames of a short line_course run: the LineFollower's offset
// and steering on each rendered frame are compared with the line's true offset in the image
// band, found from the true camera pose at the exposure (truth/body.csv, T_b_c and td of
// truth/calibration.yaml), the true intrinsics and the painted line's polyline. Target:
// correlation >= 0.95.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "datasets/calibration.h"
#include "datasets/sim/sim_scene.h"
#include "datasets/sim/simulation.h"
#include "vision/camera_model.h"
#include "vision/line_follower.h"

namespace freedog {
namespace {

double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma), sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

// The true body pose at t_ns, interpolated between truth samples (sorted by time).
Rigid3d BodyPoseAt(const std::vector<BodyStateSample>& body, int64_t t_ns) {
  auto it = std::lower_bound(body.begin(), body.end(), t_ns,
                             [](const BodyStateSample& s, int64_t t) { return s.t_ns < t; });
  if (it == body.begin()) return Rigid3d(it->q_w_b.normalized(), it->p_w_b);
  if (it == body.end()) return Rigid3d(body.back().q_w_b.normalized(), body.back().p_w_b);
  const BodyStateSample& b = *it;
  const BodyStateSample& a = *(it - 1);
  const double s = b.t_ns > a.t_ns ? static_cast<double>(t_ns - a.t_ns) / (b.t_ns - a.t_ns) : 1.0;
  return Rigid3d(a.q_w_b.normalized().slerp(s, b.q_w_b.normalized()).normalized(),
                 a.p_w_b + s * (b.p_w_b - a.p_w_b));
}

// Signed distance of ground point p from the polyline (positive on its left), or nothing
// when p is beyond either end of the line.
std::optional<double> SignedDistance(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p) {
  double best = 1e9, signed_best = 0.0;
  bool beyond = false;
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d a = line[i], d = line[i + 1] - line[i];
    const double u = (p - a).dot(d) / d.squaredNorm();
    const Eigen::Vector2d q = a + std::clamp(u, 0.0, 1.0) * d;
    const double dist = (p - q).norm();
    if (dist < best) {
      best = dist;
      const double cross = d.x() * (p - a).y() - d.y() * (p - a).x();
      signed_best = cross >= 0.0 ? dist : -dist;
      beyond = (i == 0 && u < 0.0) || (i + 2 == line.size() && u > 1.0);
    }
  }
  if (beyond) return std::nullopt;
  return signed_best;
}

// The line centre's column in image row v: along the row, each pixel's ray meets the ground
// (z = 0) at a point; the column where that point's signed distance to the line changes
// sign (linear between samples). Nothing when the row does not cross the line.
std::optional<double> TrueLineColumn(const PinholeRadtand& camera, int width, const Rigid3d& T_w_c,
                                     const std::vector<Eigen::Vector2d>& line, double v) {
  bool have_previous = false;
  double previous = 0.0, previous_u = 0.0;
  for (double u = 0.0; u <= width - 1; u += 0.25) {
    Eigen::Vector3d ray_c;
    if (!Unproject(camera, Eigen::Vector2d(u, v), &ray_c)) {
      have_previous = false;
      continue;
    }
    const Eigen::Vector3d d_w = T_w_c.Rotation() * ray_c;
    if (d_w.z() >= -1e-9) {
      have_previous = false;
      continue;
    }
    const Eigen::Vector3d g = T_w_c.t + (-T_w_c.t.z() / d_w.z()) * d_w;
    const std::optional<double> s = SignedDistance(line, g.head<2>());
    if (!s) {
      have_previous = false;
      continue;
    }
    if (have_previous && ((*s <= 0.0) != (previous <= 0.0))) {
      return previous_u + (u - previous_u) * previous / (previous - *s);
    }
    have_previous = true;
    previous = *s;
    previous_u = u;
  }
  return std::nullopt;
}

TEST(LineCourseFollowing, SteeringCorrelatesWithTheTrueOffset) {
  SimScenarioOptions options = ScenarioPreset("line_course");
  // A shorter run on a smaller image: the straight, the arc and part of the exit.
  options.trot.cycles = 18;
  options.camera_options.image_width = 320;
  options.camera_options.image_height = 240;
  // Exposure time = stamp + td exactly, and no re-delivered frames.
  options.camera_options.stamp_jitter_sigma_s = 0.0;
  options.camera_options.stale_rate_hz = 0.0;
  const RobotModel robot = RobotModel::LittleDog();
  const SimResult r = RunSimulation(robot, options, 0);
  ASSERT_FALSE(r.dataset.frames.empty());
  ASSERT_TRUE(r.dataset.truth.calibration && r.dataset.truth.calibration->camera);
  const Calibration& truth = *r.dataset.truth.calibration;
  const PinholeRadtand camera = FromIntrinsics(*truth.camera);
  const Rigid3d T_b_c(truth.T_b_c->rotation.normalized(), truth.T_b_c->translation);
  const double td_s = truth.td_s.value_or(0.0);
  const int width = options.camera_options.image_width, height = options.camera_options.image_height;
  const std::vector<Eigen::Vector2d> line = LineCoursePoints(options.scene);

  const LineFollowerOptions follower_options;
  LineFollower follower(follower_options);
  // The band's centre row, as LineFollower::Process cuts it.
  const int top = static_cast<int>(
      std::lround((follower_options.band_center - 0.5 * follower_options.band_height) * height));
  const int bottom =
      std::max(top + 1, static_cast<int>(std::lround(
                            (follower_options.band_center + 0.5 * follower_options.band_height) * height)));
  const double v_band = 0.5 * (top + bottom - 1);
  const double centre = 0.5 * (width - 1);

  std::vector<double> true_offset, offset, steering;
  int not_found = 0, compared = 0;
  for (size_t k = 0; k < r.dataset.frames.size(); ++k) {
    const LineObservation obs = follower.Process(r.dataset.frame_images[k].pixels);
    const int64_t t_exposure_ns = CameraTrueTimeNs(r.dataset.frames[k].t_ns, td_s);
    const Rigid3d T_w_c = BodyPoseAt(r.dataset.truth.body, t_exposure_ns) * T_b_c;
    const std::optional<double> u_true = TrueLineColumn(camera, width, T_w_c, line, v_band);
    if (!u_true) continue;
    ++compared;
    if (!obs.found) {
      ++not_found;
      continue;
    }
    true_offset.push_back((*u_true - centre) / (0.5 * width));
    offset.push_back(obs.offset);
    steering.push_back(obs.steering);
  }
  ASSERT_GT(true_offset.size(), 60u);
  const double c_offset = Correlation(offset, true_offset);
  const double c_steering = -Correlation(steering, true_offset);  // steering = -gain * offset
  double lo = *std::min_element(true_offset.begin(), true_offset.end());
  double hi = *std::max_element(true_offset.begin(), true_offset.end());
  double mean_abs_error_px = 0.0;
  for (size_t i = 0; i < offset.size(); ++i)
    mean_abs_error_px += std::abs(offset[i] - true_offset[i]) * 0.5 * width;
  mean_abs_error_px /= offset.size();
  std::printf(
      "line_course: %zu frames compared (%d with the line in the band, %d not found), true offset in "
      "[%.3f, %.3f], correlation offset %.4f, steering %.4f, mean |error| %.2f px\n",
      true_offset.size(), compared, not_found, lo, hi, c_offset, c_steering, mean_abs_error_px);
  EXPECT_LE(not_found, compared / 20);
  EXPECT_GE(c_offset, 0.95);
  EXPECT_GE(c_steering, 0.95);
}

}  // namespace
}  // namespace freedog
