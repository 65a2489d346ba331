#include "estimation/calibration/extrinsic_calibration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <utility>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>

namespace freedog {
namespace {

cv::Mat ToCvRotation(const Eigen::Quaterniond& q) {
  cv::Mat R;
  cv::eigen2cv(Eigen::Matrix3d(q.toRotationMatrix()), R);
  return R;
}

cv::Mat ToCvVector(const Eigen::Vector3d& t) {
  cv::Mat v;
  cv::eigen2cv(t, v);
  return v;
}

bool FromCv(const cv::Mat& R_cv, const cv::Mat& t_cv, Rigid3d* T) {
  if (R_cv.rows != 3 || R_cv.cols != 3 || t_cv.total() != 3) return false;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::Mat R64, t64;
  R_cv.convertTo(R64, CV_64F);
  t_cv.reshape(1, 3).convertTo(t64, CV_64F);
  cv::cv2eigen(R64, R);
  cv::cv2eigen(t64, t);
  if (!R.allFinite() || !t.allFinite()) return false;
  // Project onto SO(3): some of OpenCV's methods return a rotation orthonormal only to a few
  // digits.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d Rp = svd.matrixU() * svd.matrixV().transpose();
  if (Rp.determinant() < 0.0) return false;
  *T = Rigid3d(Eigen::Quaterniond(Rp).normalized(), t);
  return true;
}

Rigid3d MeanTransform(const std::vector<Rigid3d>& poses, int karcher_iterations) {
  RotationAverageOptions rotation;
  rotation.karcher_iterations = karcher_iterations;
  return AverageRigid(poses, {}, rotation);
}

}  // namespace

bool InterpolateMocapPose(const std::vector<MocapSample>& samples, int64_t t_ns, int64_t max_gap_ns,
                          Rigid3d* pose) {
  if (samples.empty() || t_ns < samples.front().t_ns || t_ns > samples.back().t_ns) return false;
  const auto after = std::lower_bound(samples.begin(), samples.end(), t_ns,
                                      [](const MocapSample& s, int64_t t) { return s.t_ns < t; });
  if (after->t_ns == t_ns) {
    *pose = Rigid3d(after->q.normalized(), after->p);
    return true;
  }
  const MocapSample& b = *after;
  const MocapSample& a = *(after - 1);
  if (b.t_ns - a.t_ns > max_gap_ns) return false;
  const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  *pose = Interpolate(Rigid3d(a.q.normalized(), a.p), Rigid3d(b.q.normalized(), b.p), s);
  pose->Normalize();
  return true;
}

bool ExtrinsicFrameOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  std::string sub;
  if (!board.IsValid(&sub)) return fail("board: " + sub);
  if (!detector.IsValid(&sub)) return fail("detector: " + sub);
  if (body_object.empty()) return fail("the body's mocap object name must not be empty");
  if (body_object == board_object) return fail("body and board mocap objects must differ");
  if (!T_rig_board.t.allFinite() || !T_rig_board.q.coeffs().allFinite() ||
      std::abs(T_rig_board.q.norm() - 1.0) > 1e-6)
    return fail("T_rig_board must be finite with a unit quaternion");
  if (!(max_mocap_gap_s > 0.0)) return fail("max_mocap_gap_s must be positive");
  if (!(max_reprojection_rms_px > 0.0)) return fail("max_reprojection_rms_px must be positive");
  return true;
}

