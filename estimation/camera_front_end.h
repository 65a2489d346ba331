// The camera front end of the fused estimator (fused_leg_imu_markers): fiducial markers seen
// by the body camera enter the sliding window as reprojection residuals (target_point_factor.h)
// on the two nodes bracketing the image's true time, with the camera's extrinsic T_b_c and
// time offset td as static blocks that outlive the window, and the markers as landmarks.
//
//   * Frames are delivered when they arrive (a USB camera's 60 ms late, out of order with the
//     proprioceptive stream, and now and then out of order among themselves). A frame whose
//     stamp is one already taken is a re-delivered stale one (the §5.2.3 FireWire fault:
//     "duplicate frames up to as old as one second (properly tagged with a timestamp as
//     such)"): counted and dropped, since using it twice would count its information twice.
//     A frame older than the newest but with a stamp not seen before is a late one (a bus
//     stall): counted and used, in its place in time. The stamps taken are remembered for
//     stale_memory_s; an older frame cannot be told apart and is dropped as stale (its time
//     is outside any window by then). Detection runs on arrival (timed separately); the
//     observation waits until the window holds a node after its true time t_stamp + td.
//     The output at the IMU rate never waits for it.
//   * The image time inside the window: the body pose at t_stamp + td is interpolated between
//     the bracketing nodes inside the residual (§5.2.3's state-history lookup, made
//     differentiable), so td is estimated as the robot walks.
//   * Markers: a surveyed marker (markers.yaml) is held at its pose, or by a prior of the
//     survey's sigma; an unsurveyed one is initialised from its first PnP pose
//     (vision/marker_pose.h) through the current body estimate, then estimated and kept
//     (marker SLAM) as a static block, its information carried by the marginal prior.
//   * Wrong detections (a copy of a marker elsewhere, a distractor read as a marker): a
//     detection whose PnP pose is far from where the estimate predicts the marker is gated
//     out (counted); what passes meets a Cauchy loss per image.
//   * Online calibration: T_b_c and td start from calibration.yaml (or any rough guess) with
//     a prior of its sigma map's 1σ (the options' when it has none). Every few nodes the
//     excitation test asks what the window's own factors (legs, IMU, camera; not the prior)
//     say about them with every node, foothold and unsurveyed marker eliminated
//     (SlidingWindowSmoother::RecentStaticInformation): standing still, the camera sees the
//     product T_w_b T_b_c and the legs only that the body did not move, so T_b_c's
//     translation and yaw (and td, which needs motion) get no information, and a block is
//     held at its value until the recent motion resolves its every direction to the stated
//     sigma (the smallest eigenvalue of the information scaled by the sigmas reaches 1).
//     T_b_c is held direction by direction: the eigenvectors of its scaled information below
//     1 are held at their value by a stiff prior along them alone, the others estimated (a
//     walk that turns about the vertical only sees T_b_c's translation along the vertical
//     through nothing but the body's height; it need not hold the rest for it).
//     Holding what the data cannot see keeps the body's drift from leaking into T_b_c
//     (Maye, Furgale, Siegwart, "Self-supervised calibration for robotic systems", IV 2013,
//     select segments by the information they carry on the calibration, for the same reason).
#ifndef FREEDOG_ESTIMATION_CAMERA_FRONT_END_H_
#define FREEDOG_ESTIMATION_CAMERA_FRONT_END_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "datasets/marker_map.h"
#include "estimation/estimator.h"
#include "estimation/sliding_window_smoother.h"
#include "estimation/state_blocks.h"
#include "estimation/target_point_factor.h"
#include "vision/camera_model.h"
#include "vision/marker_detection.h"

