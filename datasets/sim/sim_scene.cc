#include "datasets/sim/sim_scene.h"

#include <algorithm>
#include <cmath>

#include "datasets/random_stream.h"
#include "datasets/sim/marker_course.h"
#include "vision/apriltag_detector.h"

namespace freedog {

bool SimSceneOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "SimSceneOptions: " + what;
    return false;
  };
  if (kind != "ground" && kind != "chessboard" && kind != "obstacles" && kind != "line" && kind != "markers")
    return fail("scene must be ground, chessboard, obstacles, line or markers, not '" + kind + "'");
  if (board_cols < 2 || board_rows < 2 || !(board_square_m > 0.0) || !(board_distance_m > 0.05))
    return fail("chessboard needs >= 2x2 corners, a positive square and distance > 5 cm");
  if (num_patches < 0 || num_patches > 100 || !(patch_field_length_m >= 0.0) ||
      !(patch_half_width_m >= 0.0) || !(patch_min_size_m > 0.0) || !(patch_max_size_m >= patch_min_size_m))
    return fail("patches: count in [0, 100], sizes 0 < min <= max, field extents >= 0");
  if (!(line_behind_m >= 0.0) || !(line_straight_m >= 0.0) || !(line_turn_radius_m > 0.0) ||
      !std::isfinite(line_turn_angle_rad) || std::abs(line_turn_angle_rad) > 2.0 * M_PI ||
      !(line_exit_m >= 0.0) || !(line_width_m > 0.0))
    return fail("line: lengths >= 0, radius and width > 0, |turn| <= 2 pi");
  if (!(course_straight_m >= 0.0 && course_straight_m <= 20.0) ||
      !(course_radius_m >= 0.2 && course_radius_m <= 10.0))
    return fail("marker course: straight in [0, 20] m, radius in [0.2, 10] m");
  if (marker_boxes < 1 || marker_boxes > 3) return fail("marker_boxes must be in [1, 3]");
  if (marker_distractors < 0 || marker_distractors > 100)
    return fail("marker_distractors must be in [0, 100]");
  if (!(marker_clearance_m >= 0.25) || !(marker_box_size_m > 0.0) || !(marker_box_height_m > 0.0))
    return fail("marker boxes: clearance >= 0.25 m, positive sizes");
  if (!(marker_band_width_m > 0.0) || !(marker_band_height_m > 0.0))
    return fail("marker bands: positive sizes");
  if (marker_kind != "color_band") {
    const std::optional<AprilTagFamily> family = AprilTagFamilyFromName(marker_kind);
    if (!family)
      return fail("marker_kind must be color_band, tag36h11 or tagStandard41h12, not '" + marker_kind + "'");
    // The printed pattern (the family's full width) and the white margin of marker_course.cc.
    const double side =
        marker_tag_size_m *
        (AprilTagCells(*family, 0).cols / static_cast<double>(AprilTagBorderWidthCells(*family)) + 0.4);
    if (!(marker_tag_size_m > 0.0) || !(side <= std::min(marker_box_size_m, marker_box_height_m)))
      return fail("marker_tag_size: the printed tag (" + std::to_string(side) +
                  " m with its margin) must fit on a box face");
  }
  // The plate (5 band widths and the band height, 1 cm of paper around) fits on a face.
  if (5.0 * marker_band_width_m + 0.02 > marker_box_size_m ||
      marker_band_height_m + 0.02 > marker_box_height_m)
    return fail("marker plates (5 band widths + 2 cm by band height + 2 cm) must fit on a box face");
  return true;
}

Rigid3d ChessboardStandPose(const SimSceneOptions& o, const Rigid3d& T_w_c0) {
  // Board axes = camera axes (x right, y down, z forward): square to the optical axis, the
  // corners in OpenCV's row order as the camera sees them.
  const Eigen::Matrix3d R_w_c = T_w_c0.Rotation();
  const Eigen::Vector3d centre_w = T_w_c0.t + o.board_distance_m * R_w_c.col(2);
  const Eigen::Vector3d half_extent_board(0.5 * (o.board_cols - 1) * o.board_square_m,
                                          0.5 * (o.board_rows - 1) * o.board_square_m, 0.0);
  Eigen::Vector3d origin_w = centre_w - R_w_c * half_extent_board;
  // The camera looks down at the ground, so a board square to its axis leans back; lift it
  // along its own "up" (-y) until its lower border clears the ground by 2 cm (the stand).
  const double border = o.board_square_m;  // MakeSimScene's white margin
  // The squares span y in [-s, rows s] of the board frame, the border adds its width.
  const Eigen::Vector3d lowest_w =
      origin_w + R_w_c * Eigen::Vector3d(0.0, o.board_rows * o.board_square_m + border, 0.0);
  const double up = -R_w_c.col(1).z();  // height gained per metre along -y
  const double lack = 0.02 - lowest_w.z();
  if (lack > 0.0 && up > 1e-6) origin_w -= R_w_c.col(1) * (lack / up);
  return Rigid3d(T_w_c0.q, origin_w);
}

