// Body-to-camera extrinsic calibration T_b_c from a recording of the robot moving in front of a
// chessboard rig that motion capture tracks (§5.2.2): mocap objects "body" (T_w_b) and
// "chessboard" (T_w_rig), cam0 images showing the board, calibration.yaml's intrinsics and td.
//
// Per camera frame: the board's inner corners (vision/chessboard_detector.h), the board pose in
// the camera T_c_board by PnP (cv::solvePnP IPPE, then cv::solvePnPRefineLM), and both mocap
// poses interpolated to the frame's true time t_stamp + td (lerp of the position, slerp of the
// rotation between the two bracketing samples). Three estimates follow from those frames:
//
//  - The thesis baseline (§5.2.2): each frame alone gives
//        T_b_c = T_w_b⁻¹ · T_w_rig · T_rig_board · T_c_board⁻¹,
//    and RANSAC over triples of these picks a consensus, averaged (ExtrinsicRansacOptions).
//    It needs the rig offset T_rig_board (mocap object frame to the corner frame) to be known.
//  - Hand-eye AX = XB (hand_eye.h) on (T_w_b, T_c_board): the board is a fixed target whose
//    world pose T_w_board is a second unknown, so the rig offset is not needed at all (only
//    that the board stays put), and each frame's noise enters once (Strobl & Hirzinger 2006).
//  - OpenCV's cv::calibrateHandEye (Tsai, Park, Horaud, Andreff, Daniilidis) and
//    cv::calibrateRobotWorldHandEye (Shah, Li) on the same pairs, for comparison.
//
// In freedog-sim's wiggle_extrinsic the mocap "chessboard" object is the corner frame itself
// (SimScenarioOptions::mocap_chessboard: the board frame of RenderChessboard, origin at the
// first inner corner, x along a row, z the normal, OpenCV's object-point frame), so the
// default offset is the identity. A real rig's markers sit elsewhere; then either state the
// offset (ExtrinsicFrameOptions::T_rig_board) or rely on the hand-eye result or the joint
// corner-level refinement with T_b_c, td and the rig offset free (extrinsic_refinement.h).
//
// Units: metres, radians, nanoseconds for stamps.
#ifndef FREEDOG_ESTIMATION_CALIBRATION_EXTRINSIC_CALIBRATION_H_
#define FREEDOG_ESTIMATION_CALIBRATION_EXTRINSIC_CALIBRATION_H_

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "datasets/dataset.h"
#include "estimation/calibration/hand_eye.h"
#include "kinematics/rigid_transform.h"
#include "kinematics/rotation.h"
#include "vision/chessboard_detector.h"

namespace freedog {

// A dataset or frame set that cannot give an extrinsic calibration; the message names what
// is missing (a mocap object, camera intrinsics, frames with a detected board, ...).
class ExtrinsicCalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The pose of one mocap object at `t_ns`, interpolated between the two samples that bracket
// it (position linearly, rotation by slerp: on the manifold, §5.2.2's "Slerp"). `samples` are
// that object's samples in increasing time. Returns false when `t_ns` lies outside them or the
// bracketing samples are more than `max_gap_ns` apart (a tracking dropout).
bool InterpolateMocapPose(const std::vector<MocapSample>& samples, int64_t t_ns, int64_t max_gap_ns,
                          Rigid3d* pose);

struct ExtrinsicFrameOptions {
  // The board: by default the 9x6 inner corners of 30 mm of freedog-sim's chessboard scene
  // (SimSceneOptions; the sim states the square in dataset.yaml's notes as
  // scene.board_square).
  ChessboardGeometry board{9, 6, 0.03};
  ChessboardDetectorOptions detector;
  std::string body_object = kMocapBodyObject;
  // Empty: the board is not tracked (a board on a stand, §5.2.3's sway): frames then need
  // only the body's mocap, T_w_board is the identity as a placeholder, and only an estimate
  // with the board's pose free (the joint refinement) can use them.
  std::string board_object = "chessboard";
  // The rig offset: the board's corner frame in the mocap object's frame (p_rig =
  // T_rig_board p_board). Identity in freedog-sim (see the file comment). Only the per-frame
  // baseline uses it; AX = XB estimates the board's world pose itself.
  Rigid3d T_rig_board;
  // Interpolate mocap only between samples at most this far apart [s]: 3 frames of the
  // 120 Hz system (docs/littledog.md), so a short dropout still bridges while a long one,
  // over which slerp would be a guess, drops the frame.
  double max_mocap_gap_s = 0.025;
  // Drop frames whose refined PnP fit is worse than this RMS reprojection error [px]: a
  // sharp, well-calibrated view fits to ~0.1–0.3 px; several pixels mean a mis-ordered
  // detection or motion blur.
  double max_reprojection_rms_px = 2.0;

