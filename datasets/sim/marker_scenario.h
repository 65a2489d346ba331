// The marker_boxes scenario (§5.4.2, Fig. 5.9): box obstacles on the ground, each with
// coloured-band markers (§5.4.1) on three of its side faces, seen by the body camera from
// varied poses under varied lighting, exposure gain and white balance; saturated coloured
// patches on the ground act as distractors. Every frame carries the truth the detector is
// scored against: each marker's pose in the camera, its projected corners and whether it is
// fully visible (all corners in the image, unoccluded, facing the camera).
#ifndef FREEDOG_DATASETS_SIM_MARKER_SCENARIO_H_
#define FREEDOG_DATASETS_SIM_MARKER_SCENARIO_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "datasets/dataset.h"
#include "datasets/sim/render/camera_renderer.h"
#include "datasets/sim/render/render_scene.h"
#include "kinematics/rigid_transform.h"
#include "vision/camera_model.h"
#include "vision/color_band_marker.h"

namespace freedog {

// Printed band colours (BGR, before shading): saturated but not pure primaries, like ink.
Eigen::Vector3d BandColorBgr(BandColor color);

// Nine 3-band markers, one per colour order up to reversal (CanonicalColorOrders(3)), ids
// 0..8; bands 3 x 9 cm with 3 cm gaps (a 15 x 9 cm row). T_marker_object is left identity
// here; MarkerBoxesScenario sets it to the box each marker is glued on.
ColorBandMarkerLibrary DefaultMarkerBoxesLibrary();

// The printed plate of a marker: white paper `margin` beyond the bands on every side.
RenderPlate MakeColorBandPlate(const ColorBandMarker& marker, const Rigid3d& T_w_marker,
                               double margin = 0.01);

// A printed cell pattern (an AprilTag from vision/apriltag_detector.h's AprilTagCells: CV_8UC1,
// 0 black, 255 white, row 0 on top) of square cells of `cell_size` [m], centred on the plate
// with `margin` of white around it; plate frame = marker frame (x right, y up, z out).
RenderPlate MakeCellPatternPlate(const cv::Mat& cells, double cell_size, const Rigid3d& T_w_plate,
                                 double margin = 0.0);

struct MarkerBoxesOptions {
  uint64_t seed = 1;
  int num_frames = 500;
  double frame_period_s = 1.0 / 15.0;  // the USB camera's 15 fps (§5.2.3)

  PinholeRadtand camera;  // default: DefaultChessboardScenarioCamera() (set by the constructor)
  CameraRendererOptions renderer;

  // Three boxes on a ring around the origin, marked faces pointing outward and sideways.
  int num_boxes = 3;                                               // 1..3 (9 markers in the library)
  Eigen::Vector3d box_size = Eigen::Vector3d(0.24, 0.24, 0.16);    // [m]
  double ring_radius = 0.35;                                       // [m]
  Eigen::Vector3d box_color_bgr = Eigen::Vector3d(120, 130, 140);  // neutral grey-beige

  // Camera poses: aimed near a target marker (cycling through all), from this distance range,
  // within max_view_angle of its normal, elevated by [min, max]_elevation, with the aim point
  // jittered by up to max_aim_offset [m] and the camera rolled by up to max_roll.
  double min_distance = 0.35, max_distance = 1.6;    // [m]
  double max_view_angle = 0.9;                       // [rad]
  double min_elevation = 0.08, max_elevation = 0.8;  // [rad]
  double max_aim_offset = 0.08;                      // [m]
  double max_roll = 0.3;                             // [rad]

  // Lighting and sensor, drawn per frame: gain uniform in [min_gain, max_gain], each
  // white-balance channel gain in [1 - wb_jitter, 1 + wb_jitter], ambient share in
  // [min_ambient, max_ambient], light elevation in [0.5, 1.4] rad at a random azimuth.
  double min_gain = 0.6, max_gain = 1.5;
  double white_balance_jitter = 0.15;
  double min_ambient = 0.5, max_ambient = 0.8;
  double noise_sigma = 1.5;

  // Saturated red/green/blue ground patches (3-12 cm polygons) within 1.5 m.
  int num_distractors = 6;

  // A marker counts as fully visible when its corners are at least this far inside the
  // image [px] and it faces the camera within max_counted_view_angle [rad].
  double visibility_margin_px = 3.0;
  double max_counted_view_angle = 1.05;  // 60 degrees