std::vector<ExtrinsicFrame> CollectExtrinsicFrames(const Dataset& dataset,
                                                   const ExtrinsicFrameOptions& options,
                                                   ExtrinsicFrameStats* stats_out,
                                                   const ExtrinsicProgress& progress) {
  std::string error;
  if (!options.IsValid(&error)) throw ExtrinsicCalibrationError("invalid options: " + error);
  const Calibration& calibration = dataset.calibration;
  if (!calibration.camera) throw ExtrinsicCalibrationError("calibration.yaml has no camera intrinsics");
  if (!calibration.td_s) throw ExtrinsicCalibrationError("calibration.yaml has no camera td_s");
  if (dataset.frames.empty()) throw ExtrinsicCalibrationError("the dataset has no cam0 frames");
  if (dataset.frame_images.size() != dataset.frames.size())
    throw ExtrinsicCalibrationError("the dataset's cam0 frames have no images");

  std::map<std::string, std::vector<MocapSample>> mocap;
  for (const MocapSample& s : dataset.mocap) mocap[s.object].push_back(s);
  for (const std::string* object : {&options.body_object, &options.board_object}) {
    if (!object->empty() && mocap.count(*object) == 0) {
      std::string objects;
      for (const auto& [name, samples] : mocap) objects += (objects.empty() ? "" : ", ") + name;
      throw ExtrinsicCalibrationError(
          "mocap.csv has no object '" + *object + "'" +
          (*object == options.board_object ? " (the motion-capture-tracked chessboard rig, §5.2.2)" : "") +
          "; it holds " + (objects.empty() ? std::string("no objects") : "only " + objects));
    }
  }
  const std::vector<MocapSample>& body = mocap[options.body_object];
  const std::vector<MocapSample>& rig = mocap[options.board_object];  // empty when not tracked

  const CameraIntrinsics& K = *calibration.camera;
  cv::Mat camera_matrix;
  cv::eigen2cv(K.CameraMatrix(), camera_matrix);
  cv::Mat distortion(1, static_cast<int>(K.distortion.size()), CV_64F);
  for (size_t i = 0; i < K.distortion.size(); ++i)
    distortion.at<double>(0, static_cast<int>(i)) = K.distortion[i];
  const std::vector<cv::Point3f> object_points = options.board.ObjectPoints();
  const int64_t max_gap_ns = std::llround(options.max_mocap_gap_s * 1e9);

  ExtrinsicFrameStats stats;
  stats.frames = static_cast<int>(dataset.frames.size());
  std::vector<ExtrinsicFrame> frames;
  std::set<std::pair<int64_t, std::string>> seen;  // re-delivered frames count once
  for (size_t i = 0; i < dataset.frames.size(); ++i) {
    if (progress) progress(static_cast<int>(i), stats.frames);
    const CameraFrame& frame = dataset.frames[i];
    if (!seen.insert({frame.t_ns, frame.file}).second) continue;
    const FrameImage& image = dataset.frame_images[i];
    cv::Mat pixels = image.pixels;
    if (pixels.empty()) pixels = cv::imread(image.source_png, cv::IMREAD_GRAYSCALE);
    if (pixels.empty()) throw ExtrinsicCalibrationError("cannot read image '" + image.source_png + "'");
    std::vector<cv::Point2f> corners;
    if (!DetectChessboard(pixels, options.board, options.detector, &corners)) continue;
    ++stats.board_detected;

    // IPPE is the planar-target solver (Collins & Bartoli 2014): no initial guess and no
    // flip ambiguity for a board this close; Levenberg–Marquardt then minimises the
    // reprojection error, the maximum-likelihood pose under pixel noise.
    cv::Mat rvec, tvec;
    if (!cv::solvePnP(object_points, corners, camera_matrix, distortion, rvec, tvec, false,
                      cv::SOLVEPNP_IPPE)) {
      ++stats.pnp_rejected;
      continue;
    }
    cv::solvePnPRefineLM(object_points, corners, camera_matrix, distortion, rvec, tvec);
    std::vector<cv::Point2f> projected;
    cv::projectPoints(object_points, rvec, tvec, camera_matrix, distortion, projected);
    double sum = 0.0;
    for (size_t k = 0; k < corners.size(); ++k) {
      const cv::Point2f d = projected[k] - corners[k];
      sum += d.dot(d);
    }
    const double rms = std::sqrt(sum / corners.size());
    if (!(rms <= options.max_reprojection_rms_px)) {
      ++stats.pnp_rejected;
      continue;
    }
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    ExtrinsicFrame out;
    if (!FromCv(R, tvec, &out.T_c_board)) {
      ++stats.pnp_rejected;
      continue;
    }
    out.t_stamp_ns = frame.t_ns;
    out.t_true_ns = CameraTrueTimeNs(frame.t_ns, *calibration.td_s);
    out.file = frame.file;
    out.reprojection_rms_px = rms;
    for (const cv::Point2f& c : corners) out.corners.emplace_back(c.x, c.y);
    Rigid3d T_w_rig;
    if (!InterpolateMocapPose(body, out.t_true_ns, max_gap_ns, &out.T_w_b) ||
        (!options.board_object.empty() && !InterpolateMocapPose(rig, out.t_true_ns, max_gap_ns, &T_w_rig))) {
      ++stats.mocap_missing;
      continue;
    }
    out.T_w_board = T_w_rig * options.T_rig_board;
    frames.push_back(out);
  }
  if (progress) progress(stats.frames, stats.frames);
  stats.usable = static_cast<int>(frames.size());
  if (stats_out) *stats_out = stats;
  if (stats.board_detected == 0) {
    throw ExtrinsicCalibrationError("no cam0 frame (of " + std::to_string(stats.frames) +
                                    ") shows the complete " + std::to_string(options.board.cols) + "x" +
                                    std::to_string(options.board.rows) +
                                    " chessboard (check --board, the inner-corner count)");
  }
  return frames;
}