namespace freedog {

struct CameraFrontEndOptions {
  // Off: frames are ignored (fused_leg_imu). fused_leg_imu_markers turns it on.
  bool enabled = false;
  // 1σ of a detected corner per image axis [px]. The coloured-band detector reaches 0.1 px
  // on rendered frames at rest; the walk adds aliasing at a pixel per sample, the body's
  // motion within the exposure, and the survey's errors, which repeat on every image of a
  // marker. marker_walk seeds 0-4 (T_b_c NEES, 7 dof / error RMS while markers are in view):
  // 0.5 px 64 / 6.2 mm, 1.0 px 26 / 4.9 mm, 1.5 px 21 / 4.9 mm, 2.0 px 16 / 4.8 mm, where
  // the excitation test holds T_b_c through every window of the walk. With the walk's
  // wiggle first (seeds 0-9, T_b_c error as well): 1.0 px 24 / 3.8 mm / 2.6 mm, 1.5 px
  // 13 / 4.2 / 2.4, 2.0 px 10 / 4.3 / 2.3: a larger sigma buys a truer covariance with a
  // larger error while markers are in view.
  double corner_sigma_px = 1.0;
  // Add each corner's covariance from the detector (Förstner's, vision/corner_covariance.h)
  // to corner_sigma_px² I, which then stands for what a single image cannot show (the
  // aliasing of a moving marker, the survey). On rendered marker_walk frames the detector's
  // sigma is 0.02 px in median and 0.07 px at p99, so the floor decides the weights there
  // (seeds 0-9 move by 0.05 mm at most); it grows on blurred or dim corners.
  bool use_detector_covariance = true;
  // Cauchy loss per image at loss_scale * sqrt(2N) (N corners): an image with every corner at
  // loss_scale sigma is where down-weighting starts.
  double loss_scale = 3.0;
  // Gate on the detection's PnP pose against the predicted marker pose in the camera: a copy
  // of a marker elsewhere, or a wrong id, lands far outside it; a T_b_c off by 2 cm and 3 deg
  // and td off by 40 ms (the online calibration's start) moves a marker 1 m away by ~8 cm.
  double gate_position_m = 0.2;
  double gate_rotation_rad = 0.35;
  // How long the stamps of the frames taken are remembered to recognise a re-delivery [s]:
  // the FireWire driver's duplicates are "up to as old as one second" (§5.2.3).
  double stale_memory_s = 2.0;
  // Fewest corners and largest PnP reprojection RMS [px] a detection needs to be used.
  int min_corners = 4;
  double max_pnp_rms_px = 2.0;
  // Surveyed poses from markers.yaml are used (false: every marker is estimated, marker SLAM).
  bool use_surveyed_poses = true;
  // Online calibration: estimate T_b_c and td (false: held at calibration.yaml's values).
  bool estimate_extrinsic = true;
  bool estimate_td = true;
  // Prior about the starting calibration when calibration.yaml's sigma map states none [m,
  // rad, s]: a rough guess of the mount (a few cm, a few degrees) and of the latency.
  double extrinsic_position_sigma_m = 0.03;
  double extrinsic_rotation_sigma_rad = 0.07;
  double td_sigma_s = 0.05;
  // Excitation test every this many nodes (0: never hold, always estimate; the default, the
  // window's length, makes the windows tested disjoint so their information adds), and the
  // 1σ the windows of the last excitation_horizon_s must resolve in every direction of T_b_c
  // [m, rad] and of td [s] for the block to be estimated. Synthetic sway (camera_front_end_test:
  // ±0.08 rad roll and pitch, ±0.25 rad yaw, legs/IMU at 1 mm and 1 mrad per node) resolves
  // T_b_c's weakest direction to 2-6 cm and td to 1.4-4.5 ms per 1-s window; standing, to
  // 2 m and 16-25 ms: the bounds sit between, with a factor 3 or more to either side.
  // The window must also have moved (between its oldest and newest node) by at least
  // excitation_min_rotation_rad or excitation_min_translation_m: the information is computed
  // at the estimate, and at rest the velocity it sees is estimation noise, which with a few
  // markers in view for seconds adds up to information on td that is not there (marker_walk
  // standing 20 s with three markers in view: td was "resolved" to 5 ms and went 11 ms off).
  // The trot moves 0.1 m and turns 0.2 rad per 1-s window.
  double excitation_min_rotation_rad = 0.02;
  double excitation_min_translation_m = 0.02;
  int excitation_every_nodes = 10;
  double excitation_horizon_s = 3.0;
  double excitation_position_sigma_m = 0.05;
  double excitation_rotation_sigma_rad = 0.05;
  double excitation_td_sigma_s = 0.005;
  // Calibration covariance (StaticBlockCovariance, ceres::Covariance on the window) every
  // this many nodes (0: only at the end): ~10 ms each, a quarter of the run at every 10.
  int covariance_every_nodes = 0;