  bool IsValid(std::string* error) const;
};

// One usable camera frame.
struct ExtrinsicFrame {
  int64_t t_stamp_ns = 0;  // cam0/frames.csv
  int64_t t_true_ns = 0;   // t_stamp + td, where the mocap poses were interpolated
  std::string file;
  Rigid3d T_w_b;      // body in the world (mocap "body")
  Rigid3d T_w_board;  // board corner frame in the world: T_w_rig · T_rig_board
  Rigid3d T_c_board;  // board in the camera (PnP)
  // The detected inner corners [px], in ChessboardGeometry::ObjectPoints' order.
  std::vector<Eigen::Vector2d> corners;
  double reprojection_rms_px = 0.0;
  // This frame's own estimate T_w_b⁻¹ T_w_board T_c_board⁻¹ (the thesis' per-frame T_b_c).
  Rigid3d T_b_c() const { return T_w_b.Inverse() * T_w_board * T_c_board.Inverse(); }
};

struct ExtrinsicFrameStats {
  int frames = 0;          // cam0 frames in the dataset
  int board_detected = 0;  // with the complete board found
  int pnp_rejected = 0;    // found, but the PnP fit exceeded max_reprojection_rms_px
  int mocap_missing = 0;   // found, but no mocap pose of body or board at t_stamp + td
  int usable = 0;
};

// Called after each frame (frames done, total) for progress output.
using ExtrinsicProgress = std::function<void(int done, int total)>;

// The usable frames of `dataset` (images from FrameImage::pixels when set, else source_png),
// with calibration.yaml's intrinsics and td_s. Throws ExtrinsicCalibrationError when the
// dataset lacks camera intrinsics or td_s, cam0 frames, or a mocap object, or when no frame
// shows the board; fewer than 3 usable frames is left to the solvers to refuse.
std::vector<ExtrinsicFrame> CollectExtrinsicFrames(const Dataset& dataset,
                                                   const ExtrinsicFrameOptions& options,
                                                   ExtrinsicFrameStats* stats = nullptr,
                                                   const ExtrinsicProgress& progress = {});

// The thesis' RANSAC over per-frame T_b_c (§5.2.2).
struct ExtrinsicRansacOptions {
  // A frame is an inlier of a hypothesis when its translation lies within this distance of
  // the hypothesis' [m]: the thesis' ≈1 cm, several times the per-frame scatter of a good
  // PnP pose at half a metre (a few mm) and well below a mis-detected board's error.
  double inlier_translation_m = 0.01;
  // A hypothesis is accepted with at least this fraction of all frames as inliers (thesis:
  // 40 %); the best-supported hypothesis is kept, and none accepted is an error.
  double min_inlier_fraction = 0.4;
  // Random triples tried (fewer when there are fewer distinct triples: then all are tried).
  // With 40 % inliers a triple is all-inlier with probability 0.064, so 300 triples miss
  // with probability 0.936³⁰⁰ ≈ 3e-9.
  int max_hypotheses = 300;
  uint64_t seed = 1;  // the triples are drawn from std::mt19937_64(seed): deterministic
  // Rotations of the hypothesis and the final answer: the chordal L2 mean (quaternion
  // eigenvector, Markley 2007) refined by this many Karcher (geodesic L2) iterations.
  int karcher_iterations = 3;

  bool IsValid(std::string* error) const;
};

struct ExtrinsicRansacResult {
  Rigid3d T_b_c;             // translations averaged over the inliers, rotations by their mean
  std::vector<int> inliers;  // indices into the input
  int hypotheses = 0;        // triples tried
  // Scatter of the inliers about the answer: RMS translation distance [m] and RMS angle [rad].
  double translation_rms_m = 0.0;
  double rotation_rms_rad = 0.0;
};

// RANSAC over triples of per-frame estimates: hypothesis = mean of a random triple, inliers =
// estimates whose translation is within inlier_translation_m, answer = mean of the inliers of
// the best hypothesis. Throws ExtrinsicCalibrationError with fewer than 3 estimates or when no
// hypothesis reaches min_inlier_fraction.
ExtrinsicRansacResult RansacAverageTransforms(const std::vector<Rigid3d>& estimates,
                                              const ExtrinsicRansacOptions& options = {});

// One row of the comparison.
struct ExtrinsicMethodResult {
  std::string method;  // e.g. "thesis RANSAC (§5.2.2)", "ours AX=XB", "OpenCV Tsai"
  bool ok = false;
  std::string error;  // why not, when !ok
  Rigid3d T_b_c;
  bool have_sigma = false;
  TransformSigma sigma;  // T_b_c's 1σ (HandEyeResult::X_sigma), when have_sigma
  int frames = 0;
  int inliers = -1;  // RANSAC only
};

// cv::calibrateHandEye with its five methods (Tsai, Park, Horaud, Andreff, Daniilidis) and
// cv::calibrateRobotWorldHandEye with its two (Shah, Li) on the same pairs (T_w_b = OpenCV's
// gripper2base, T_c_board = target2cam / world2cam), each returned as T_b_c. A method that
// throws (or returns non-finite numbers) gives a row with ok = false.
std::vector<ExtrinsicMethodResult> OpenCvHandEyeT_b_c(const std::vector<Rigid3d>& T_w_b,
                                                      const std::vector<Rigid3d>& T_c_board);

// How the poses' rotations spread about their mean: the singular values (descending, RMS
// [rad]) of their rotation vectors Log(R̄ᵀ R_i). The second one small means rotation about
// one axis only, which leaves the camera's rotation about that axis and its offset along it
// undetermined for hand-eye (Tsai & Lenz 1989), while the per-frame baseline is not affected.
Eigen::Vector3d RotationSpread(const std::vector<Rigid3d>& poses);

// Translation [m] and rotation [rad] error of `estimate` against `truth`: ‖t − t_true‖ and the
// angle of R_trueᵀ R.
void TransformError(const Rigid3d& estimate, const Rigid3d& truth, double* translation_m,
                    double* rotation_rad);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_CALIBRATION_EXTRINSIC_CALIBRATION_H_
