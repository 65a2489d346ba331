// The marker_walk scenario: the marker course's boxes stand clear of the course with their
// plates on their faces; a short run writes markers.yaml (the survey, within 5 sigma of the
// truth) and truth/markers.yaml (the scene's poses); the colour-band detector finds a marker
// rendered where the truth says it is fully visible, at the projected corners. The figures
// of whole runs come from DISABLED_MeasureDataset on a dataset freedog-sim wrote:
//   FREEDOG_MARKER_WALK_DATASET=/tmp/mw_seed0 sim_marker_walk_test \
//     --gtest_also_run_disabled_tests --gtest_filter='*MeasureDataset*'
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "datasets/dataset.h"
#include "datasets/sim/marker_course.h"
#include "datasets/sim/render/camera_renderer.h"
#include "datasets/sim/sim_camera.h"
#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"
#include "kinematics/rotation.h"
#include "vision/apriltag_detector.h"
#include "vision/color_band_detector.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

SimSceneOptions MarkerScene(bool duplicate) {
  SimSceneOptions o = ScenarioPreset("marker_walk").scene;
  o.marker_duplicate = duplicate;
  return o;
}

// The body on the course at arc length s (nominal height, heading along the course) and the
// camera on its described mount.
Rigid3d CameraOnCourse(const SimSceneOptions& o, double s) {
  double heading = 0.0;
  const Eigen::Vector2d p = MarkerCoursePoint(o, s, &heading);
  const RobotModel robot = RobotModel::LittleDog();
  const double height = RobotModel::kNominalFootDepth + robot.leg(0).foot_radius;
  const Rigid3d T_w_b(ExpSO3<double>(Eigen::Vector3d(0.0, 0.0, heading)),
                      Eigen::Vector3d(p.x(), p.y(), height));
  return T_w_b * robot.T_b_c();
}

TEST(MarkerCourse, BoxesStandClearOfTheCourseWithPlatesOnTheirFaces) {
  const SimSceneOptions o = MarkerScene(true);
  const MarkerCourse course = MakeMarkerCourse(o);
  ASSERT_EQ(course.boxes.size(), 4u);  // three marker boxes and the duplicate's
  ASSERT_EQ(course.markers.size(), 6u);
  ASSERT_EQ(course.plates.size(), course.markers.size());
  EXPECT_EQ(course.library.markers.size(), 5u);
  std::string error;
  EXPECT_TRUE(course.library.IsValid(&error)) << error;
  for (const RenderBox& box : course.boxes) {
    // Footprint clear of the centre line (the robot's half width is ~0.1 m) and the box on
    // the ground; the stadium is convex, so outside means farther than its radius from the
    // nearest bend centre or beyond the straights.
    EXPECT_GE(BoxClearance(box, o), 0.25);
    EXPECT_NEAR(BoxClearance(box, o), o.marker_clearance_m, 0.01);
    EXPECT_NEAR(box.T_w_box.t.z(), 0.5 * box.size.z(), 1e-12);
  }
  for (size_t a = 0; a < course.boxes.size(); ++a) {
    for (size_t b = a + 1; b < course.boxes.size(); ++b) {
      EXPECT_GT((course.boxes[a].T_w_box.t - course.boxes[b].T_w_box.t).head<2>().norm(), 0.5);
    }
  }
  for (size_t i = 0; i < course.markers.size(); ++i) {
    const PlacedMarker& m = course.markers[i];
    const RenderBox& box = course.boxes.at(m.box);
    // The plate is the marker frame, 1 mm proud of a face, its normal horizontal, y up.
    const Rigid3d T_box_m = box.T_w_box.Inverse() * m.T_w_m;
    const Eigen::Vector3d n = T_box_m.Rotation().col(2);
    EXPECT_NEAR(std::abs(n.dot(T_box_m.t)), 0.5 * box.size.x() + 0.001, 1e-9);
    EXPECT_NEAR(m.T_w_m.Rotation().col(1).z(), 1.0, 1e-12);
    EXPECT_LT((course.plates[i].T_w_plate.t - m.T_w_m.t).norm(), 1e-12);
    // The whole plate fits on the face.
    EXPECT_LE(course.plates[i].width, box.size.x());
    EXPECT_LE(course.plates[i].height, box.size.z());
    EXPECT_EQ(m.duplicate, i + 1 == course.markers.size());
  }
  EXPECT_EQ(course.markers.back().id, 0);  // the duplicate is a print of marker 0

  // The scene the camera renders holds them; the maps leave the duplicate out.
  const RenderScene scene = MakeSimScene(o, Rigid3d(), 0);
  EXPECT_EQ(scene.boxes.size(), course.boxes.size());
  EXPECT_EQ(scene.plates.size(), course.plates.size());
  EXPECT_EQ(scene.patches.size(), static_cast<size_t>(o.marker_distractors));
  const MarkerMap truth = TrueMarkerMap(course);
  ASSERT_EQ(truth.landmarks.size(), 5u);
  std::set<int> ids;
  for (const MapLandmark& l : truth.landmarks) {
    ids.insert(l.id);
    EXPECT_EQ(l.family, "color_band");
    EXPECT_EQ(l.position_sigma_m, 0.0);
  }
  EXPECT_EQ(ids.size(), 5u);
  EXPECT_LT((truth.landmarks[0].T_w_m.translation - course.markers[0].T_w_m.t).norm(), 1e-15);

  // The course is closed and the steering polyline retraces it.
  const std::vector<Eigen::Vector2d> line = MarkerCoursePoints(o, 1.5);
  EXPECT_LT((MarkerCoursePoint(o, MarkerCoursePerimeter(o)) - MarkerCoursePoint(o, 0.0)).norm(), 1e-12);
  double length = 0.0;
  for (size_t i = 0; i + 1 < line.size(); ++i) length += (line[i + 1] - line[i]).norm();
  EXPECT_NEAR(length, 1.5 * MarkerCoursePerimeter(o), 0.01);
}

