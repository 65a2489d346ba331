// The joint corner-level refinement of the body-to-camera extrinsic and latency, one estimate
// where §5.2.2 and §5.2.3 calibrated T_b_c and td separately and by hand: every inner corner of every usable
// frame is one target-point residual (estimation/target_point_factor.h) in one Ceres problem, with
//
//   T_b_c         free (pose manifold)
//   td            free: the body pose at t_stamp + td is interpolated between the two mocap
//                 body states bracketing it, so the latency is resolved continuously
//   T_rig_board   the rig offset, free: the board's corner frame in the mocap rig object
//   T_w_b(k)      one state per mocap body sample, free with a prior at the mocap noise (so
//                 mocap errors are weighed against the camera, not trusted) and a smooth-
//                 motion prior between neighbours (estimation/smooth_motion_factor.h)
//   td_i          optionally each frame's own offset about td (stamp jitter)
//   intrinsics    optionally free (fx fy cx cy k1 k2 p1 p2; k3 held)
//   T_w_rig       held at the rig's mocap pose: the mean of all its samples when the rig
//                 stood still (noise averaged), else interpolated per frame
//
// A Cauchy loss on each corner's whitened residual bounds a wrong corner's pull; after each
// solve, frames whose RMS reprojection error exceeds outlier_frame_rms_px are left out of the
// next pass (a board detected with its corners in the wrong order fits its PnP pose
// perfectly, so only the joint model can reject it), and frames are re-bracketed at the new
// td. The 1σ of every unknown comes from the inverse Gauss–Newton information, scaled by the
// a-posteriori variance factor so that the data decide the corner noise.
//
// With the rig offset free and the rig standing still, the board's world pose is what is
// estimated: the problem is the corner-level form of AX = ZB and needs body rotations about
// two axes at least (Tsai & Lenz 1989); rotation about one axis shows as a failed covariance.
#ifndef FREEDOG_ESTIMATION_CALIBRATION_EXTRINSIC_REFINEMENT_H_
#define FREEDOG_ESTIMATION_CALIBRATION_EXTRINSIC_REFINEMENT_H_

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "datasets/dataset.h"
#include "datasets/measurements.h"
#include "estimation/calibration/extrinsic_calibration.h"
#include "estimation/calibration/hand_eye.h"
#include "kinematics/rigid_transform.h"
#include "vision/camera_model.h"

namespace freedog {

struct ExtrinsicRefinementOptions {
  // Corner noise per image axis [px]: the residual RMS of a sharp, well-calibrated board
  // view (0.1–0.3 px). Only the weighting against the mocap priors depends on it; the
  // reported σ is rescaled by the variance factor.
  double corner_sigma_px = 0.3;
  // Cauchy loss scale on a corner's whitened residual (in σ): corners within ~3σ count
  // fully, a corner 30σ off pulls like one 10σ off.
  double robust_scale = 3.0;
  // Frames whose RMS reprojection error after a pass exceeds this [px] are dropped from the
  // next: several times the inlier RMS, far below a mis-ordered board's tens of pixels.
  double outlier_frame_rms_px = 2.0;
  // Mocap noise of each body sample, per axis: the "sub-millimetre" system of
  // docs/littledog.md (freedog-sim: 0.3 mm, 1 mrad).
  double mocap_position_sigma_m = 3e-4;
  double mocap_rotation_sigma_rad = 1e-3;
  // Stamp jitter 1σ [s]: each frame gets its own offset td_i with a prior N(td, σ²), so that
  // a few fast frames with jittered stamps do not decide td, and td's 1σ counts the jitter.
  // A USB camera stamped by its host jitters by a few ms (§5.2.3; freedog-sim's usb preset:
  // 3 ms, firewire 0.2 ms); too large a value only costs td a little precision, too small
  // one lets the fastest frames' jitter bias it. 0 ties every frame to td.
  double stamp_jitter_sigma_s = 0.003;
  // The smooth-motion prior on the body states (estimation/smooth_motion_factor.h): every
  // body sample over the frames' span becomes a state, its acceleration a priori zero-mean
  // with these RMS values [m/s², rad/s²]: ten times what a calibration wiggle reaches
  // (freedog-sim's wiggle_extrinsic: 0.1 m/s², 1 rad/s² at most), so that it smooths the
  // mocap noise (whose second difference reads as 10 m/s², 35 rad/s² at 120 Hz) without
  // bending the path. Off: only the two samples around each frame are states. A slower
  // motion wants a tighter prior (SwayRefinementOptions: a sway with σ 1 rad/s² here
  // alternated between passes from −49 to −71 ms and back, its td lying along a flat valley
  // with the mocap rotation noise; 1 m/s², 10 rad/s² are what a wiggle needs).
  bool smooth_motion = true;
  double sigma_acceleration = 1.0;
  double sigma_angular_acceleration = 10.0;
  // What is free. Off: held at the initial value.
  bool refine_body_poses = true;
  bool estimate_extrinsic = true;  // off: T_b_c held (a latency calibration on a sway)
  bool estimate_td = true;
  bool estimate_rig_offset = true;
  bool estimate_intrinsics = false;
  // The rig counts as standing still when all its samples lie within these of their mean.
  double static_rig_translation_m = 0.002;
  double static_rig_rotation_rad = 0.0087;  // 0.5°
  // Interpolate between body samples at most this far apart [s] (ExtrinsicFrameOptions').
  double max_mocap_gap_s = 0.025;
  // Solve / reject / re-bracket passes, and Levenberg–Marquardt iterations per pass. A pass
  // whose td moved by more than a body sample interval is followed by one started afresh
  // at the new td.
  int max_passes = 6;
  int max_iterations = 50;

