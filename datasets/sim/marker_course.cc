#include "datasets/sim/marker_course.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "datasets/random_stream.h"
#include "kinematics/rotation.h"
#include "vision/apriltag_detector.h"

namespace freedog {
namespace {

Eigen::Vector2d RightNormal(double heading) { return Eigen::Vector2d(std::sin(heading), -std::cos(heading)); }

// Half extent of a box's footprint along the horizontal unit direction u.
double Support(const RenderBox& box, const Eigen::Vector2d& u) {
  const Eigen::Matrix3d R = box.T_w_box.Rotation();
  return 0.5 * box.size.x() * std::abs(R.col(0).head<2>().dot(u)) +
         0.5 * box.size.y() * std::abs(R.col(1).head<2>().dot(u));
}

// A box outside the course beside arc length s, turned so that its face normals (its +-x
// and +-y axes) are at `yaw` + k 90 degrees; pushed out until its footprint clears the
// centre line by options.marker_clearance_m.
RenderBox BoxBeside(const SimSceneOptions& o, double s, double yaw) {
  double heading = 0.0;
  const Eigen::Vector2d on_course = MarkerCoursePoint(o, s, &heading);
  const Eigen::Vector2d out = RightNormal(heading);  // counter-clockwise: outside is on the right
  RenderBox box;
  box.size = Eigen::Vector3d(o.marker_box_size_m, o.marker_box_size_m, o.marker_box_height_m);
  box.color_bgr = Eigen::Vector3d(120, 130, 140);  // neutral grey-beige, as marker_boxes
  box.T_w_box = Rigid3d(ExpSO3<double>(Eigen::Vector3d(0.0, 0.0, yaw)), Eigen::Vector3d::Zero());
  const double offset = o.marker_clearance_m + Support(box, out);
  const Eigen::Vector2d centre = on_course + offset * out;
  box.T_w_box.t = Eigen::Vector3d(centre.x(), centre.y(), 0.5 * o.marker_box_height_m);
  return box;
}

// The marker frame on the face of `box` whose outward normal is the box's x axis turned by
// `face` quarter turns about z: z along the normal, y up, centred on the face (1 mm proud).
Rigid3d FacePose(const RenderBox& box, int face) {
  const double a = 0.5 * M_PI * face;
  const Eigen::Vector3d n(std::cos(a), std::sin(a), 0.0);
  const Eigen::Vector3d y = Eigen::Vector3d::UnitZ(), z = n, x = y.cross(z);
  Eigen::Matrix3d R_box_m;
  R_box_m << x, y, z;
  const double half = 0.5 * std::abs(n.dot(box.size));
  Rigid3d T_w_m = box.T_w_box * Rigid3d(R_box_m, n * (half + 0.001));
  T_w_m.Normalize();
  return T_w_m;
}

double Heading(const Eigen::Vector2d& d) { return std::atan2(d.y(), d.x()); }

}  // namespace

double MarkerCoursePerimeter(const SimSceneOptions& o) {
  return 2.0 * o.course_straight_m + 2.0 * M_PI * o.course_radius_m;
}

Eigen::Vector2d MarkerCoursePoint(const SimSceneOptions& o, double s, double* heading) {
  const double L = o.course_straight_m, R = o.course_radius_m, arc = M_PI * R;
  const double perimeter = MarkerCoursePerimeter(o);
  s = std::fmod(s, perimeter);
  if (s < 0.0) s += perimeter;
  double h = 0.0;
  Eigen::Vector2d p;
  if (s < L) {  // first straight, along +x at y = 0
    p = Eigen::Vector2d(s, 0.0);
    h = 0.0;
  } else if (s < L + arc) {  // first bend about (L, R)
    const double phi = (s - L) / R;
    p = Eigen::Vector2d(L + R * std::sin(phi), R - R * std::cos(phi));
    h = phi;
  } else if (s < 2.0 * L + arc) {  // second straight, along -x at y = 2R
    p = Eigen::Vector2d(L - (s - L - arc), 2.0 * R);
    h = M_PI;
  } else {  // second bend about (0, R)
    const double phi = (s - 2.0 * L - arc) / R;
    p = Eigen::Vector2d(-R * std::sin(phi), R + R * std::cos(phi));
    h = M_PI + phi;
  }
  if (heading) *heading = h;
  return p;
}

std::vector<Eigen::Vector2d> MarkerCoursePoints(const SimSceneOptions& o, double laps) {
  // Straights are single segments and bends chords of at most 4 cm (0.5 mm from the arc at
  // 0.4 m radius), as LineCoursePoints: few segments keep the steering's search cheap.
  const double L = o.course_straight_m, arc = M_PI * o.course_radius_m;
  const int chords = std::max(1, static_cast<int>(std::ceil(arc / 0.04)));
  std::vector<double> lap_s = {0.0};
  for (int i = 1; i <= chords; ++i) lap_s.push_back(L + arc * i / chords);
  lap_s.push_back(2.0 * L + arc);
  for (int i = 1; i <= chords; ++i) lap_s.push_back(2.0 * L + arc + arc * i / chords);
  const double perimeter = MarkerCoursePerimeter(o), total = laps * perimeter;
  std::vector<Eigen::Vector2d> points;
  for (int lap = 0; lap * perimeter < total; ++lap) {
    for (size_t i = lap == 0 ? 0 : 1; i < lap_s.size(); ++i) {
      const double s = lap * perimeter + lap_s[i];
      if (s > total) {
        points.push_back(MarkerCoursePoint(o, total));
        return points;
      }
      // The lap's end is its start; MarkerCoursePoint(perimeter) would wrap to exactly that.
      points.push_back(MarkerCoursePoint(o, i + 1 == lap_s.size() ? 0.0 : lap_s[i]));
    }
  }
  return points;
}

MarkerCourse MakeMarkerCourse(const SimSceneOptions& o) {
  MarkerCourse course;
  const ColorBandMarkerLibrary nine = DefaultMarkerBoxesLibrary();  // the colour orders, ids 0..8
  auto marker = [&](int id) {
    ColorBandMarker m = nine.markers.at(id);
    for (ColorBand& b : m.bands) {
      b.width = o.marker_band_width_m;
      b.height = o.marker_band_height_m;
    }
    m.gap = o.marker_band_width_m;
    return m;
  };
  const double L = o.course_straight_m, R = o.course_radius_m, arc = M_PI * R;
  // Each box: where it stands (arc length), the course point it is turned towards, and
  // whether a corner (two marked faces, 45 degrees either side) or a face (one) looks there.
  struct Layout {
    double s_box, s_view;
    bool corner;
  };
  const Layout layouts[3] = {
      {L + 0.25 * arc, 0.4 * L, true},                    // box 0: outside the first bend, ahead at the start
      {L + 0.75 * arc, L + 0.35 * arc, false},            // box 1: outside the first bend, seen in it
      {2.0 * L + 1.75 * arc, 2.0 * L + 1.35 * arc, true}  // box 2: outside the last bend, seen in it
  };
  int next_id = 0;
  course.kind = o.marker_kind;
  const bool tags = o.marker_kind != "color_band";
  if (tags) course.tag_size_m = o.marker_tag_size_m;
  auto add_plate = [&](const ColorBandMarker& m, int box, int face, bool duplicate) {
    PlacedMarker placed;
    placed.id = m.id;
    placed.box = box;
    placed.T_w_m = FacePose(course.boxes[box], face);
    placed.duplicate = duplicate;
    course.markers.push_back(placed);
    if (tags) {
      // The pattern includes the family's outer white ring; a fifth of the side more of white.
      const AprilTagFamily family = *AprilTagFamilyFromName(o.marker_kind);  // checked by IsValid
      course.plates.push_back(MakeCellPatternPlate(AprilTagCells(family, m.id),
                                                   o.marker_tag_size_m / AprilTagBorderWidthCells(family),
                                                   placed.T_w_m, 0.2 * o.marker_tag_size_m));
    } else {
      course.plates.push_back(MakeColorBandPlate(m, placed.T_w_m));
    }
  };
  for (int k = 0; k < o.marker_boxes; ++k) {
    const Layout& l = layouts[k];
    // The box's +x face (or its +x/+y corner) looks at the view point. Two passes: the
    // direction depends on where the box ends up, which depends on its yaw through the
    // footprint's extent.
    double yaw = 0.0;
    RenderBox box;
    for (int pass = 0; pass < 3; ++pass) {
      box = BoxBeside(o, l.s_box, yaw);
      const Eigen::Vector2d to_view = MarkerCoursePoint(o, l.s_view) - box.T_w_box.t.head<2>();
      yaw = Heading(to_view) - (l.corner ? 0.25 * M_PI : 0.0);
    }
    course.boxes.push_back(box);
    const int b = static_cast<int>(course.boxes.size()) - 1;
    const ColorBandMarker first = marker(next_id++);
    course.library.markers.push_back(first);
    add_plate(first, b, 0, false);
    if (l.corner) {
      const ColorBandMarker second = marker(next_id++);
      course.library.markers.push_back(second);
      add_plate(second, b, 1, false);
    }
  }
  if (o.marker_duplicate) {
    // Beside the second straight, turned to the robot 0.8 m before it: seen once, as the
    // robot comes out of the first bend, where marker 0 cannot be in view, and early enough
    // to leave more than 10 s without any marker before box 2 comes into view.
    const double s_box = L + arc + 0.6 * L;
    double yaw = 0.0;
    RenderBox box;
    for (int pass = 0; pass < 3; ++pass) {
      box = BoxBeside(o, s_box, yaw);
      yaw = Heading(MarkerCoursePoint(o, s_box - 0.8) - box.T_w_box.t.head<2>());
    }
    course.boxes.push_back(box);
    add_plate(course.library.markers.front(), static_cast<int>(course.boxes.size()) - 1, 0, true);
  }
  return course;
}

MarkerMap TrueMarkerMap(const MarkerCourse& course) {
  MarkerMap map;
  if (course.kind == "color_band") {
    map.color_band_library = course.library;
  } else {
    map.apriltag_families = {course.kind};
    map.apriltag_size_m = course.tag_size_m;
  }
  for (const PlacedMarker& m : course.markers) {
    if (m.duplicate) continue;
    MapLandmark l;
    l.family = course.kind;
    l.id = m.id;
    l.T_w_m.translation = m.T_w_m.t;
    l.T_w_m.rotation = m.T_w_m.q.normalized();
    map.landmarks.push_back(l);
  }
  return map;
}

MarkerMap SurveyedMarkerMap(const MarkerCourse& course, uint64_t seed, double position_sigma_m,
                            double rotation_sigma_rad) {
  MarkerMap map = TrueMarkerMap(course);
  RandomStream survey(seed, "marker_survey");
  for (MapLandmark& l : map.landmarks) {
    Eigen::Vector3d dp, dphi;
    for (int k = 0; k < 3; ++k) dp[k] = survey.Gaussian(position_sigma_m);
    for (int k = 0; k < 3; ++k) dphi[k] = survey.Gaussian(rotation_sigma_rad);
    l.T_w_m.translation += dp;
    l.T_w_m.rotation = (Eigen::Quaterniond(ExpSO3<double>(dphi)) * l.T_w_m.rotation).normalized();
    l.position_sigma_m = position_sigma_m;
    l.rotation_sigma_rad = rotation_sigma_rad;
  }
  return map;
}

std::vector<MarkerTruth> MarkerCourseTruths(const MarkerCourse& course, const PinholeRadtand& camera,
                                            int image_width, int image_height, const Rigid3d& T_w_c,
                                            double margin_px, double max_view_angle) {
  std::vector<int> ids;
  std::vector<std::vector<Eigen::Vector3d>> corners;
  std::vector<Rigid3d> poses;
  const double h = 0.5 * course.tag_size_m;
  for (const PlacedMarker& m : course.markers) {
    ids.push_back(m.id);
    // A tag's square top-left, top-right, bottom-right, bottom-left (x right, y up).
    corners.push_back(
        course.kind == "color_band"
            ? course.library.FindById(m.id)->Corners()
            : std::vector<Eigen::Vector3d>{{-h, h, 0.0}, {h, h, 0.0}, {h, -h, 0.0}, {-h, -h, 0.0}});
    poses.push_back(m.T_w_m);
  }
  return ComputeMarkerTruths(ids, corners, poses, course.boxes, camera, image_width, image_height, margin_px,
                             max_view_angle, T_w_c);
}

std::vector<RenderGroundPatch> MarkerCourseDistractors(const SimSceneOptions& o, uint64_t seed) {
  RandomStream random(seed, "marker_distractors");
  const double L = o.course_straight_m, arc = M_PI * o.course_radius_m;
  std::vector<RenderGroundPatch> patches;
  for (int k = 0; k < o.marker_distractors; ++k) {
    // From the end of the first bend to the middle of the last one, up to 0.5 m either side.
    double heading = 0.0;
    const Eigen::Vector2d on_course =
        MarkerCoursePoint(o, random.Uniform(L + 0.9 * arc, 2.0 * L + 1.5 * arc), &heading);
    const Eigen::Vector2d centre = on_course + random.Uniform(-0.5, 0.5) * RightNormal(heading);
    RenderGroundPatch patch;
    const int vertices = 3 + static_cast<int>(random.Uniform(0.0, 2.0));
    const double size = random.Uniform(0.03, 0.12);
    for (int v = 0; v < vertices; ++v) {
      const double a = 2.0 * M_PI * v / vertices + random.Uniform(-0.3, 0.3);
      patch.polygon_xy.push_back(centre +
                                 size * random.Uniform(0.5, 1.0) * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    patch.color_bgr = BandColorBgr(static_cast<BandColor>(k % 3));
    patches.push_back(patch);
  }
  return patches;
}

double BoxClearance(const RenderBox& box, const SimSceneOptions& o) {
  // The footprint's corners and edges against a dense sampling of the centre line (1 cm).
  const Eigen::Matrix3d R = box.T_w_box.Rotation();
  const Eigen::Vector2d c = box.T_w_box.t.head<2>();
  const Eigen::Vector2d ax = 0.5 * box.size.x() * R.col(0).head<2>(),
                        ay = 0.5 * box.size.y() * R.col(1).head<2>();
  const double perimeter = MarkerCoursePerimeter(o);
  double best = std::numeric_limits<double>::infinity();
  for (double s = 0.0; s < perimeter; s += 0.005) {
    const Eigen::Vector2d p = MarkerCoursePoint(o, s);
    // Distance from p to the footprint rectangle (0 inside).
    const Eigen::Vector2d d = p - c;
    const double u = std::max(0.0, std::abs(d.dot(ax.normalized())) - ax.norm());
    const double v = std::max(0.0, std::abs(d.dot(ay.normalized())) - ay.norm());
    best = std::min(best, std::hypot(u, v));
  }
  return best;
}

}  // namespace freedog