// Along the ideal course, in view at the start, out of view for a long stretch, in view again
// when the robot comes round; the duplicate only where marker 0 is not in view.
TEST(MarkerCourse, MarkersInViewOnlyOnPartsOfTheCourse) {
  const SimSceneOptions o = MarkerScene(true);
  const MarkerCourse course = MakeMarkerCourse(o);
  const PinholeRadtand camera = SimCamera::IntrinsicsFor(640, 480);
  const double P = MarkerCoursePerimeter(o);
  double longest_gap = 0.0, gap = 0.0;
  bool seen_at_start = false, seen_on_return = false;
  int duplicate_steps = 0;
  for (double s = 0.0; s < 1.15 * P; s += 0.01) {
    const std::vector<MarkerTruth> truths =
        MarkerCourseTruths(course, camera, 640, 480, CameraOnCourse(o, s));
    bool any = false, first = false;
    for (size_t i = 0; i < truths.size(); ++i) {
      if (!truths[i].fully_visible || truths[i].height_px < 20.0) continue;
      if (course.markers[i].duplicate) {
        ++duplicate_steps;
        continue;
      }
      any = true;
      first = first || truths[i].id == 0;
    }
    if (first && s < 0.5) seen_at_start = true;
    if (first && s > P) seen_on_return = true;
    // A duplicate in view together with the real marker 0 would make the association easy.
    gap = any ? 0.0 : gap + 0.01;
    longest_gap = std::max(longest_gap, gap);
  }
  EXPECT_TRUE(seen_at_start);
  EXPECT_TRUE(seen_on_return);
  EXPECT_GT(longest_gap, 1.5);  // m: 15 s at the trot's 0.1 m/s
  EXPECT_GT(duplicate_steps, 20);
  std::printf(
      "marker course: longest stretch without a marker in view %.2f m, duplicate in view over %.2f m\n",
      longest_gap, 0.01 * duplicate_steps);
}

