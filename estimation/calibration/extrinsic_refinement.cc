#include "estimation/calibration/extrinsic_refinement.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <sstream>

#include <ceres/ceres.h>
#include <Eigen/Geometry>

#include "datasets/calibration.h"
#include "estimation/prior_factors.h"
#include "estimation/smooth_motion_factor.h"
#include "estimation/state_blocks.h"
#include "estimation/target_point_factor.h"
#include "kinematics/rotation.h"

namespace freedog {
namespace {

using PoseBlock = std::array<double, kPoseSize>;

// States beyond the first and last frame's brackets, so that the smooth-motion prior holds
// the ends of the used stretch as well as its middle (0.1 s at 120 Hz).
constexpr int kSmoothingMarginSamples = 12;

PoseBlock BlockOf(const Rigid3d& T) {
  PoseBlock b;
  SetPoseBlock(T, b.data());
  return b;
}

Rigid3d PoseOfSample(const MocapSample& s) { return Rigid3d(s.q.normalized(), s.p); }

// The body samples bracketing t_true: indices a < b with t_a <= t < t_b, or -1.
int BracketStart(const std::vector<MocapSample>& body, int64_t t_ns, int64_t max_gap_ns) {
  if (body.size() < 2 || t_ns < body.front().t_ns || t_ns >= body.back().t_ns) return -1;
  const auto after = std::upper_bound(body.begin(), body.end(), t_ns,
                                      [](int64_t t, const MocapSample& s) { return t < s.t_ns; });
  const int b = static_cast<int>(after - body.begin());
  if (body[b].t_ns - body[b - 1].t_ns > max_gap_ns) return -1;
  return b - 1;
}

// Left-perturbation σ in the parent frame from the PoseManifold tangent covariance
// ([dp in the parent; dphi on the right]).
TransformSigma SigmaFromPoseTangent(const Rigid3d& T, const Eigen::Matrix<double, 6, 6>& C) {
  const Eigen::Matrix3d R = T.q.toRotationMatrix();
  TransformSigma s;
  s.translation = C.topLeftCorner<3, 3>().diagonal().cwiseMax(0.0).cwiseSqrt();
  s.rotation = (R * C.bottomRightCorner<3, 3>() * R.transpose()).diagonal().cwiseMax(0.0).cwiseSqrt();
  return s;
}

// (td_i − td) / σ: a frame's own time offset about the camera's, the stamp jitter.
class StampJitterPrior : public ceres::SizedCostFunction<1, 1, 1> {
 public:
  explicit StampJitterPrior(double sigma_s) : inv_sigma_(1.0 / sigma_s) {}
  bool Evaluate(double const* const* x, double* residual, double** jacobians) const override {
    residual[0] = (x[0][0] - x[1][0]) * inv_sigma_;
    if (jacobians && jacobians[0]) jacobians[0][0] = inv_sigma_;
    if (jacobians && jacobians[1]) jacobians[1][0] = -inv_sigma_;
    return true;
  }