  MarkerBoxesOptions();
  bool IsValid(std::string* error) const;
};

// Truth of one marker in one frame.
struct MarkerTruth {
  int id = -1;
  Rigid3d T_c_marker;
  std::vector<cv::Point2f> corners;  // projected corners (ColorBandMarker::Corners(), a tag's 4) [px]
  bool in_front = false;             // all corners in front of the camera
  bool fully_visible = false;        // see MarkerBoxesOptions
  bool any_corner_in_image = false;
  double height_px = 0.0;   // shortest projected band height (tag side) [px]
  double view_angle = 0.0;  // between the marker normal and the ray to it [rad]
};

// Truth of each marker (markers[i] printed at T_w_markers[i]) seen by `camera` (an image of
// image_width x image_height) at T_w_c: fully visible when its corners are margin_px inside
// the image, no segment from the camera to a corner passes through one of `boxes`, and it
// faces the camera within max_view_angle [rad].
std::vector<MarkerTruth> ComputeMarkerTruths(const std::vector<ColorBandMarker>& markers,
                                             const std::vector<Rigid3d>& T_w_markers,
                                             const std::vector<RenderBox>& boxes,
                                             const PinholeRadtand& camera, int image_width, int image_height,
                                             double margin_px, double max_view_angle, const Rigid3d& T_w_c);
// The same for any planar markers: marker i has id ids[i] and corners corners_m[i] in its
// frame, four per quadrilateral (a band, a tag's square), height_px the shortest projected
// side of any of them.
std::vector<MarkerTruth> ComputeMarkerTruths(const std::vector<int>& ids,
                                             const std::vector<std::vector<Eigen::Vector3d>>& corners_m,
                                             const std::vector<Rigid3d>& T_w_markers,
                                             const std::vector<RenderBox>& boxes,
                                             const PinholeRadtand& camera, int image_width, int image_height,
                                             double margin_px, double max_view_angle, const Rigid3d& T_w_c);

struct MarkerBoxesFrame {
  int index = 0;
  int64_t t_ns = 0;
  Rigid3d T_w_c;
  PhotometricOptions photometric;
  std::vector<MarkerTruth> markers;
  cv::Mat image;  // CV_8UC3, empty from FrameTruth()
};

class MarkerBoxesScenario {
 public:
  // Throws std::invalid_argument for invalid options.
  explicit MarkerBoxesScenario(const MarkerBoxesOptions& options = {});

  const MarkerBoxesOptions& options() const { return options_; }
  // The library with T_marker_object set to each marker's box (object frame = box frame).
  const ColorBandMarkerLibrary& library() const { return library_; }
  // Where each library marker is (parallel to library().markers).
  const std::vector<Rigid3d>& T_w_markers() const { return T_w_markers_; }
  const std::vector<RenderBox>& boxes() const { return scene_.boxes; }
  int num_frames() const { return options_.num_frames; }

  // Frame i (deterministic per seed and index, independent of other frames).
  MarkerBoxesFrame FrameTruth(int index) const;
  MarkerBoxesFrame Frame(int index) const;
  // Truth and image for a given camera pose and lighting (the scene of frame `index`).
  MarkerBoxesFrame RenderAt(const Rigid3d& T_w_c, int index, bool render = true) const;
  // The scene with the lighting of frame `index`.
  RenderScene SceneForFrame(int index) const;
  // Truth of every marker seen from T_w_c.
  std::vector<MarkerTruth> MarkerTruths(const Rigid3d& T_w_c) const;

  // The dataset: dataset.yaml (scenario "marker_boxes"), joints.csv (zero angles), mocap.csv
  // ("body", computed from the camera pose and the robot's T_b_c, and "box<k>"), cam0/ frames,
  // calibration.yaml and truth/calibration.yaml with the true camera. With a `frame_dir`
  // (an existing folder) each image is written there as a PNG when rendered and
  // FrameImage::source_png points at it (memory stays flat on long runs); otherwise the
  // images stay in memory.
  Dataset MakeDataset(const std::string& frame_dir = "") const;

 private:
  MarkerBoxesOptions options_;
  ColorBandMarkerLibrary library_;
  std::vector<Rigid3d> T_w_markers_;
  RenderScene scene_;
  CameraRenderer renderer_;
};

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_MARKER_SCENARIO_H_