  bool IsValid(std::string* error) const;
};

struct ExtrinsicRefinementInput {
  std::vector<MocapSample> body;              // the body object's samples, increasing time
  std::vector<MocapSample> rig;               // the board rig's samples, increasing time
  std::vector<Eigen::Vector3d> board_points;  // ExtrinsicFrame::corners' points, board frame
  PinholeRadtand camera;                      // initial intrinsics
  double td_s = 0.0;                          // initial td
  Rigid3d T_b_c;                              // initial extrinsic
  Rigid3d T_rig_board;                        // initial rig offset
};

struct ExtrinsicRefinementResult {
  Rigid3d T_b_c;
  TransformSigma T_b_c_sigma;  // left perturbation in B, as hand_eye.h
  double td_s = 0.0;
  double td_sigma_s = 0.0;
  Rigid3d T_rig_board;
  TransformSigma T_rig_board_sigma;
  PinholeRadtand camera;
  PinholeRadtand camera_sigma;  // zeros unless estimate_intrinsics
  bool covariance_ok = false;
  double variance_factor = 1.0;  // σ0² = 2 F / (m − n)
  bool static_rig = false;
  int frames_used = 0;
  int frames_rejected = 0;           // over outlier_frame_rms_px in the last pass
  int frames_no_mocap = 0;           // no body samples bracketing t_stamp + td
  int corners = 0;                   // residuals of the last pass
  double rms_px = 0.0;               // RMS reprojection error over the used frames' corners
  std::vector<double> frame_rms_px;  // per input frame at the solution (NaN: no mocap)
  std::vector<bool> frame_used;
  int passes = 0;
  int iterations = 0;  // Levenberg–Marquardt iterations over all passes
};

// The input from a dataset: the body's and the board rig's mocap samples (the objects
// `options` names; none for the rig when its name is empty, an untracked board), the board's
// points, and calibration.yaml's intrinsics and td as the start. T_b_c and the rig offset are
// left to InitializeJointRefinement or the caller. Throws ExtrinsicCalibrationError when
// calibration.yaml has no camera or td_s.
ExtrinsicRefinementInput RefinementInputFromDataset(const Dataset& dataset,
                                                    const ExtrinsicFrameOptions& options);

// The start: T_b_c and the rig offset from AX = XB (hand_eye.h) on the frames that the
// thesis' RANSAC over the per-frame estimates keeps, so that frames with wrong corners do not
// bias it (all frames when RANSAC finds no consensus, e.g. with a rig offset far from
// frame_T_rig_board); the board's world pose it finds becomes the rig offset at the rig's
// mean pose. Needs input->rig. Returns RANSAC's inliers (empty without a consensus). Throws
// ExtrinsicCalibrationError when AX = XB fails (fewer than 3 frames, rotation about one axis
// only).
std::vector<int> InitializeJointRefinement(const std::vector<ExtrinsicFrame>& frames,
                                           const ExtrinsicRansacOptions& ransac,
                                           ExtrinsicRefinementInput* input);

// Called once per pass with a one-line summary, for progress output.
using ExtrinsicRefinementProgress = std::function<void(const std::string&)>;

// Throws ExtrinsicCalibrationError for invalid options, frames without corners or with
// corner counts other than board_points', fewer than 3 frames bracketed by body samples, and
// when fewer than 3 frames are left after outlier rejection.
ExtrinsicRefinementResult RefineExtrinsicJointly(const std::vector<ExtrinsicFrame>& frames,
                                                 const ExtrinsicRefinementInput& input,
                                                 const ExtrinsicRefinementOptions& options = {},
                                                 const ExtrinsicRefinementProgress& progress = {});

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_CALIBRATION_EXTRINSIC_REFINEMENT_H_
