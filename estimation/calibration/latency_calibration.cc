#include "estimation/calibration/latency_calibration.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/video/tracking.hpp>

#include "kinematics/leg_kinematics.h"
#include "vision/camera_model.h"

namespace freedog {
namespace {

// Linear interpolation of `series` at t; false outside it.
bool InterpolateSeries(const TimeSeries& series, double t, double* value) {
  const std::vector<double>& ts = series.t_s;
  if (ts.empty() || t < ts.front() || t > ts.back()) return false;
  const auto after = std::lower_bound(ts.begin(), ts.end(), t);
  const size_t j = static_cast<size_t>(after - ts.begin());
  if (j == 0) {
    *value = series.value.front();
    return true;
  }
  const double s = (t - ts[j - 1]) / (ts[j] - ts[j - 1]);
  *value = series.value[j - 1] + s * (series.value[j] - series.value[j - 1]);
  return true;
}

double Pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n;
  const double mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0.0 && sbb > 0.0 ? sab / std::sqrt(saa * sbb) : std::nan("");
}

}  // namespace

bool PhaseOffsetOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error) *error = "PhaseOffsetOptions." + text;
    return false;
  };
  if (!(max_offset_s > 0.0)) return fail("max_offset_s must be > 0");
  if (!(step_s > 0.0) || step_s > max_offset_s) return fail("step_s must be in (0, max_offset_s]");
  if (min_samples < 3) return fail("min_samples must be >= 3");
  return true;
}

std::vector<double> NormalisedSquaredDistance(const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> out(points.size(), 0.0);
  if (points.empty()) return out;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  for (size_t i = 0; i < points.size(); ++i) out[i] = (points[i] - mean).squaredNorm();
  const double m = std::accumulate(out.begin(), out.end(), 0.0) / out.size();
  double var = 0.0;
  for (double v : out) var += (v - m) * (v - m);
  var /= out.size();
  const double scale = var > 0.0 ? 1.0 / std::sqrt(var) : 0.0;
  for (double& v : out) v = (v - m) * scale;
  return out;
}

PhaseOffsetResult EstimatePhaseOffset(const TimeSeries& image, const TimeSeries& legs,
                                      const PhaseOffsetOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw LatencyCalibrationError("invalid options: " + error);
  if (image.t_s.size() != image.value.size() || legs.t_s.size() != legs.value.size())
    throw LatencyCalibrationError("a curve has different numbers of times and values");
  auto constant = [](const std::vector<double>& v) {
    return v.empty() ||
           *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end()) <= 1e-12;
  };
  if (constant(image.value))
    throw LatencyCalibrationError(
        "the image curve is constant: the board does not move in the images (no sway)");
  if (constant(legs.value))
    throw LatencyCalibrationError(
        "the leg curve is constant: the body does not move over its feet (no sway)");

  PhaseOffsetResult result;
  const int steps = static_cast<int>(std::floor(options.max_offset_s / options.step_s + 1e-9));
  int best = -1;
  for (int k = -steps; k <= steps; ++k) {
    const double tau = k * options.step_s;
    std::vector<double> a, b;
    for (size_t i = 0; i < image.t_s.size(); ++i) {
      double v = 0.0;
      if (!InterpolateSeries(legs, image.t_s[i] + tau, &v)) continue;
      a.push_back(image.value[i]);
      b.push_back(v);
    }
    const double c = static_cast<int>(a.size()) >= options.min_samples ? Pearson(a, b) : std::nan("");
    result.offsets_s.push_back(tau);
    result.correlation.push_back(c);
    if (std::isfinite(c) && (best < 0 || c > result.correlation[best]))
      best = static_cast<int>(result.correlation.size()) - 1;
  }
  if (best < 0)
    throw LatencyCalibrationError("the image and leg curves do not overlap in time for any offset");
  const int last = static_cast<int>(result.correlation.size()) - 1;
  if (best == 0 || best == last || !std::isfinite(result.correlation[best - 1]) ||
      !std::isfinite(result.correlation[best + 1])) {
    throw LatencyCalibrationError("the correlation peaks at the edge of the +-" +
                                  std::to_string(options.max_offset_s) +
                                  " s search range: the latency lies beyond it (widen max_offset_s, "
                                  "below a quarter of the sway period)");
  }
  // Parabola through the peak and its neighbours: vertex offset in steps.
  const double y0 = result.correlation[best - 1], y1 = result.correlation[best],
               y2 = result.correlation[best + 1];
  const double denom = y0 - 2.0 * y1 + y2;
  const double delta = denom < 0.0 ? 0.5 * (y0 - y2) / denom : 0.0;
  result.td_s = result.offsets_s[best] + std::clamp(delta, -0.5, 0.5) * options.step_s;
  result.peak_correlation = y1;
  return result;
}