 private:
  double inv_sigma_;
};

struct RigPose {
  bool is_static = false;
  Rigid3d mean;
};

RigPose ClassifyRig(const std::vector<MocapSample>& rig, const ExtrinsicRefinementOptions& options) {
  RigPose out;
  if (rig.empty()) return out;
  std::vector<Rigid3d> poses;
  for (const MocapSample& s : rig) poses.push_back(PoseOfSample(s));
  out.mean = AverageRigid(poses);
  out.is_static = true;
  for (const Rigid3d& T : poses) {
    double dt = 0.0, dr = 0.0;
    TransformError(T, out.mean, &dt, &dr);
    if (dt > options.static_rig_translation_m || dr > options.static_rig_rotation_rad) {
      out.is_static = false;
      break;
    }
  }
  return out;
}

}  // namespace

bool ExtrinsicRefinementOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error) *error = "ExtrinsicRefinementOptions." + text;
    return false;
  };
  if (!(corner_sigma_px > 0.0)) return fail("corner_sigma_px must be > 0");
  if (!(robust_scale > 0.0)) return fail("robust_scale must be > 0");
  if (!(outlier_frame_rms_px > 0.0)) return fail("outlier_frame_rms_px must be > 0");
  if (!(mocap_position_sigma_m > 0.0) || !(mocap_rotation_sigma_rad > 0.0))
    return fail("mocap_position_sigma_m and mocap_rotation_sigma_rad must be > 0");
  if (!(static_rig_translation_m >= 0.0) || !(static_rig_rotation_rad >= 0.0))
    return fail("static_rig_translation_m and static_rig_rotation_rad must be >= 0");
  if (!(max_mocap_gap_s > 0.0)) return fail("max_mocap_gap_s must be > 0");
  if (!(stamp_jitter_sigma_s >= 0.0)) return fail("stamp_jitter_sigma_s must be >= 0");
  if (!(sigma_acceleration > 0.0) || !(sigma_angular_acceleration > 0.0))
    return fail("sigma_acceleration and sigma_angular_acceleration must be > 0");
  if (max_passes < 1) return fail("max_passes must be >= 1");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  return true;
}

ExtrinsicRefinementInput RefinementInputFromDataset(const Dataset& dataset,
                                                    const ExtrinsicFrameOptions& options) {
  if (!dataset.calibration.camera)
    throw ExtrinsicCalibrationError("calibration.yaml has no camera intrinsics");
  if (!dataset.calibration.td_s) throw ExtrinsicCalibrationError("calibration.yaml has no camera td_s");
  ExtrinsicRefinementInput input;
  for (const MocapSample& m : dataset.mocap) {
    if (m.object == options.body_object) input.body.push_back(m);
    if (!options.board_object.empty() && m.object == options.board_object) input.rig.push_back(m);
  }
  for (const cv::Point3f& p : options.board.ObjectPoints()) input.board_points.emplace_back(p.x, p.y, p.z);
  input.camera = FromIntrinsics(*dataset.calibration.camera);
  input.td_s = *dataset.calibration.td_s;
  return input;
}

std::vector<int> InitializeJointRefinement(const std::vector<ExtrinsicFrame>& frames,
                                           const ExtrinsicRansacOptions& ransac,
                                           ExtrinsicRefinementInput* input) {
  if (input->rig.empty()) throw ExtrinsicCalibrationError("no mocap samples of the board rig");
  std::vector<Rigid3d> per_frame;
  for (const ExtrinsicFrame& f : frames) per_frame.push_back(f.T_b_c());
  std::vector<int> inliers;
  try {
    inliers = RansacAverageTransforms(per_frame, ransac).inliers;
  } catch (const ExtrinsicCalibrationError&) {
    inliers.clear();  // no consensus: all frames
  }
  std::vector<int> keep = inliers;
  if (keep.size() < 3) {
    keep.resize(frames.size());
    for (size_t i = 0; i < frames.size(); ++i) keep[i] = static_cast<int>(i);
  }
  std::vector<Rigid3d> A, B;
  for (int i : keep) A.push_back(frames[i].T_w_b), B.push_back(frames[i].T_c_board);
  HandEyeResult start;
  try {
    start = CalibrateHandEyeAXXB(A, B);
  } catch (const HandEyeError& e) {
    throw ExtrinsicCalibrationError(std::string("no start for the joint refinement: ") + e.what());
  }
  input->T_b_c = start.X;
  std::vector<Rigid3d> rig_poses;
  for (const MocapSample& s : input->rig) rig_poses.push_back(PoseOfSample(s));
  input->T_rig_board = AverageRigid(rig_poses).Inverse() * start.Z;
  return inliers;
}