  template <typename Visitor>
  void VisitFields(Visitor& v) {
    v.Field("enabled", enabled, "use the camera's marker detections");
    v.Field("corner_sigma_px", corner_sigma_px,
            "1 sigma of a detected corner [px] (added to the detector's)");
    v.Field("use_detector_covariance", use_detector_covariance,
            "add the detector's covariance of each corner to corner_sigma_px");
    v.Field("loss_scale", loss_scale, "Cauchy loss per image at this many sigma per corner");
    v.Field("gate_position_m", gate_position_m, "PnP pose gate against the prediction [m]");
    v.Field("gate_rotation_rad", gate_rotation_rad, "PnP pose gate against the prediction [rad]");
    v.Field("stale_memory_s", stale_memory_s,
            "stamps taken are remembered this long to spot re-deliveries [s]");
    v.Field("min_corners", min_corners, "fewest corners of a usable detection");
    v.Field("max_pnp_rms_px", max_pnp_rms_px, "largest PnP reprojection RMS of a usable detection [px]");
    v.Field("use_surveyed_poses", use_surveyed_poses,
            "use markers.yaml's surveyed poses (false: marker SLAM)");
    v.Field("estimate_extrinsic", estimate_extrinsic, "estimate T_b_c online");
    v.Field("estimate_td", estimate_td, "estimate td online");
    v.Field("extrinsic_position_sigma_m", extrinsic_position_sigma_m,
            "prior on the starting T_b_c when calibration.yaml states no sigma [m]");
    v.Field("extrinsic_rotation_sigma_rad", extrinsic_rotation_sigma_rad,
            "prior on the starting T_b_c when calibration.yaml states no sigma [rad]");
    v.Field("td_sigma_s", td_sigma_s, "prior on the starting td when calibration.yaml states no sigma [s]");
    v.Field("excitation_every_nodes", excitation_every_nodes,
            "excitation test every this many nodes (0: never hold)");
    v.Field("excitation_min_rotation_rad", excitation_min_rotation_rad,
            "least rotation across the window for the calibration to be estimated [rad]");
    v.Field("excitation_min_translation_m", excitation_min_translation_m,
            "least translation across the window for the calibration to be estimated [m]");
    v.Field("excitation_horizon_s", excitation_horizon_s,
            "the excitation test adds the windows of this long [s]");
    v.Field("excitation_position_sigma_m", excitation_position_sigma_m,
            "T_b_c translation the window must resolve to be estimated [m]");
    v.Field("excitation_rotation_sigma_rad", excitation_rotation_sigma_rad,
            "T_b_c rotation the window must resolve to be estimated [rad]");
    v.Field("excitation_td_sigma_s", excitation_td_sigma_s, "td the window must resolve to be estimated [s]");
    v.Field("covariance_every_nodes", covariance_every_nodes,
            "calibration covariance every this many nodes (0: at the end only)");
  }

  bool IsValid(std::string* error) const;
};

class CameraFrontEnd {
 public:
  struct Health {
    size_t frames = 0;        // delivered
    size_t stale = 0;         // re-delivered old frames (or older than stale_memory_s), dropped
    size_t out_of_order = 0;  // new frames older than the newest taken: used
    size_t unreadable = 0;    // the image could not be read
    size_t too_late = 0;      // true time already older than the window
    size_t frames_with_markers = 0;
    size_t detections = 0;    // every detection of a marker in the map's families
    size_t unknown_ids = 0;   // detections of markers the map does not list (with a surveyed map)
    size_t rejected_pnp = 0;  // too few corners or a PnP failure
    size_t gated = 0;         // far from the prediction
    size_t observations = 0;  // factors added
    size_t markers_initialised = 0;
    size_t uncorrected = 0;         // observations without the IMU's motion inside the bracket
    double detection_time_s = 0.0;  // total wall time of image read + detection
    size_t frames_detected = 0;     // frames read and detected here (not handed detections)
    size_t excitation_tests = 0;
    size_t extrinsic_held_tests = 0;     // tests that held T_b_c entirely
    size_t extrinsic_partial_tests = 0;  // tests that held some of its directions
    size_t td_held_tests = 0;
  };

  explicit CameraFrontEnd(const CameraFrontEndOptions& options = {});
  CameraFrontEnd(const CameraFrontEnd&) = delete;
  CameraFrontEnd& operator=(const CameraFrontEnd&) = delete;

  bool enabled() const { return options_.enabled; }
  // Reads the camera, the starting calibration, the markers and the image source from the
  // setup. Throws std::invalid_argument when enabled without a camera calibration, an image
  // source or a marker library (naming which). Notes go to *health (must outlive this).
  void Initialize(const EstimatorSetup& setup, EstimatorHealth* health);
  // Registers the calibration, intrinsics and surveyed markers with a new smoother (after its
  // Initialize), with the calibration's prior.
  void Start(SlidingWindowSmoother* smoother);

  // The body's motion between nodes (ImuFrontEnd::MotionSince through the window's node at
  // t_a): with it an image's pose follows the IMU inside its bracket instead of the chord
  // between the two nodes (TargetPointsMeasurement's correction). Unset: the chord.
  using MotionModel =
      std::function<std::optional<std::vector<Rigid3d>>(int64_t t_a_ns, const std::vector<int64_t>& times)>;
  void SetMotionModel(MotionModel motion) { motion_ = std::move(motion); }