std::vector<Eigen::Vector2d> LineCoursePoints(const SimSceneOptions& o) {
  // Straight parts are single segments and the arc is cut into chords of at most 4 cm
  // (0.25 mm from the arc at 0.8 m radius): the renderer measures every ground point's
  // distance to every segment, so few segments keep the line cheap to draw.
  std::vector<Eigen::Vector2d> points = {Eigen::Vector2d(-o.line_behind_m, 0.0),
                                         Eigen::Vector2d(o.line_straight_m, 0.0)};
  // Arc about (line_straight, +-R); the sign of the angle picks the side (+ = left).
  const double sign = o.line_turn_angle_rad >= 0.0 ? 1.0 : -1.0;
  const Eigen::Vector2d centre(o.line_straight_m, sign * o.line_turn_radius_m);
  const double arc = std::abs(o.line_turn_angle_rad) * o.line_turn_radius_m;
  const int n = static_cast<int>(std::ceil(arc / 0.04));
  for (int i = 1; i <= n; ++i) {
    const double theta = std::abs(o.line_turn_angle_rad) * i / n;
    points.push_back(centre +
                     o.line_turn_radius_m * Eigen::Vector2d(std::sin(theta), -sign * std::cos(theta)));
  }
  const Eigen::Vector2d heading(std::cos(o.line_turn_angle_rad), std::sin(o.line_turn_angle_rad));
  if (o.line_exit_m > 0.0) points.push_back(points.back() + o.line_exit_m * heading);
  return points;
}

std::vector<Eigen::Vector2d> SteeringCoursePoints(const SimSceneOptions& o, double laps) {
  if (o.kind == "line") return LineCoursePoints(o);
  if (o.kind == "markers") return MarkerCoursePoints(o, laps);
  return {};
}

RenderScene MakeSimScene(const SimSceneOptions& o, const Rigid3d& T_w_c0, uint64_t seed) {
  RenderScene scene;
  RandomStream rng(seed, "scene");
  scene.ground.noise_seed = seed + 1;
  if (o.kind == "chessboard") {
    RenderChessboard board;
    board.cols = o.board_cols;
    board.rows = o.board_rows;
    board.square_size = o.board_square_m;
    board.border = o.board_square_m;
    board.T_w_board = ChessboardStandPose(o, T_w_c0);
    scene.chessboards.push_back(board);
  } else if (o.kind == "obstacles") {
    // Saturated red, green and blue no-step patches (§5.3: "coloured patches"), easy to
    // segment by colour against the grey-brown ground.
    const Eigen::Vector3d colours[3] = {Eigen::Vector3d(40, 40, 200), Eigen::Vector3d(50, 170, 50),
                                        Eigen::Vector3d(190, 70, 40)};
    for (int i = 0; i < o.num_patches; ++i) {
      const Eigen::Vector2d centre(o.patch_start_m + rng.Uniform(0.0, 1.0) * o.patch_field_length_m,
                                   rng.Uniform(-1.0, 1.0) * o.patch_half_width_m);
      const double a = rng.Uniform(o.patch_min_size_m, o.patch_max_size_m) / 2.0;
      const double b = rng.Uniform(o.patch_min_size_m, o.patch_max_size_m) / 2.0;
      const double angle = rng.Uniform(0.0, M_PI);
      const Eigen::Vector2d u(std::cos(angle), std::sin(angle)), v(-std::sin(angle), std::cos(angle));
      RenderGroundPatch patch;
      patch.polygon_xy = {centre + a * u + b * v, centre - a * u + b * v, centre - a * u - b * v,
                          centre + a * u - b * v};
      patch.color_bgr = colours[i % 3];
      scene.patches.push_back(patch);
    }
  } else if (o.kind == "line") {
    RenderPaintedLine line;
    line.points_xy = LineCoursePoints(o);
    line.width = o.line_width_m;
    scene.lines.push_back(line);
  } else if (o.kind == "markers") {
    const MarkerCourse course = MakeMarkerCourse(o);
    scene.boxes = course.boxes;
    scene.plates = course.plates;
    scene.patches = MarkerCourseDistractors(o, seed);
  }
  return scene;
}

}  // namespace freedog