bool ExtrinsicRansacOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(inlier_translation_m > 0.0)) return fail("inlier_translation_m must be positive");
  if (!(min_inlier_fraction > 0.0 && min_inlier_fraction <= 1.0))
    return fail("min_inlier_fraction must be in (0, 1]");
  if (max_hypotheses < 1) return fail("max_hypotheses must be >= 1");
  if (karcher_iterations < 0) return fail("karcher_iterations must be >= 0");
  return true;
}

ExtrinsicRansacResult RansacAverageTransforms(const std::vector<Rigid3d>& estimates,
                                              const ExtrinsicRansacOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw ExtrinsicCalibrationError("invalid RANSAC options: " + error);
  const int n = static_cast<int>(estimates.size());
  if (n < 3) {
    throw ExtrinsicCalibrationError("fewer than 3 usable frames (" + std::to_string(n) +
                                    "): RANSAC over triples needs at least 3");
  }
  for (const Rigid3d& T : estimates) {
    if (!T.t.allFinite() || !T.q.coeffs().allFinite())
      throw ExtrinsicCalibrationError("a per-frame estimate is not finite");
  }
  // Every triple when there are few (at most max_hypotheses), random ones otherwise.
  std::vector<std::array<int, 3>> triples;
  const double num_triples = static_cast<double>(n) * (n - 1) * (n - 2) / 6.0;
  if (num_triples <= options.max_hypotheses) {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        for (int k = j + 1; k < n; ++k) triples.push_back({i, j, k});
  } else {
    std::mt19937_64 rng(options.seed);
    std::uniform_int_distribution<int> pick(0, n - 1);
    while (static_cast<int>(triples.size()) < options.max_hypotheses) {
      const int i = pick(rng), j = pick(rng), k = pick(rng);
      if (i == j || j == k || i == k) continue;
      triples.push_back({i, j, k});
    }
  }
  std::vector<int> best;
  for (const std::array<int, 3>& triple : triples) {
    const Rigid3d hypothesis = MeanTransform(
        {estimates[triple[0]], estimates[triple[1]], estimates[triple[2]]}, options.karcher_iterations);
    std::vector<int> inliers;
    for (int i = 0; i < n; ++i) {
      if ((estimates[i].t - hypothesis.t).norm() <= options.inlier_translation_m) inliers.push_back(i);
    }
    if (inliers.size() > best.size()) best = std::move(inliers);
  }
  const int needed = static_cast<int>(std::ceil(options.min_inlier_fraction * n - 1e-9));
  if (static_cast<int>(best.size()) < needed) {
    throw ExtrinsicCalibrationError(
        "no consensus: the best of " + std::to_string(triples.size()) + " hypotheses has " +
        std::to_string(best.size()) + " of " + std::to_string(n) + " frames within " +
        std::to_string(options.inlier_translation_m * 1e3) + " mm, fewer than the " +
        std::to_string(options.min_inlier_fraction * 100) + " % needed");
  }
  ExtrinsicRansacResult result;
  std::vector<Rigid3d> inlier_poses;
  for (int i : best) inlier_poses.push_back(estimates[i]);
  result.T_b_c = MeanTransform(inlier_poses, options.karcher_iterations);
  result.inliers = best;
  result.hypotheses = static_cast<int>(triples.size());
  double t2 = 0.0, r2 = 0.0;
  for (const Rigid3d& T : inlier_poses) {
    double dt = 0.0, dr = 0.0;
    TransformError(T, result.T_b_c, &dt, &dr);
    t2 += dt * dt;
    r2 += dr * dr;
  }
  result.translation_rms_m = std::sqrt(t2 / inlier_poses.size());
  result.rotation_rms_rad = std::sqrt(r2 / inlier_poses.size());
  return result;
}