  // A frame as delivered: the stale check, the image read and the detection. The
  // observation waits for the window.
  void AddFrame(const CameraFrame& frame);
  // The same after detection elsewhere (a detector process, a test): the markers found in
  // the image stamped t_stamp_ns. `source` names the image in notes.
  void AddDetections(int64_t t_stamp_ns, std::vector<MarkerDetection> detections, const std::string& source);
  // After a node is added (before the solve): waiting frames the window now brackets become
  // residuals.
  void ObserveWindow(SlidingWindowSmoother* smoother);
  // After the solve: the excitation test (which blocks the next solves hold) and, every
  // covariance_every_nodes, the calibration's covariance.
  void AfterSolve(int64_t t_ns, SlidingWindowSmoother* smoother);
  // Before a batch solve: the excitation test's holds are lifted (the whole run decides).
  void ReleaseHolds(SlidingWindowSmoother* smoother);
  // At the end: the final calibration and marker covariances.
  void Finish(int64_t t_ns, SlidingWindowSmoother* smoother);

  const Health& health() const { return run_.health; }
  const std::vector<CameraCalibrationEstimate>& calibrations() const { return run_.calibrations; }
  const std::vector<MarkerEstimate>& markers() const { return run_.marker_estimates; }
  CameraCalibrationEstimate CurrentCalibration(int64_t t_ns) const;
  // True times of the images with at least one observation (recorded unless the estimator
  // keeps no history: record_history).
  const std::vector<int64_t>& observation_times() const { return run_.observation_times; }
  void set_record_history(bool record) { record_history_ = record; }
  // Per-frame detection wall times [s] (image read included).
  const std::vector<double>& detection_times_s() const { return run_.detection_times_s; }

 private:
  struct Landmark {
    std::string family;
    int id = -1;
    std::array<double, kPoseSize> pose{};  // T_w_m
    bool surveyed = false;
    size_t observations = 0;
  };
  struct PendingFrame {
    int64_t t_stamp_ns = 0;
    std::vector<MarkerDetection> detections;
  };
  // Counts the frame; true (noted, dropped) when its stamp is one already taken, or older
  // than the stamps remembered. A new stamp older than the newest is counted out of order.
  bool IsStale(int64_t t_stamp_ns, const std::string& source);
  void Queue(int64_t t_stamp_ns, std::vector<MarkerDetection> detections);
  void Observe(const PendingFrame& frame, SlidingWindowSmoother* smoother);
  Landmark* FindLandmark(const std::string& family, int id);
  const ceres::LossFunction* LossFor(int num_residuals);
  void RecordCalibration(int64_t t_ns, SlidingWindowSmoother* smoother, bool with_covariance);
  void Note(const std::string& note) {
    if (health_note_) health_note_->Note(note);
  }

  CameraFrontEndOptions options_;
  EstimatorHealth* health_note_ = nullptr;
  std::function<cv::Mat(const CameraFrame&)> load_image_;
  std::function<std::vector<MarkerDetection>(const CameraFrame&)> frame_detections_;
  MotionModel motion_;
  // Sets m's correction from the motion model for an image at t_true in `bracket`.
  void CorrectInsideBracket(const SlidingWindowSmoother::PoseBracket& bracket, int64_t t_true,
                            TargetPointsMeasurement* m);
  std::vector<std::unique_ptr<MarkerDetector>> detectors_;
  std::optional<MarkerMap> map_;
  PinholeRadtand camera_;
  // Static blocks (owned here, registered with the smoother).
  std::array<double, kPoseSize> T_b_c_{};
  double td_s_ = 0.0;
  Rigid3d T_b_c_start_;
  double td_start_s_ = 0.0;
  Eigen::Matrix<double, 6, 1> extrinsic_sigma_ = Eigen::Matrix<double, 6, 1>::Zero();
  double td_sigma_s_ = 0.0;
  PoseManifold pose_manifold_;
  std::map<int, std::unique_ptr<ceres::LossFunction>> losses_;
  bool record_history_ = true;
  // What one run accumulates; Initialize starts a new one.
  struct Run {
    Health health;
    std::deque<std::unique_ptr<Landmark>> landmarks;  // stable addresses
    std::deque<PendingFrame> pending;
    std::set<int64_t> taken_stamps;  // the last stale_memory_s of them
    int nodes_since_test = 0;
    std::deque<std::pair<int64_t, Eigen::MatrixXd>> recent_information;  // per tested window
    int nodes_since_covariance = 0;
    bool extrinsic_held = false;
    int extrinsic_held_directions = 0;  // of T_b_c's 6, held by hold_factor
    int64_t hold_factor = -1;           // the smoother's id of the partial hold, -1: none
    bool td_held = false;
    std::vector<CameraCalibrationEstimate> calibrations;
    int64_t last_kept_calibration_ns = 0;
    bool newest_slot = false;  // calibrations.back() is the newest, not a kept entry
    std::vector<MarkerEstimate> marker_estimates;
    std::vector<double> detection_times_s;
    std::vector<int64_t> observation_times;
  };
  Run run_;
};

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_CAMERA_FRONT_END_H_