TEST(MarkerCourse, DetectorFindsAMarkerWhereTheTruthSaysItIsFullyVisible) {
  const SimSceneOptions o = MarkerScene(false);
  const MarkerCourse course = MakeMarkerCourse(o);
  const PinholeRadtand camera = SimCamera::IntrinsicsFor(640, 480);
  const Rigid3d T_w_c = CameraOnCourse(o, 0.5);  // on the first straight, 1.1 m from box 0
  const std::vector<MarkerTruth> truths = MarkerCourseTruths(course, camera, 640, 480, T_w_c);
  std::map<int, const MarkerTruth*> visible;
  for (const MarkerTruth& t : truths) {
    if (t.fully_visible) visible[t.id] = &t;
  }
  ASSERT_FALSE(visible.empty());
  const RenderScene scene = MakeSimScene(o, Rigid3d(), 0);
  const CameraRenderer renderer(camera);
  const cv::Mat image = renderer.Render(scene, T_w_c);
  const ColorBandDetector detector(course.library, {}, camera);
  const std::vector<MarkerDetection> detections = detector.Detect(image);
  int found = 0;
  for (const MarkerDetection& d : detections) {
    ASSERT_TRUE(visible.count(d.id)) << "detected marker " << d.id << " which is not fully visible";
    const MarkerTruth& t = *visible[d.id];
    ASSERT_EQ(d.corners.size(), t.corners.size());
    double worst = 0.0;
    for (size_t i = 0; i < d.corners.size(); ++i) {
      worst = std::max(worst, static_cast<double>(cv::norm(d.corners[i] - t.corners[i])));
      // The detector's marker-frame corners are the library's: the map's frame M.
      EXPECT_LT((d.corners_marker[i] - course.library.FindById(d.id)->Corners()[i]).norm(), 1e-12);
    }
    EXPECT_LT(worst, 1.0) << "marker " << d.id;
    ++found;
  }
  EXPECT_EQ(found, static_cast<int>(visible.size()));
}

TEST(MarkerCourse, AprilTagCourseDetectsEachTagWhereTheTruthSaysAndMapsTheFamily) {
  // scene.marker_kind=tag36h11: the same boxes and faces with tags of 9 cm; libapriltag finds
  // every fully visible one, its four corners within a pixel of the projected truth (at
  // 1.1 m a tag spans 30 px: a pixel is 3 mm of it), and the maps name the family and size.
  SimSceneOptions o = MarkerScene(true);
  o.marker_kind = "tag36h11";
  std::string error;
  ASSERT_TRUE(o.IsValid(&error)) << error;
  const MarkerCourse course = MakeMarkerCourse(o);
  ASSERT_EQ(course.plates.size(), course.markers.size());
  const MarkerMap truth = TrueMarkerMap(course);
  EXPECT_TRUE(truth.color_band_library.markers.empty());
  ASSERT_EQ(truth.apriltag_families, std::vector<std::string>{"tag36h11"});
  EXPECT_EQ(truth.apriltag_size_m, o.marker_tag_size_m);
  ASSERT_EQ(truth.landmarks.size(), 5u);  // the duplicate is in no map
  for (const MapLandmark& l : truth.landmarks) EXPECT_EQ(l.family, "tag36h11");

  const PinholeRadtand camera = SimCamera::IntrinsicsFor(640, 480);
  const Rigid3d T_w_c = CameraOnCourse(o, 0.5);
  std::map<int, const MarkerTruth*> visible;
  const std::vector<MarkerTruth> truths = MarkerCourseTruths(course, camera, 640, 480, T_w_c);
  for (const MarkerTruth& t : truths) {
    if (t.fully_visible) visible[t.id] = &t;
  }
  ASSERT_FALSE(visible.empty());
  const cv::Mat image = CameraRenderer(camera).Render(MakeSimScene(o, Rigid3d(), 0), T_w_c);
  AprilTagDetectorOptions tag_options;
  tag_options.tag_size = o.marker_tag_size_m;
  const std::vector<MarkerDetection> detections = AprilTagDetector(tag_options).Detect(image);
  int found = 0;
  for (const MarkerDetection& d : detections) {
    ASSERT_TRUE(visible.count(d.id)) << "detected tag " << d.id << " which is not fully visible";
    const MarkerTruth& t = *visible[d.id];
    ASSERT_EQ(d.corners.size(), 4u);
    ASSERT_EQ(t.corners.size(), 4u);
    for (size_t i = 0; i < 4; ++i) EXPECT_LT(cv::norm(d.corners[i] - t.corners[i]), 1.0) << d.id << " " << i;
    ++found;
  }
  EXPECT_EQ(found, static_cast<int>(visible.size()));
  // A tag that does not fit on a box face is refused.
  o.marker_tag_size_m = 0.12;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("marker_tag_size"), std::string::npos) << error;
}

