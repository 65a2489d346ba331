#ifndef FREEDOG_DATASETS_SIM_SIM_SCENE_H_
#define FREEDOG_DATASETS_SIM_SIM_SCENE_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "datasets/sim/render/render_scene.h"
#include "kinematics/rigid_transform.h"

namespace freedog {

// What the simulated camera looks at, per scenario (render_scene.h draws it):
//   "ground"      the textured ground alone (odometry walks);
//   "chessboard"  the ground and a chessboard on a stand in front of the robot, square to
//                 the camera's optical axis at the start (§5.2.3 latency sway, §5.2.2
//                 extrinsic wiggle in front of a mocap-tracked rig);
//   "obstacles"   coloured no-step patches painted on the ground ahead (§5.3);
//   "line"        a painted line to follow: straight, a left arc, straight (§3.3);
//   "markers"     boxes carrying coloured-band markers beside a closed course (a stadium
//                 walked counter-clockwise from the origin along +x; marker_course.h).
// The layout is a deterministic function of these options, the camera pose at the start
// and the seed (patch placement draws from the seed's "scene" stream).
struct SimSceneOptions {
  std::string kind = "ground";

  // Chessboard: inner corners, square size [m], distance of the board centre from the
  // camera along its optical axis at the start [m] (the board is lifted if its lower edge
  // would touch the ground). 9x6 corners of 30 mm squares span about 350 px of a 640-px
  // image at 0.45 m ("a large chessboard", §5.2.3).
  int board_cols = 9;
  int board_rows = 6;
  double board_square_m = 0.03;
  double board_distance_m = 0.45;

  // No-step patches: how many, placed with their centres in x in [patch_start_m,
  // patch_start_m + patch_field_length_m] and |y| <= patch_half_width_m, rectangles with
  // sides in [patch_min_size_m, patch_max_size_m] turned by a random angle.
  int num_patches = 6;
  double patch_start_m = 0.35;
  double patch_field_length_m = 1.0;
  double patch_half_width_m = 0.25;
  double patch_min_size_m = 0.05;
  double patch_max_size_m = 0.14;

  // Painted line: starts line_behind_m behind the start, runs straight to line_straight_m,
  // turns left on an arc of line_turn_radius_m through line_turn_angle_rad, then runs
  // straight for line_exit_m [m]; width line_width_m.
  double line_behind_m = 0.2;
  double line_straight_m = 0.4;
  double line_turn_radius_m = 0.8;
  double line_turn_angle_rad = 0.8;
  double line_exit_m = 0.6;
  double line_width_m = 0.025;

  // Marker course: straights of course_straight_m joined by half circles of course_radius_m
  // (4.51 m a lap); marker_boxes boxes (1..3) of marker_box_size_m square and
  // marker_box_height_m tall, their footprints marker_clearance_m (>= 0.25) outside the
  // centre line; bands marker_band_width_m x marker_band_height_m with gaps of one band
  // width (the 3 x 9 cm of the marker_boxes library). marker_duplicate adds a second print of
  // marker 0 on a box of its own, in no map (a wrong-association distractor).
  // marker_distractors: saturated ground patches (colour-detector distractors).
  double course_straight_m = 1.0;
  double course_radius_m = 0.4;
  int marker_boxes = 3;
  double marker_box_size_m = 0.24;
  double marker_box_height_m = 0.16;
  double marker_clearance_m = 0.3;
  double marker_band_width_m = 0.03;
  double marker_band_height_m = 0.09;
  bool marker_duplicate = false;
  // Saturated ground patches in the band colours along the stretch without markers.
  int marker_distractors = 4;
  // What is printed on the faces: "color_band" (the bands above) or an AprilTag family
  // ("tag36h11", "tagStandard41h12", ids 0..), tags of marker_tag_size_m (the detection
  // square's side, vision/apriltag_detector.h) with a white margin of a fifth of it.
  std::string marker_kind = "color_band";
  double marker_tag_size_m = 0.09;

  bool IsValid(std::string* error) const;
};

// The scene. T_w_c0: the camera pose at the start (places the chessboard).
RenderScene MakeSimScene(const SimSceneOptions& options, const Rigid3d& T_w_c0, uint64_t seed);

// The chessboard's pose T_w_board (board frame of RenderChessboard: origin at the first
// inner corner, x along a row, z the normal) for kind "chessboard".
Rigid3d ChessboardStandPose(const SimSceneOptions& options, const Rigid3d& T_w_c0);

// The painted line's centre polyline in W (x-y): one segment per straight part, chords of at
// most 4 cm along the arc.
std::vector<Eigen::Vector2d> LineCoursePoints(const SimSceneOptions& options);

// The polyline steering "line" follows: the painted line (kind "line") or `laps` laps of the
// marker course (kind "markers"); empty for other kinds.
std::vector<Eigen::Vector2d> SteeringCoursePoints(const SimSceneOptions& options, double laps = 2.0);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_SIM_SCENE_H_