double RmsAboutMean(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double sum2 = 0.0;
  for (const Eigen::Vector3d& p : points) sum2 += (p - mean).squaredNorm();
  return std::sqrt(sum2 / points.size());
}

std::vector<Eigen::Vector3d> FootCentroids(const Dataset& dataset, const RobotModel& robot) {
  // Joint columns in the robot's order.
  std::vector<int> column(robot.num_joints(), -1);
  for (int j = 0; j < robot.num_joints(); ++j) {
    const auto it = std::find(dataset.joint_names.begin(), dataset.joint_names.end(), robot.joint_names()[j]);
    if (it == dataset.joint_names.end())
      throw LatencyCalibrationError("joints.csv has no column q_" + robot.joint_names()[j] + " of the robot");
    column[j] = static_cast<int>(it - dataset.joint_names.begin());
  }
  std::vector<Eigen::Vector3d> centroids;
  centroids.reserve(dataset.joints.size());
  for (const JointSample& s : dataset.joints) {
    Eigen::VectorXd q(robot.num_joints());
    for (int j = 0; j < robot.num_joints(); ++j) q[j] = s.q[column[j]];
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& f : FootPositions<double>(robot, q)) centroid += f;
    centroids.push_back(centroid / robot.num_legs());
  }
  return centroids;
}

bool LatencyCurveOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error) *error = "LatencyCurveOptions." + text;
    return false;
  };
  std::string sub;
  if (!board.IsValid(&sub)) return fail("board: " + sub);
  if (!detector.IsValid(&sub)) return fail("detector: " + sub);
  if (lk_window_px < 5) return fail("lk_window_px must be >= 5");
  if (lk_levels < 0) return fail("lk_levels must be >= 0");
  if (!(lk_max_error > 0.0)) return fail("lk_max_error must be > 0");
  if (!(min_sway_rms_m >= 0.0)) return fail("min_sway_rms_m must be >= 0");
  return true;
}

LatencyCurves ComputeLatencyCurves(const Dataset& dataset, const RobotModel& robot,
                                   const LatencyCurveOptions& options, const LatencyProgress& progress) {
  std::string error;
  if (!options.IsValid(&error)) throw LatencyCalibrationError("invalid options: " + error);
  if (dataset.frames.empty()) throw LatencyCalibrationError("the dataset has no cam0 frames");
  if (dataset.frame_images.size() != dataset.frames.size())
    throw LatencyCalibrationError("the dataset's cam0 frames have no images");
  if (dataset.joints.empty()) throw LatencyCalibrationError("the dataset has no joints.csv samples");

  LatencyCurves curves;
  const std::vector<Eigen::Vector3d> foot_centroids = FootCentroids(dataset, robot);
  for (const JointSample& s : dataset.joints) curves.legs.t_s.push_back(1e-9 * static_cast<double>(s.t_ns));
  curves.legs.value = NormalisedSquaredDistance(foot_centroids);
  curves.sway_rms_m = RmsAboutMean(foot_centroids);
  if (curves.sway_rms_m < options.min_sway_rms_m) {
    throw LatencyCalibrationError(
        "no sway: the feet's centroid moves " + std::to_string(curves.sway_rms_m * 1e3) +
        " mm RMS in the body frame, less than the " + std::to_string(options.min_sway_rms_m * 1e3) +
        " mm needed (sway the body over planted feet, §5.2.3)");
  }

  // Corners found once, then tracked (the thesis tracked them with Lucas–Kanade rather than
  // re-detecting, §5.2.3). Re-delivered frames (same stamp and file) count once.
  std::vector<cv::Point2f> points;
  cv::Mat previous;
  std::vector<Eigen::Vector3d> centroids;
  std::set<std::pair<int64_t, std::string>> seen;
  const int total = static_cast<int>(dataset.frames.size());
  const size_t min_points = options.board.cols * options.board.rows / 2;
  for (int i = 0; i < total; ++i) {
    if (progress) progress(i, total);
    const CameraFrame& frame = dataset.frames[i];
    if (!seen.insert({frame.t_ns, frame.file}).second) continue;
    cv::Mat pixels = dataset.frame_images[i].pixels;
    if (pixels.empty()) pixels = cv::imread(dataset.frame_images[i].source_png, cv::IMREAD_GRAYSCALE);
    if (pixels.empty())
      throw LatencyCalibrationError("cannot read image '" + dataset.frame_images[i].source_png + "'");
    if (points.empty()) {
      if (!DetectChessboard(pixels, options.board, options.detector, &points)) continue;
      curves.first_frame = i;
    } else {
      std::vector<cv::Point2f> next;
      std::vector<unsigned char> status;
      std::vector<float> err;
      cv::calcOpticalFlowPyrLK(previous, pixels, points, next, status, err,
                               cv::Size(options.lk_window_px, options.lk_window_px), options.lk_levels);
      std::vector<cv::Point2f> kept;
      for (size_t k = 0; k < next.size(); ++k) {
        if (status[k] && err[k] <= options.lk_max_error) kept.push_back(next[k]);
      }
      // A corner lost changes the centroid: keep only complete sets (drop the frame when
      // corners are lost, stop when too few are left).
      if (kept.size() < min_points) break;
      if (kept.size() != points.size()) {
        points = kept;
        centroids.clear();
        curves.image.t_s.clear();
        previous = pixels.clone();
        continue;
      }
      points = next;
    }
    previous = pixels.clone();
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const cv::Point2f& p : points) c += Eigen::Vector3d(p.x, p.y, 0.0);
    centroids.push_back(c / static_cast<double>(points.size()));
    curves.image.t_s.push_back(1e-9 * static_cast<double>(frame.t_ns));
  }
  if (progress) progress(total, total);
  if (curves.first_frame < 0) {
    throw LatencyCalibrationError("no cam0 frame (of " + std::to_string(total) + ") shows the complete " +
                                  std::to_string(options.board.cols) + "x" +
                                  std::to_string(options.board.rows) +
                                  " chessboard (check the inner-corner count)");
  }
  curves.image.value = NormalisedSquaredDistance(centroids);
  curves.frames_tracked = static_cast<int>(centroids.size());
  curves.corners_tracked = static_cast<int>(points.size());
  return curves;
}