TEST(MarkerWalk, ShortRunWritesTheSurveyedAndTrueMaps) {
  SimScenarioOptions options = ScenarioPreset("marker_walk");
  options.trot.cycles = 4;
  options.prelude = "none";  // the maps are what is tested
  options.camera_options.image_width = 160;
  options.camera_options.image_height = 120;
  const uint64_t seed = 3;
  const SimResult r = RunSimulation(RobotModel::LittleDog(), options, seed);
  const fs::path dir = fs::temp_directory_path() / ("freedog_marker_walk_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  WriteDataset(r.dataset, dir.string());
  ASSERT_TRUE(fs::exists(dir / "markers.yaml"));
  ASSERT_TRUE(fs::exists(dir / "truth" / "markers.yaml"));
  const Dataset d = ReadDataset(dir.string());
  fs::remove_all(dir);
  ASSERT_TRUE(d.markers && d.truth.markers);
  EXPECT_EQ(d.info.scenario, "marker_walk");
  EXPECT_FALSE(d.frames.empty());

  const MarkerCourse course = MakeMarkerCourse(options.scene);
  const MarkerMap& survey = *d.markers;
  const MarkerMap& truth = *d.truth.markers;
  ASSERT_EQ(truth.landmarks.size(), 5u);
  ASSERT_EQ(survey.landmarks.size(), truth.landmarks.size());
  EXPECT_EQ(ColorBandMarkerLibraryToYaml(survey.color_band_library),
            ColorBandMarkerLibraryToYaml(course.library));
  for (size_t i = 0; i < truth.landmarks.size(); ++i) {
    const MapLandmark& t = truth.landmarks[i];
    // The truth is the scene's pose.
    EXPECT_LT((t.T_w_m.translation - course.markers[i].T_w_m.t).norm(), 1e-15);
    EXPECT_LT(t.T_w_m.rotation.angularDistance(course.markers[i].T_w_m.q), 1e-12);
    EXPECT_EQ(t.position_sigma_m, 0.0);
    const MapLandmark* s = survey.Find("color_band", t.id);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->position_sigma_m, 5e-4);
    EXPECT_EQ(s->rotation_sigma_rad, 2e-3);
    const Eigen::Vector3d dp = s->T_w_m.translation - t.T_w_m.translation;
    const Eigen::Vector3d dphi =
        LogSO3<double>((s->T_w_m.rotation * t.T_w_m.rotation.conjugate()).toRotationMatrix());
    EXPECT_GT(dp.norm(), 0.0);  // surveyed, not copied
    EXPECT_LT(dp.cwiseAbs().maxCoeff(), 5.0 * s->position_sigma_m) << t.id;
    EXPECT_LT(dphi.cwiseAbs().maxCoeff(), 5.0 * s->rotation_sigma_rad) << t.id;
  }
  // Another seed, another survey; the truth stays.
  const MarkerMap other = SurveyedMarkerMap(course, seed + 1);
  EXPECT_NE(other.landmarks[0].T_w_m.translation, survey.landmarks[0].T_w_m.translation);
}

