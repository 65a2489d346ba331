// The "markers" scene of the marker_walk scenario: a closed course (a stadium: two straights
// joined by half circles, walked counter-clockwise from the origin along +x) with boxes
// carrying coloured-band markers (§5.4.1) outside it, on the first third of the course and
// just before the start, so that the body camera sees markers while it sets off, then walks
// for a long stretch with none in view, and sees the first marker again as it comes round.
//
//   box 0  outside the first bend, ahead of the robot along the first straight, one corner
//          towards it: a marker on each of the two faces either side of that corner (ids 0
//          and 1), seen from the start on and again when the robot comes round the loop;
//   box 1  further round the outside of the first bend, its marked face towards the robot in
//          the bend (id 2);
//   box 2  outside the last bend, one corner towards the robot in the bend (ids 3 and 4),
//          seen just before the lap closes.
//   duplicate (optional) a box beside the second straight with a second print
//          of marker 0 facing the robot as it comes along: a physical copy with the same id,
//          in no map, seen once, that a front end's gating must reject.
//   distractors  saturated ground patches in the band colours along the stretch without
//          markers (MarkerCourseDistractors).
//
// The marker frame M is that of vision/color_band_marker.h (x along the row, y up, z out of
// the face), which is also the plate frame of MakeColorBandPlate. With marker_kind an
// AprilTag family the faces carry tags of the same ids instead (vision/apriltag_detector.h's
// frame, the same convention), and the maps name the family and the tag size.
#ifndef FREEDOG_DATASETS_SIM_MARKER_COURSE_H_
#define FREEDOG_DATASETS_SIM_MARKER_COURSE_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "datasets/marker_map.h"
#include "datasets/sim/marker_scenario.h"
#include "datasets/sim/render/render_scene.h"
#include "datasets/sim/sim_scene.h"
#include "kinematics/rigid_transform.h"
#include "vision/camera_model.h"

namespace freedog {

// Length of one lap of the course [m].
double MarkerCoursePerimeter(const SimSceneOptions& options);
// The course point at arc length s (taken modulo the perimeter) and its heading [rad].
Eigen::Vector2d MarkerCoursePoint(const SimSceneOptions& options, double s, double* heading = nullptr);
// The course's centre polyline for steering: `laps` laps from the start, straights as single
// segments, bends cut into chords of at most 4 cm.
std::vector<Eigen::Vector2d> MarkerCoursePoints(const SimSceneOptions& options, double laps);

// One printed marker: which library marker, where it is, on which box.
struct PlacedMarker {
  int id = -1;
  Rigid3d T_w_m;
  int box = -1;            // index into MarkerCourse::boxes
  bool duplicate = false;  // the distractor copy (in no map)
};

struct MarkerCourse {
  // "color_band" or the AprilTag family printed (SimSceneOptions::marker_kind).
  std::string kind = "color_band";
  double tag_size_m = 0.0;  // the tags' detection-square side [m] (tags only)
  // The coloured-band markers printed (ids 0.., band sizes from the options), T_marker_object
  // identity; with tags the same ids, their bands unused.
  ColorBandMarkerLibrary library;
  std::vector<RenderBox> boxes;
  std::vector<PlacedMarker> markers;  // the mapped ones first, the duplicate (if any) last
  std::vector<RenderPlate> plates;    // parallel to `markers`
};

// The layout; a deterministic function of the options (no draw).
MarkerCourse MakeMarkerCourse(const SimSceneOptions& options);

// truth/markers.yaml: the library (or the AprilTag family and size) and every mapped
// marker's true pose (sigmas 0); the duplicate print is not a landmark (it shares marker 0's id).
MarkerMap TrueMarkerMap(const MarkerCourse& course);
// markers.yaml: the library and the poses as surveyed: the truth perturbed by a draw from
// the seed's "marker_survey" stream, translation by N(0, position_sigma) per axis of W and
// rotation by Exp(delta) R_w_m with delta ~ N(0, rotation_sigma) per axis of W; the sigmas
// are stated in the file.
MarkerMap SurveyedMarkerMap(const MarkerCourse& course, uint64_t seed, double position_sigma_m = 5e-4,
                            double rotation_sigma_rad = 2e-3);

// What the camera at T_w_c sees of each placed marker (parallel to course.markers), with the
// visibility rules of MarkerBoxesOptions (corners `margin_px` inside the image, unoccluded by
// the boxes, facing the camera within `max_view_angle`).
std::vector<MarkerTruth> MarkerCourseTruths(const MarkerCourse& course, const PinholeRadtand& camera,
                                            int image_width, int image_height, const Rigid3d& T_w_c,
                                            double margin_px = 3.0, double max_view_angle = 1.05);

// Saturated red, green and blue ground patches (3-12 cm polygons, the band colours) along the
// stretch without markers, beside and on the course: colour-detector distractors, placed
// from the seed's "marker_distractors" stream.
std::vector<RenderGroundPatch> MarkerCourseDistractors(const SimSceneOptions& options, uint64_t seed);

// The smallest distance [m] from a box's footprint to the course's centre line.
double BoxClearance(const RenderBox& box, const SimSceneOptions& options);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_MARKER_COURSE_H_