ExtrinsicRefinementOptions SwayRefinementOptions() {
  ExtrinsicRefinementOptions options;
  options.estimate_extrinsic = false;
  // A sway is slow (freedog-sim: 2 cm at 2 s, 0.2 m/s² at most, barely turning): a tighter
  // smooth-motion prior averages more mocap noise, which a single axis of motion needs.
  // Measured on sway_latency usb seeds 0 and 4: with the wiggle's 1 m/s² / 10 rad/s² the
  // passes never settled (−49 ↔ −71 ms on seed 4); with 0.3 / 1 they settle in 2 passes at
  // −59.9 and −60.6 ms.
  options.sigma_acceleration = 0.3;
  options.sigma_angular_acceleration = 1.0;
  return options;
}

ExtrinsicRefinementResult RefineLatencyJointly(const Dataset& dataset, double td_start_s,
                                               const ExtrinsicFrameOptions& frame_options,
                                               const ExtrinsicRefinementOptions& options,
                                               const ExtrinsicRefinementProgress& progress) {
  if (!dataset.calibration.T_b_c) throw ExtrinsicCalibrationError("calibration.yaml has no camera T_b_c");
  Dataset at_start = dataset;  // images are shared, not copied
  at_start.calibration.td_s = td_start_s;
  ExtrinsicFrameOptions untracked = frame_options;
  untracked.board_object.clear();
  const std::vector<ExtrinsicFrame> frames = CollectExtrinsicFrames(at_start, untracked);
  if (frames.size() < 3) {
    throw ExtrinsicCalibrationError("fewer than 3 frames with the board and the body's mocap (" +
                                    std::to_string(frames.size()) + ")");
  }
  ExtrinsicRefinementInput input = RefinementInputFromDataset(at_start, untracked);
  // The board stands still and is not tracked: one rig sample at the identity, so that the
  // rig offset is the board's world pose.
  input.rig.resize(1);
  input.rig[0].object = "board";
  input.T_b_c =
      Rigid3d(dataset.calibration.T_b_c->rotation.normalized(), dataset.calibration.T_b_c->translation);
  std::vector<Rigid3d> boards;
  for (const ExtrinsicFrame& f : frames) boards.push_back(f.T_w_b * input.T_b_c * f.T_c_board);
  input.T_rig_board = AverageRigid(boards);
  return RefineExtrinsicJointly(frames, input, options, progress);
}

}  // namespace freedog