// Whole-run figures of a dataset freedog-sim wrote (see the header comment).
TEST(MarkerWalk, DISABLED_MeasureDataset) {
  const char* dir = std::getenv("FREEDOG_MARKER_WALK_DATASET");
  if (dir == nullptr) GTEST_SKIP() << "set FREEDOG_MARKER_WALK_DATASET";
  ReadOptions read;
  read.load_images = true;
  const Dataset d = ReadDataset(dir, read);
  ASSERT_TRUE(d.markers && d.truth.markers && d.truth.calibration && d.truth.calibration->camera);
  // The front end's view: the nominal intrinsics of calibration.yaml, the map's library.
  const ColorBandDetector detector(d.markers->color_band_library, {}, FromIntrinsics(*d.calibration.camera));
  // The truth: poses at the true exposure time through the true mount and intrinsics.
  const PinholeRadtand true_camera = FromIntrinsics(*d.truth.calibration->camera);
  const Rigid3d T_b_c(d.truth.calibration->T_b_c->rotation, d.truth.calibration->T_b_c->translation);
  // The scene as run: the preset with the scene keys the notes list (DescribeScenarioOptions).
  SimScenarioOptions options = ScenarioPreset(d.info.scenario);
  std::istringstream notes(d.info.notes.substr(d.info.notes.find("scenario=")));
  for (std::string token; notes >> token;) {
    const size_t eq = token.find('=');
    const std::string key = token.substr(0, eq);
    std::string error;
    if (key.rfind("scene.", 0) == 0 || key == "markers.duplicate") {
      ASSERT_TRUE(SetScenarioOption(&options, key, token.substr(eq + 1), &error)) << error;
    }
  }
  const MarkerCourse course = MakeMarkerCourse(options.scene);

  double path = 0.0;
  for (size_t i = 1; i < d.truth.body.size(); ++i)
    path += (d.truth.body[i].p_w_b - d.truth.body[i - 1].p_w_b).head<2>().norm();
  const double duration = 1e-9 * (d.truth.body.back().t_ns - d.truth.body.front().t_ns);
  int with_detection = 0, in_view = 0, wrong = 0, duplicate_detections = 0, duplicate_in_view = 0;
  double longest_gap = 0.0, gap_start = 0.0, longest_view_gap = 0.0, view_gap_start = 0.0;
  std::map<int, int> per_id;
  double nearest = 1e9, farthest = 0.0;  // camera-to-marker distances of the detections [m]
  for (size_t k = 0; k < d.frames.size(); ++k) {
    const CameraFrame& f = d.frames[k];
    const int64_t t_true = CameraTrueTimeNs(f.t_ns, *d.truth.calibration->td_s);
    const auto it = std::lower_bound(d.truth.body.begin(), d.truth.body.end(), t_true,
                                     [](const BodyStateSample& s, int64_t t) { return s.t_ns < t; });
    const BodyStateSample& b = it == d.truth.body.end() ? d.truth.body.back() : *it;
    const Rigid3d T_w_c = Rigid3d(b.q_w_b, b.p_w_b) * T_b_c;
    const std::vector<MarkerTruth> truths =
        MarkerCourseTruths(course, true_camera, d.truth.calibration->camera->image_width,
                           d.truth.calibration->camera->image_height, T_w_c);
    std::set<int> visible_ids;
    bool mapped_in_view = false;
    for (size_t i = 0; i < truths.size(); ++i) {
      if (!truths[i].any_corner_in_image || !truths[i].in_front) continue;
      visible_ids.insert(truths[i].id);
      if (truths[i].fully_visible) {
        if (course.markers[i].duplicate) {
          ++duplicate_in_view;
        } else {
          mapped_in_view = true;
        }
      }
    }
    const std::vector<MarkerDetection> detections = detector.Detect(d.frame_images[k].pixels);
    const double t = 1e-9 * f.t_ns;
    for (const MarkerDetection& m : detections) {
      ++per_id[m.id];
      if (!visible_ids.count(m.id)) ++wrong;
      for (const MarkerTruth& truth : truths) {
        if (truth.id != m.id || !truth.in_front || cv::norm(m.corners[0] - truth.corners[0]) > 5.0) continue;
        nearest = std::min(nearest, truth.T_c_marker.t.norm());
        farthest = std::max(farthest, truth.T_c_marker.t.norm());
      }
      // A detection of id 0 whose corners are those of the duplicate print.
      for (size_t i = 0; i < truths.size(); ++i) {
        if (course.markers[i].duplicate && truths[i].in_front && m.id == 0 &&
            cv::norm(m.corners[0] - truths[i].corners[0]) < 5.0)
          ++duplicate_detections;
      }
    }
    if (!detections.empty()) {
      ++with_detection;
      gap_start = t;
    }
    longest_gap = std::max(longest_gap, t - gap_start);
    if (mapped_in_view) {
      ++in_view;
      view_gap_start = t;
    }
    longest_view_gap = std::max(longest_view_gap, t - view_gap_start);
  }
  const double frame_period =
      d.frames.size() > 1 ? 1e-9 * (d.frames.back().t_ns - d.frames.front().t_ns) / (d.frames.size() - 1)
                          : 0.0;
  std::printf(
      "%s: %.1f s, path %.2f m, %zu frames; a mapped marker fully in view in %d frames (%.1f s), a detection "
      "in "
      "%d frames (%.1f %%); longest stretch without a detection %.1f s (without a marker in view %.1f s); %d "
      "detections of an id not in view; duplicate fully in view in %d frames, detected in %d; detections "
      "from %.2f to %.2f m\n",
      dir, duration, path, d.frames.size(), in_view, in_view * frame_period, with_detection,
      100.0 * with_detection / std::max<size_t>(1, d.frames.size()), longest_gap, longest_view_gap, wrong,
      duplicate_in_view, duplicate_detections, nearest, farthest);
  for (const auto& [id, n] : per_id) std::printf("  id %d: %d detections\n", id, n);
  EXPECT_EQ(wrong, 0);
}

}  // namespace
}  // namespace freedog
