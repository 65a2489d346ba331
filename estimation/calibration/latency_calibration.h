// Camera latency td by the thesis' procedure (§5.2.3, Fig. 5.5): the robot sways in front of a
// chessboard on a stand while its feet stay put. Two scalar curves are compared:
//
//  - the image: the board's inner corners found in the first frame that shows it, tracked
//    frame to frame by pyramidal Lucas–Kanade (cv::calcOpticalFlowPyrLK), their centroid per
//    frame at the frame's stamp;
//  - the legs: the centroid of the four foot centres in the body frame (forward kinematics of
//    the joint encoders) at the joint samples' times, i.e. the body's motion over its planted
//    feet, on the state stream's clock;
//
// each turned into its squared distance from its own mean and normalised to zero mean and
// unit variance (so neither the image scale nor the direction of the motion matters). The
// offset τ that maximises the correlation of image(t_stamp) with legs(t_stamp + τ) is td
// (t_true = t_stamp + td): it is searched on a grid and refined by a parabola through the
// peak and its neighbours (sub-sample interpolation). This is the initial value; the batch
// refinement (extrinsic_refinement.h, the board's pose free, td free) follows in
// freedog-calibrate latency.
//
// The squared distance doubles the sway's frequency: a sway of period P has an ambiguity of
// P/2 in τ, so the search range (max_offset_s) must stay below a quarter period (0.5 s for the
// 2 s sway of §5.2.3) on either side.
#ifndef FREEDOG_ESTIMATION_CALIBRATION_LATENCY_CALIBRATION_H_
#define FREEDOG_ESTIMATION_CALIBRATION_LATENCY_CALIBRATION_H_

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "datasets/dataset.h"
#include "estimation/calibration/extrinsic_calibration.h"
#include "estimation/calibration/extrinsic_refinement.h"
#include "kinematics/robot_model.h"
#include "vision/chessboard_detector.h"

namespace freedog {

// A dataset or signal that cannot give a latency; the message names why (no board, no sway,
// no joints, the offset at the edge of the search range, ...).
class LatencyCalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A sampled scalar curve: times [s] increasing, values.
struct TimeSeries {
  std::vector<double> t_s;
  std::vector<double> value;
};

struct PhaseOffsetOptions {
  // Offsets tried: −max_offset_s … +max_offset_s in steps of step_s [s]. ±0.25 s covers a
  // USB camera's ~60 ms and a Firewire one's +30 ms with room, and stays inside the quarter
  // period of the 2 s sway (see the file comment).
  double max_offset_s = 0.25;
  double step_s = 0.001;
  // The image curve's samples whose shifted time falls outside the leg curve are dropped;
  // fewer than this many left for an offset makes it unusable.
  int min_samples = 10;

  bool IsValid(std::string* error) const;
};

struct PhaseOffsetResult {
  double td_s = 0.0;                // the sub-sample peak
  double peak_correlation = 0.0;    // Pearson correlation at the grid peak
  std::vector<double> offsets_s;    // the grid
  std::vector<double> correlation;  // per offset (NaN where unusable)
};

// The offset τ maximising corr(image(t), legs(t + τ)), legs linearly interpolated. Throws
// LatencyCalibrationError when no offset is usable, when either curve is constant (no
// sway), or when the peak lies on the edge of the range (the latency may lie beyond it).
PhaseOffsetResult EstimatePhaseOffset(const TimeSeries& image, const TimeSeries& legs,
                                      const PhaseOffsetOptions& options = {});

// Squared distance of each point from the points' mean, then normalised to zero mean and
// unit variance (the thesis' "normalised squared distance"). Points are 2-D or 3-D.
std::vector<double> NormalisedSquaredDistance(const std::vector<Eigen::Vector3d>& points);

// RMS distance of the points from their mean, in their units.
double RmsAboutMean(const std::vector<Eigen::Vector3d>& points);

// The centroid of the robot's foot centres in the body frame (forward kinematics of the
// encoders) at each joints.csv sample; joint columns matched to the robot's by name. Throws
// LatencyCalibrationError when joints.csv lacks one of the robot's joints.
std::vector<Eigen::Vector3d> FootCentroids(const Dataset& dataset, const RobotModel& robot);

struct LatencyCurveOptions {
  ChessboardGeometry board{9, 6, 0.03};  // freedog-sim's chessboard scene
  ChessboardDetectorOptions detector;
  // Lucas–Kanade: window [px], pyramid levels. A 21-px window follows a corner of a 30 mm
  // square at 0.45 m (~40 px) through a few pixels of motion per frame.
  int lk_window_px = 21;
  int lk_levels = 3;
  // Corners lost by the tracker (status 0 or an error over this, in LK's per-pixel units)
  // are dropped; fewer than half the board left ends the curve there.
  double lk_max_error = 20.0;
  // The feet's centroid must move at least this much RMS about its mean in the body frame
  // [m]: the thesis' sway moves it by centimetres (freedog-sim: 2 cm amplitude, 14 mm RMS);
  // a body that only settles moves it by a millimetre, and its curves would correlate on
  // that alone.
  double min_sway_rms_m = 0.003;

  bool IsValid(std::string* error) const;
};

struct LatencyCurves {
  TimeSeries image;         // corner centroid's normalised squared distance, at the frame stamps
  TimeSeries legs;          // foot centroid's normalised squared distance, at the joint stamps
  int first_frame = -1;     // the frame the board was found in
  int frames_tracked = 0;   // frames on the image curve
  int corners_tracked = 0;  // corners still tracked at the end
  double sway_rms_m = 0.0;  // RMS of the feet's centroid about its mean, body frame
};

// Called after each frame (frames done, total) for progress output.
using LatencyProgress = std::function<void(int done, int total)>;

// The two curves of `dataset` (cam0 images, joints.csv) for `robot` (its joint names must be
// joints.csv's, in any order). Throws LatencyCalibrationError without cam0 frames or joints,
// with joint names the robot lacks, when the feet's centroid moves less than min_sway_rms_m
// (no sway), and when no frame shows the complete board.
LatencyCurves ComputeLatencyCurves(const Dataset& dataset, const RobotModel& robot,
                                   const LatencyCurveOptions& options = {},
                                   const LatencyProgress& progress = {});

// The batch refinement of td on the same sway: every inner corner of every frame a residual
// (extrinsic_refinement.h) with the board's world pose free (it stands still, untracked),
// T_b_c held at calibration.yaml's (a sway translates the body: it determines td, not the
// camera's rotation) unless options.estimate_extrinsic, and td free, started at td_start_s.
// Needs mocap of the body (`frame_options.body_object`); frame_options.board_object is
// ignored (the board is not tracked). Throws ExtrinsicCalibrationError as
// CollectExtrinsicFrames and RefineExtrinsicJointly do.
ExtrinsicRefinementResult RefineLatencyJointly(const Dataset& dataset, double td_start_s,
                                               const ExtrinsicFrameOptions& frame_options,
                                               const ExtrinsicRefinementOptions& options,
                                               const ExtrinsicRefinementProgress& progress = {});

// The refinement options for a sway: T_b_c held and a tighter smooth-motion prior (0.3 m/s²,
// 1 rad/s²: a sway is slow), the rest as ExtrinsicRefinementOptions.
ExtrinsicRefinementOptions SwayRefinementOptions();

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_CALIBRATION_LATENCY_CALIBRATION_H_