ExtrinsicRefinementResult RefineExtrinsicJointly(const std::vector<ExtrinsicFrame>& frames,
                                                 const ExtrinsicRefinementInput& input,
                                                 const ExtrinsicRefinementOptions& options,
                                                 const ExtrinsicRefinementProgress& progress) {
  std::string error;
  if (!options.IsValid(&error)) throw ExtrinsicCalibrationError("invalid options: " + error);
  if (input.board_points.empty()) throw ExtrinsicCalibrationError("no board points");
  if (input.rig.empty()) throw ExtrinsicCalibrationError("no mocap samples of the board rig");
  if (!IsValid(input.camera, &error)) throw ExtrinsicCalibrationError("initial intrinsics: " + error);
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].corners.size() != input.board_points.size()) {
      throw ExtrinsicCalibrationError("frame " + std::to_string(i) + " (" + frames[i].file + ") has " +
                                      std::to_string(frames[i].corners.size()) + " corners, the board " +
                                      std::to_string(input.board_points.size()));
    }
  }
  const int64_t max_gap_ns = std::llround(options.max_mocap_gap_s * 1e9);
  const RigPose rig = ClassifyRig(input.rig, options);

  // The unknowns, carried from pass to pass.
  PoseBlock T_b_c = BlockOf(input.T_b_c);
  PoseBlock T_r_t = BlockOf(input.T_rig_board);
  double td = input.td_s;
  // Each frame's own offset td_i = td + jitter when the stamps jitter, else td itself.
  const bool jitter = options.stamp_jitter_sigma_s > 0.0;
  std::vector<double> frame_td(frames.size(), td);
  auto td_of = [&](int i) -> double* { return jitter ? &frame_td[i] : &td; };
  std::array<double, kTargetPointIntrinsicsSize> K;
  input.camera.ToArray(K.data());

  Matrix6d prior_sqrt_information = Matrix6d::Zero();
  prior_sqrt_information.diagonal() << Eigen::Vector3d::Constant(1.0 / options.mocap_position_sigma_m),
      Eigen::Vector3d::Constant(1.0 / options.mocap_rotation_sigma_rad);

  const int n = static_cast<int>(frames.size());
  ExtrinsicRefinementResult result;
  result.static_rig = rig.is_static;
  result.frame_used.assign(n, true);
  result.frame_rms_px.assign(n, std::nan(""));
  std::vector<bool> used(n, true);

  // One pass: the problem over the used frames, solved; then every frame's RMS at the
  // solution (states of frames left out come from their mocap samples).
  std::map<int, PoseBlock> states;
  std::vector<PoseBlock> rig_blocks(n);
  // One loss for every frame, Cauchy on its whitened residual vector: a frame whose corners
  // fit within robust_scale σ RMS counts (nearly) fully, one far beyond pulls only
  // logarithmically. Owned here.
  const double frame_dof = 2.0 * static_cast<double>(input.board_points.size());
  const auto loss = std::make_unique<ceres::CauchyLoss>(options.robust_scale * std::sqrt(frame_dof));
  std::unique_ptr<ceres::Problem> problem;
  // Frame i's bracket at its current time offset, and its measurement (residuals in units of
  // sigma_px) for that bracket.
  auto bracket_of = [&](int i) {
    return BracketStart(input.body, CameraTrueTimeNs(frames[i].t_stamp_ns, *td_of(i)), max_gap_ns);
  };
  auto measurement = [&](int i, int a, double sigma_px) {
    TargetPointsMeasurement m;
    m.t_stamp_minus_t_a_s = 1e-9 * static_cast<double>(frames[i].t_stamp_ns - input.body[a].t_ns);
    m.t_b_minus_t_a_s = 1e-9 * static_cast<double>(input.body[a + 1].t_ns - input.body[a].t_ns);
    m.p_t = input.board_points;
    m.pixels = frames[i].corners;
    m.sigma_px = sigma_px;
    return m;
  };
  std::vector<int> bracket(n, -1);
  for (int i = 0; i < n; ++i) bracket[i] = bracket_of(i);
  // The body's sample interval, for telling a settled td from one that moved far.
  std::vector<double> intervals;
  for (size_t k = 1; k < input.body.size(); ++k)
    intervals.push_back(1e-9 * static_cast<double>(input.body[k].t_ns - input.body[k - 1].t_ns));
  std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
  const double sample_interval_s = intervals.empty() ? 0.0 : intervals[intervals.size() / 2];
  for (int pass = 0; pass < options.max_passes; ++pass) {
    const double td_at_start = td;
    // States keep their values from the previous pass; new ones start at their mocap sample.
    for (int i = 0; i < n; ++i) {
      if (bracket[i] < 0) continue;
      for (int k : {bracket[i], bracket[i] + 1}) {
        if (states.count(k) == 0) states[k] = BlockOf(PoseOfSample(input.body[k]));
      }
      Rigid3d T_w_rig = rig.mean;
      if (!rig.is_static &&
          !InterpolateMocapPose(input.rig, CameraTrueTimeNs(frames[i].t_stamp_ns, *td_of(i)), max_gap_ns,
                                &T_w_rig)) {
        bracket[i] = -1;
        continue;
      }
      rig_blocks[i] = BlockOf(T_w_rig);
    }

    ceres::Problem::Options problem_options;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem = std::make_unique<ceres::Problem>(problem_options);
    static PoseManifold pose_manifold;
    int frames_in = 0, residuals = 0;
    for (int i = 0; i < n; ++i) {
      if (bracket[i] < 0 || !used[i]) continue;
      ++frames_in;
      double* blocks[7] = {states[bracket[i]].data(),
                           states[bracket[i] + 1].data(),
                           T_b_c.data(),
                           td_of(i),
                           rig_blocks[i].data(),
                           T_r_t.data(),
                           K.data()};
      problem->AddResidualBlock(MakeTargetPointsFactor(measurement(i, bracket[i], options.corner_sigma_px)),
                                loss.get(), blocks, 7);
      residuals += static_cast<int>(input.board_points.size());
      if (jitter)
        problem->AddResidualBlock(new StampJitterPrior(options.stamp_jitter_sigma_s), nullptr, td_of(i), &td);
    }
    result.frames_no_mocap = static_cast<int>(std::count(bracket.begin(), bracket.end(), -1));
    if (frames_in < 3) {
      throw ExtrinsicCalibrationError("fewer than 3 frames for the joint refinement (" +
                                      std::to_string(frames_in) + " of " + std::to_string(n) + "; " +
                                      std::to_string(result.frames_no_mocap) +
                                      " without body mocap samples around t_stamp + td, the rest over " +
                                      std::to_string(options.outlier_frame_rms_px) + " px RMS)");
    }
    if (options.smooth_motion && options.refine_body_poses) {
      // Every body sample from a little before the first used frame to a little after the
      // last becomes a state, tied to its neighbours by the smooth-motion prior.
      int lo = static_cast<int>(input.body.size()), hi = -1;
      for (int i = 0; i < n; ++i) {
        if (bracket[i] < 0 || !used[i]) continue;
        lo = std::min(lo, bracket[i]);
        hi = std::max(hi, bracket[i] + 1);
      }
      lo = std::max(0, lo - kSmoothingMarginSamples);
      hi = std::min(static_cast<int>(input.body.size()) - 1, hi + kSmoothingMarginSamples);
      for (int k = lo; k <= hi; ++k) {
        if (states.count(k) == 0) states[k] = BlockOf(PoseOfSample(input.body[k]));
      }
      for (int k = lo + 1; k < hi; ++k) {
        const double dt1 = 1e-9 * static_cast<double>(input.body[k].t_ns - input.body[k - 1].t_ns);
        const double dt2 = 1e-9 * static_cast<double>(input.body[k + 1].t_ns - input.body[k].t_ns);
        if (dt1 > options.max_mocap_gap_s || dt2 > options.max_mocap_gap_s || !(dt1 > 0.0) || !(dt2 > 0.0))
          continue;  // no smoothing across a dropout
        problem->AddResidualBlock(
            MakeSmoothMotionFactor(dt1, dt2, options.sigma_acceleration, options.sigma_angular_acceleration),
            nullptr, states[k - 1].data(), states[k].data(), states[k + 1].data());
      }
    }
    for (auto& [k, block] : states) {
      if (!problem->HasParameterBlock(block.data())) continue;
      problem->AddResidualBlock(MakePosePriorFactor(PoseOfSample(input.body[k]), prior_sqrt_information),
                                nullptr, block.data());
      problem->SetManifold(block.data(), &pose_manifold);
      if (!options.refine_body_poses) problem->SetParameterBlockConstant(block.data());
    }
    problem->SetManifold(T_b_c.data(), &pose_manifold);
    if (!options.estimate_extrinsic) problem->SetParameterBlockConstant(T_b_c.data());
    problem->SetManifold(T_r_t.data(), &pose_manifold);
    if (!options.estimate_rig_offset) problem->SetParameterBlockConstant(T_r_t.data());
    if (!options.estimate_td) problem->SetParameterBlockConstant(&td);
    for (int i = 0; i < n; ++i) {
      if (problem->HasParameterBlock(rig_blocks[i].data()))
        problem->SetParameterBlockConstant(rig_blocks[i].data());
    }
    // k3 stays at its value (vision/intrinsic_calibration.h: strongly correlated with k1, k2).
    static ceres::SubsetManifold hold_k3(kTargetPointIntrinsicsSize, {8});
    if (options.estimate_intrinsics) {
      problem->SetManifold(K.data(), &hold_k3);
    } else {
      problem->SetParameterBlockConstant(K.data());
    }

    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    solver.max_num_iterations = options.max_iterations;
    solver.function_tolerance = 1e-9;
    solver.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, problem.get(), &summary);
    result.iterations += static_cast<int>(summary.iterations.size());
    result.passes = pass + 1;
    result.corners = residuals;

    // Every frame's RMS at this solution.
    std::vector<bool> next_used(n, true);  // frames without mocap stay out by their bracket
    double sum2 = 0.0;
    int count = 0;
    for (int i = 0; i < n; ++i) {
      result.frame_rms_px[i] = std::nan("");
      if (bracket[i] < 0) continue;
      PoseBlock a = BlockOf(PoseOfSample(input.body[bracket[i]]));
      PoseBlock b = BlockOf(PoseOfSample(input.body[bracket[i] + 1]));
      if (used[i]) a = states[bracket[i]], b = states[bracket[i] + 1];
      const double* blocks[7] = {a.data(),     b.data(), T_b_c.data(), td_of(i), rig_blocks[i].data(),
                                 T_r_t.data(), K.data()};
      // Residuals in pixels.
      const std::unique_ptr<ceres::CostFunction> cost(
          MakeTargetPointsFactor(measurement(i, bracket[i], 1.0)));
      Eigen::VectorXd r(cost->num_residuals());
      const double frame_sum2 =
          cost->Evaluate(blocks, r.data(), nullptr) ? r.squaredNorm() : 1e12;  // behind the camera
      result.frame_rms_px[i] = std::sqrt(frame_sum2 / input.board_points.size());
      next_used[i] = result.frame_rms_px[i] <= options.outlier_frame_rms_px;
      if (used[i] && next_used[i]) {
        sum2 += frame_sum2;
        count += static_cast<int>(input.board_points.size());
      }
    }
    result.rms_px = count > 0 ? std::sqrt(sum2 / count) : std::nan("");
    result.frames_used = frames_in;
    result.frames_rejected = 0;
    for (int i = 0; i < n; ++i) result.frames_rejected += bracket[i] >= 0 && !used[i];
    // Re-bracket a frame only when t_stamp + td has left its bracket by more than half a
    // sample interval: over 4 ms the interpolation extrapolates a smooth motion closely, and
    // keeping brackets lets the passes stop once td settles.
    std::vector<int> next_bracket = bracket;
    for (int i = 0; i < n; ++i) {
      const int64_t t = CameraTrueTimeNs(frames[i].t_stamp_ns, *td_of(i));
      if (bracket[i] >= 0) {
        const double t_a = static_cast<double>(input.body[bracket[i]].t_ns);
        const double t_b = static_cast<double>(input.body[bracket[i] + 1].t_ns);
        const double s = (static_cast<double>(t) - t_a) / (t_b - t_a);
        if (s >= -0.5 && s <= 1.5) continue;
      }
      next_bracket[i] = bracket_of(i);
    }
    if (progress) {
      std::ostringstream line;
      line << "pass " << pass + 1 << ": " << frames_in << " frames, " << residuals << " corners, "
           << summary.iterations.size() << " iterations, RMS " << result.rms_px << " px, td " << td * 1e3
           << " ms";
      progress(line.str());
    }
    // A td that moved by more than a sample interval was solved with its frames' poses
    // extrapolated far outside their brackets: the states and per-frame offsets it left are
    // not a good start, so the next pass starts afresh from mocap at the new td.
    const bool moved_far = std::abs(td - td_at_start) > sample_interval_s;
    if (!moved_far && next_used == used && next_bracket == bracket) break;
    if (moved_far) {
      states.clear();
      std::fill(frame_td.begin(), frame_td.end(), td);
      for (int i = 0; i < n; ++i) next_bracket[i] = bracket_of(i);  // every td_i is td again
    }
    used = next_used;
    bracket = next_bracket;
  }
  for (int i = 0; i < n; ++i) result.frame_used[i] = used[i] && !std::isnan(result.frame_rms_px[i]);

  result.T_b_c = PoseFromBlock(T_b_c.data());
  result.T_rig_board = PoseFromBlock(T_r_t.data());
  result.td_s = td;
  result.camera = PinholeRadtand::FromArray(K.data());

  // Covariance of the global unknowns.
  ceres::Problem::EvaluateOptions evaluate;
  double cost = 0.0;
  problem->Evaluate(evaluate, &cost, nullptr, nullptr, nullptr);
  std::vector<double*> parameter_blocks;
  problem->GetParameterBlocks(&parameter_blocks);
  int tangent = 0;
  for (double* block : parameter_blocks) {
    if (!problem->IsParameterBlockConstant(block)) tangent += problem->ParameterBlockTangentSize(block);
  }
  const int dof = problem->NumResiduals() - tangent;
  result.variance_factor = dof > 0 ? 2.0 * cost / dof : 1.0;
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::SPARSE_QR;
  cov_options.num_threads = 1;
  ceres::Covariance covariance(cov_options);
  std::vector<std::pair<const double*, const double*>> pairs;
  if (options.estimate_extrinsic) pairs.emplace_back(T_b_c.data(), T_b_c.data());
  if (options.estimate_td) pairs.emplace_back(&td, &td);
  if (options.estimate_rig_offset) pairs.emplace_back(T_r_t.data(), T_r_t.data());
  if (options.estimate_intrinsics) pairs.emplace_back(K.data(), K.data());
  result.covariance_ok = covariance.Compute(pairs, problem.get());
  if (result.covariance_ok) {
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> C;
    if (options.estimate_extrinsic) {
      covariance.GetCovarianceBlockInTangentSpace(T_b_c.data(), T_b_c.data(), C.data());
      result.T_b_c_sigma = SigmaFromPoseTangent(result.T_b_c, C * result.variance_factor);
    }
    if (options.estimate_td) {
      double v = 0.0;
      covariance.GetCovarianceBlock(&td, &td, &v);
      result.td_sigma_s = std::sqrt(std::max(0.0, v * result.variance_factor));
    }
    if (options.estimate_rig_offset) {
      covariance.GetCovarianceBlockInTangentSpace(T_r_t.data(), T_r_t.data(), C.data());
      result.T_rig_board_sigma = SigmaFromPoseTangent(result.T_rig_board, C * result.variance_factor);
    }
    if (options.estimate_intrinsics) {
      Eigen::Matrix<double, 9, 9, Eigen::RowMajor> CK;
      covariance.GetCovarianceBlock(K.data(), K.data(), CK.data());
      Eigen::Matrix<double, 9, 1> sigma = (CK.diagonal() * result.variance_factor).cwiseMax(0.0).cwiseSqrt();
      sigma(8) = 0.0;
      result.camera_sigma = PinholeRadtand::FromArray(sigma.data());
    }
  }
  return result;
}

}  // namespace freedog