std::vector<ExtrinsicMethodResult> OpenCvHandEyeT_b_c(const std::vector<Rigid3d>& T_w_b,
                                                      const std::vector<Rigid3d>& T_c_board) {
  std::vector<cv::Mat> R_gripper2base, t_gripper2base, R_target2cam, t_target2cam, R_base2gripper,
      t_base2gripper;
  for (size_t i = 0; i < T_w_b.size() && i < T_c_board.size(); ++i) {
    R_gripper2base.push_back(ToCvRotation(T_w_b[i].q));
    t_gripper2base.push_back(ToCvVector(T_w_b[i].t));
    const Rigid3d T_b_w = T_w_b[i].Inverse();
    R_base2gripper.push_back(ToCvRotation(T_b_w.q));
    t_base2gripper.push_back(ToCvVector(T_b_w.t));
    R_target2cam.push_back(ToCvRotation(T_c_board[i].q));
    t_target2cam.push_back(ToCvVector(T_c_board[i].t));
  }
  const int frames = static_cast<int>(R_gripper2base.size());
  std::vector<ExtrinsicMethodResult> rows;
  const std::vector<std::pair<std::string, cv::HandEyeCalibrationMethod>> hand_eye = {
      {"OpenCV Tsai", cv::CALIB_HAND_EYE_TSAI},
      {"OpenCV Park", cv::CALIB_HAND_EYE_PARK},
      {"OpenCV Horaud", cv::CALIB_HAND_EYE_HORAUD},
      {"OpenCV Andreff", cv::CALIB_HAND_EYE_ANDREFF},
      {"OpenCV Daniilidis", cv::CALIB_HAND_EYE_DANIILIDIS}};
  for (const auto& [name, method] : hand_eye) {
    ExtrinsicMethodResult row;
    row.method = name + " (AX=XB)";
    row.frames = frames;
    try {
      cv::Mat R, t;
      cv::calibrateHandEye(R_gripper2base, t_gripper2base, R_target2cam, t_target2cam, R, t, method);
      row.ok = FromCv(R, t, &row.T_b_c);  // cam2gripper = T_b_c
      if (!row.ok) row.error = "no finite rotation";
    } catch (const cv::Exception& e) {
      row.error = e.what();
    }
    rows.push_back(row);
  }
  const std::vector<std::pair<std::string, cv::RobotWorldHandEyeCalibrationMethod>> robot_world = {
      {"OpenCV Shah", cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH}, {"OpenCV Li", cv::CALIB_ROBOT_WORLD_HAND_EYE_LI}};
  for (const auto& [name, method] : robot_world) {
    ExtrinsicMethodResult row;
    row.method = name + " (AX=ZB)";
    row.frames = frames;
    try {
      // world = the board: world2cam = T_c_board, base2gripper = T_b_w; gripper2cam = T_c_b.
      cv::Mat R_base2world, t_base2world, R_gripper2cam, t_gripper2cam;
      cv::calibrateRobotWorldHandEye(R_target2cam, t_target2cam, R_base2gripper, t_base2gripper, R_base2world,
                                     t_base2world, R_gripper2cam, t_gripper2cam, method);
      Rigid3d T_c_b;
      row.ok = FromCv(R_gripper2cam, t_gripper2cam, &T_c_b);
      if (row.ok) row.T_b_c = T_c_b.Inverse();
      if (!row.ok) row.error = "no finite rotation";
    } catch (const cv::Exception& e) {
      row.error = e.what();
    }
    rows.push_back(row);
  }
  return rows;
}

Eigen::Vector3d RotationSpread(const std::vector<Rigid3d>& poses) {
  if (poses.empty()) return Eigen::Vector3d::Zero();
  std::vector<Eigen::Quaterniond> rotations;
  for (const Rigid3d& T : poses) rotations.push_back(T.q);
  const Eigen::Quaterniond mean = AverageRotations(rotations);
  Eigen::MatrixXd M(poses.size(), 3);
  for (size_t i = 0; i < poses.size(); ++i)
    M.row(i) = QuaternionLog<double>(mean.conjugate() * rotations[i].normalized()).transpose();
  return Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues() / std::sqrt(static_cast<double>(poses.size()));
}

void TransformError(const Rigid3d& estimate, const Rigid3d& truth, double* translation_m,
                    double* rotation_rad) {
  *translation_m = (estimate.t - truth.t).norm();
  *rotation_rad = Eigen::AngleAxisd(truth.q.conjugate() * estimate.q).angle();
  if (*rotation_rad > M_PI) *rotation_rad = 2.0 * M_PI - *rotation_rad;
}

}  // namespace freedog
