#include "datasets/sim/marker_scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "datasets/png_file.h"
#include "datasets/random_stream.h"
#include "datasets/sim/chessboard_scenario.h"
#include "kinematics/robot_model.h"
#include "kinematics/rotation.h"

namespace freedog {

Eigen::Vector3d BandColorBgr(BandColor color) {
  switch (color) {
    case BandColor::kRed:
      return Eigen::Vector3d(40, 40, 200);
    case BandColor::kGreen:
      return Eigen::Vector3d(60, 170, 50);
    case BandColor::kBlue:
      return Eigen::Vector3d(200, 70, 30);
  }
  return Eigen::Vector3d::Zero();
}

ColorBandMarkerLibrary DefaultMarkerBoxesLibrary() {
  ColorBandMarkerLibrary library;
  int id = 0;
  for (const std::string& order : CanonicalColorOrders(3)) {
    ColorBandMarker m;
    m.id = id++;
    for (char c : order) {
      ColorBand band;
      band.color = c == 'R' ? BandColor::kRed : (c == 'G' ? BandColor::kGreen : BandColor::kBlue);
      band.width = 0.03;
      band.height = 0.09;
      m.bands.push_back(band);
    }
    m.gap = 0.03;
    library.markers.push_back(m);
  }
  return library;
}

RenderPlate MakeColorBandPlate(const ColorBandMarker& marker, const Rigid3d& T_w_marker, double margin) {
  RenderPlate plate;
  plate.T_w_plate = T_w_marker;
  double max_height = 0.0;
  for (const ColorBand& b : marker.bands) max_height = std::max(max_height, b.height);
  plate.width = marker.Length() + 2.0 * margin;
  plate.height = max_height + 2.0 * margin;
  for (int i = 0; i < static_cast<int>(marker.bands.size()); ++i) {
    const ColorBand& b = marker.bands[i];
    RenderPaintedRect r;
    const double cx = marker.BandCenterX(i);
    r.min_xy = Eigen::Vector2d(cx - 0.5 * b.width, -0.5 * b.height);
    r.max_xy = Eigen::Vector2d(cx + 0.5 * b.width, 0.5 * b.height);
    r.color_bgr = BandColorBgr(b.color);
    plate.rects.push_back(r);
  }
  return plate;
}

RenderPlate MakeCellPatternPlate(const cv::Mat& cells, double cell_size, const Rigid3d& T_w_plate,
                                 double margin) {
  if (cells.empty() || cells.type() != CV_8UC1 || !(cell_size > 0.0) || !(margin >= 0.0)) {
    throw std::invalid_argument(
        "MakeCellPatternPlate: need a CV_8UC1 cell image, a positive cell size, margin >= 0");
  }
  RenderPlate plate;
  plate.T_w_plate = T_w_plate;
  plate.width = cells.cols * cell_size + 2.0 * margin;
  plate.height = cells.rows * cell_size + 2.0 * margin;
  plate.color_bgr = Eigen::Vector3d(235, 235, 235);
  const double x0 = -0.5 * cells.cols * cell_size, y0 = 0.5 * cells.rows * cell_size;
  for (int r = 0; r < cells.rows; ++r) {
    for (int c = 0; c < cells.cols; ++c) {
      if (cells.at<uint8_t>(r, c) > 127) continue;
      RenderPaintedRect rect;
      rect.min_xy = Eigen::Vector2d(x0 + c * cell_size, y0 - (r + 1) * cell_size);
      rect.max_xy = Eigen::Vector2d(x0 + (c + 1) * cell_size, y0 - r * cell_size);
      rect.color_bgr = Eigen::Vector3d(25, 25, 25);
      plate.rects.push_back(rect);
    }
  }
  return plate;
}

MarkerBoxesOptions::MarkerBoxesOptions() : camera(DefaultChessboardScenarioCamera()) {}

bool MarkerBoxesOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "MarkerBoxesOptions: " + what;
    return false;
  };
  if (num_frames < 1 || !(frame_period_s > 0.0))
    return fail("num_frames and frame_period_s must be positive");
  std::string sub;
  if (!freedog::IsValid(camera, &sub) || !renderer.IsValid(&sub)) return fail(sub);
  if (num_boxes < 1 || num_boxes > 3) return fail("num_boxes must be in [1, 3]");
  if (!(box_size.minCoeff() > 0.0) || !(ring_radius > 0.0))
    return fail("box size and ring radius must be positive");
  if (!(min_distance > 0.0) || !(max_distance >= min_distance))
    return fail("need 0 < min_distance <= max_distance");
  if (!(max_view_angle >= 0.0 && max_view_angle < 1.5) || !(min_elevation >= 0.0) ||
      !(max_elevation >= min_elevation && max_elevation < 1.5) || !(max_aim_offset >= 0.0) ||
      !(max_roll >= 0.0)) {
    return fail("invalid camera pose ranges");
  }
  if (!(min_gain > 0.0) || !(max_gain >= min_gain) ||
      !(white_balance_jitter >= 0.0 && white_balance_jitter < 1.0) || !(min_ambient >= 0.0) ||
      !(max_ambient >= min_ambient && max_ambient <= 1.0) || !(noise_sigma >= 0.0)) {
    return fail("invalid lighting ranges");
  }
  if (num_distractors < 0) return fail("num_distractors must be >= 0");
  if (!(visibility_margin_px >= 0.0) || !(max_counted_view_angle > 0.0))
    return fail("invalid visibility limits");
  return true;
}

namespace {

// Does the segment from a to b (in W) pass through the box (excluding its end)?
bool SegmentHitsBox(const RenderBox& box, const Eigen::Vector3d& a_w, const Eigen::Vector3d& b_w) {
  const Rigid3d T_box_w = box.T_w_box.Inverse();
  const Eigen::Vector3d a = T_box_w * a_w, d = T_box_w * b_w - a;
  const Eigen::Vector3d half = 0.5 * box.size;
  double t0 = 0.0, t1 = 1.0 - 1e-6;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d(k)) < 1e-15) {
      if (std::abs(a(k)) > half(k)) return false;
      continue;
    }
    double e0 = (-half(k) - a(k)) / d(k), e1 = (half(k) - a(k)) / d(k);
    if (e0 > e1) std::swap(e0, e1);
    t0 = std::max(t0, e0);
    t1 = std::min(t1, e1);
    if (t0 > t1) return false;
  }
  return true;
}

Rigid3d LookAt(const Eigen::Vector3d& p_w_c, const Eigen::Vector3d& target_w, double roll) {
  const Eigen::Vector3d z = (target_w - p_w_c).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  return Rigid3d(Eigen::Matrix3d(R * ExpSO3<double>(Eigen::Vector3d(0.0, 0.0, roll))), p_w_c);
}

}  // namespace

MarkerBoxesScenario::MarkerBoxesScenario(const MarkerBoxesOptions& options)
    : options_(options), renderer_(options.camera, options.renderer) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  const ColorBandMarkerLibrary all = DefaultMarkerBoxesLibrary();
  RandomStream random(options_.seed, "marker_boxes_layout");
  scene_.ground.noise_seed = options_.seed;
  int next_marker = 0;
  for (int k = 0; k < options_.num_boxes; ++k) {
    const double angle = 2.0 * M_PI * k / 3.0 + random.Uniform(-0.2, 0.2);
    const double yaw = angle + random.Uniform(-0.3, 0.3);
    RenderBox box;
    box.size = options_.box_size;
    box.color_bgr = options_.box_color_bgr;
    box.T_w_box =
        Rigid3d(ExpSO3<double>(Eigen::Vector3d(0.0, 0.0, yaw)),
                Eigen::Vector3d(options_.ring_radius * std::cos(angle),
                                options_.ring_radius * std::sin(angle), 0.5 * options_.box_size.z()));
    scene_.boxes.push_back(box);
    // Faces +x (outward), +y and -y: the marker frame has z along the face normal and y up.
    const Eigen::Vector3d normals[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                        -Eigen::Vector3d::UnitY()};
    for (const Eigen::Vector3d& n : normals) {
      ColorBandMarker m = all.markers[next_marker++];
      const Eigen::Vector3d y = Eigen::Vector3d::UnitZ(), z = n, x = y.cross(z);
      Eigen::Matrix3d R_box_marker;
      R_box_marker << x, y, z;
      const double half = 0.5 * std::abs(n.dot(options_.box_size));
      const Rigid3d T_box_marker(R_box_marker, Eigen::Vector3d(n * (half + 0.001)));
      m.T_marker_object = T_box_marker.Inverse();
      m.T_marker_object.Normalize();
      const Rigid3d T_w_marker = box.T_w_box * T_box_marker;
      library_.markers.push_back(m);
      T_w_markers_.push_back(T_w_marker);
      scene_.plates.push_back(MakeColorBandPlate(m, T_w_marker));
    }
  }
  for (int k = 0; k < options_.num_distractors; ++k) {
    RenderGroundPatch patch;
    const double r = random.Uniform(0.6, 1.5), a = random.Uniform(0.0, 2.0 * M_PI);
    const Eigen::Vector2d centre(r * std::cos(a), r * std::sin(a));
    const int vertices = 3 + static_cast<int>(random.Uniform(0.0, 2.0));
    const double size = random.Uniform(0.03, 0.12);
    for (int v = 0; v < vertices; ++v) {
      const double va = 2.0 * M_PI * v / vertices + random.Uniform(-0.3, 0.3);
      patch.polygon_xy.push_back(centre + size * random.Uniform(0.5, 1.0) *
                                              Eigen::Vector2d(std::cos(va), std::sin(va)));
    }
    patch.color_bgr = BandColorBgr(static_cast<BandColor>(k % 3));
    scene_.patches.push_back(patch);
  }
}

RenderScene MarkerBoxesScenario::SceneForFrame(int index) const {
  RandomStream random(options_.seed, "marker_boxes_light_" + std::to_string(index));
  RenderScene scene = scene_;
  const double elevation = random.Uniform(0.5, 1.4), azimuth = random.Uniform(0.0, 2.0 * M_PI);
  scene.light_direction_w = Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                            std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  scene.ambient = random.Uniform(options_.min_ambient, options_.max_ambient);
  return scene;
}

std::vector<MarkerTruth> ComputeMarkerTruths(const std::vector<ColorBandMarker>& markers,
                                             const std::vector<Rigid3d>& T_w_markers,
                                             const std::vector<RenderBox>& boxes, const PinholeRadtand& cam,
                                             int image_width, int image_height, double margin_px,
                                             double max_view_angle, const Rigid3d& T_w_c) {
  std::vector<int> ids;
  std::vector<std::vector<Eigen::Vector3d>> corners;
  for (const ColorBandMarker& m : markers) {
    ids.push_back(m.id);
    corners.push_back(m.Corners());
  }
  return ComputeMarkerTruths(ids, corners, T_w_markers, boxes, cam, image_width, image_height, margin_px,
                             max_view_angle, T_w_c);
}

std::vector<MarkerTruth> ComputeMarkerTruths(const std::vector<int>& ids,
                                             const std::vector<std::vector<Eigen::Vector3d>>& corners_m,
                                             const std::vector<Rigid3d>& T_w_markers,
                                             const std::vector<RenderBox>& boxes, const PinholeRadtand& cam,
                                             int image_width, int image_height, double margin_px,
                                             double max_view_angle, const Rigid3d& T_w_c) {
  const Rigid3d T_c_w = T_w_c.Inverse();
  const double w = image_width, h = image_height, m = margin_px;
  std::vector<MarkerTruth> out;
  for (size_t i = 0; i < ids.size(); ++i) {
    MarkerTruth t;
    t.id = ids[i];
    t.T_c_marker = T_c_w * T_w_markers[i];
    const std::vector<Eigen::Vector3d>& corners = corners_m[i];
    t.in_front = true;
    bool inside = true, unoccluded = true;
    for (const Eigen::Vector3d& p_m : corners) {
      const Eigen::Vector3d p_c = t.T_c_marker * p_m;
      if (p_c.z() < 0.05 || DistortJacobian(cam, p_c.head<2>() / p_c.z()).determinant() <= 0.0) {
        t.in_front = false;
        t.corners.emplace_back(-1e4f, -1e4f);
        continue;
      }
      const Eigen::Vector2d px = Project(cam, p_c);
      t.corners.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
      if (px.x() >= 0 && px.y() >= 0 && px.x() <= w - 1 && px.y() <= h - 1) t.any_corner_in_image = true;
      if (px.x() < m || px.y() < m || px.x() > w - 1 - m || px.y() > h - 1 - m) inside = false;
      const Eigen::Vector3d p_w = T_w_markers[i] * p_m;
      for (const RenderBox& box : boxes) {
        if (SegmentHitsBox(box, T_w_c.t, p_w)) unoccluded = false;
      }
    }
    const Eigen::Vector3d normal_c = t.T_c_marker.Rotation().col(2);
    const Eigen::Vector3d to_marker = t.T_c_marker.t.normalized();
    t.view_angle = std::acos(std::clamp(-normal_c.dot(to_marker), -1.0, 1.0));
    if (t.in_front) {
      t.height_px = 1e9;
      for (size_t b = 0; 4 * b + 3 < t.corners.size(); ++b) {
        const cv::Point2f* c = &t.corners[4 * b];
        t.height_px = std::min<double>(t.height_px, std::min(cv::norm(c[0] - c[3]), cv::norm(c[1] - c[2])));
      }
    }
    t.fully_visible = t.in_front && inside && unoccluded && t.view_angle <= max_view_angle;
    out.push_back(t);
  }
  return out;
}

std::vector<MarkerTruth> MarkerBoxesScenario::MarkerTruths(const Rigid3d& T_w_c) const {
  return ComputeMarkerTruths(library_.markers, T_w_markers_, scene_.boxes, options_.camera,
                             options_.renderer.image_width, options_.renderer.image_height,
                             options_.visibility_margin_px, options_.max_counted_view_angle, T_w_c);
}

MarkerBoxesFrame MarkerBoxesScenario::RenderAt(const Rigid3d& T_w_c, int index, bool render) const {
  RandomStream random(options_.seed, "marker_boxes_photometric_" + std::to_string(index));
  MarkerBoxesFrame f;
  f.index = index;
  f.t_ns = static_cast<int64_t>(std::llround(index * options_.frame_period_s * 1e9));
  f.T_w_c = T_w_c;
  f.photometric.gain = random.Uniform(options_.min_gain, options_.max_gain);
  for (int k = 0; k < 3; ++k) {
    f.photometric.white_balance_bgr(k) =
        1.0 + random.Uniform(-options_.white_balance_jitter, options_.white_balance_jitter);
  }
  f.photometric.noise_sigma = options_.noise_sigma;
  f.photometric.noise_seed = options_.seed * 1000003ull + static_cast<uint64_t>(index) + 1;
  f.markers = MarkerTruths(T_w_c);
  if (render) f.image = renderer_.Render(SceneForFrame(index), T_w_c, f.photometric);
  return f;
}

MarkerBoxesFrame MarkerBoxesScenario::FrameTruth(int index) const {
  if (index < 0 || index >= options_.num_frames)
    throw std::out_of_range("MarkerBoxesScenario: frame index out of range");
  RandomStream random(options_.seed, "marker_boxes_camera_" + std::to_string(index));
  const size_t target = static_cast<size_t>(index) % library_.markers.size();
  const Rigid3d& T_w_m = T_w_markers_[target];
  const Eigen::Vector3d n_w = T_w_m.Rotation().col(2);
  // Direction: the face normal turned by a yaw within the view-angle limit, then elevated.
  const double yaw = random.Uniform(-options_.max_view_angle, options_.max_view_angle);
  const double elevation = random.Uniform(options_.min_elevation, options_.max_elevation);
  const Eigen::Vector3d horizontal = ExpSO3<double>(Eigen::Vector3d(0.0, 0.0, yaw)) * n_w;
  const Eigen::Vector3d dir =
      std::cos(elevation) * horizontal + std::sin(elevation) * Eigen::Vector3d::UnitZ();
  const double distance = random.Uniform(options_.min_distance, options_.max_distance);
  const Eigen::Vector3d aim = T_w_m.t + Eigen::Vector3d(random.Uniform(-1.0, 1.0), random.Uniform(-1.0, 1.0),
                                                        random.Uniform(-1.0, 1.0)) *
                                            options_.max_aim_offset;
  const double roll = random.Uniform(-options_.max_roll, options_.max_roll);
  return RenderAt(LookAt(T_w_m.t + distance * dir, aim, roll), index, false);
}

MarkerBoxesFrame MarkerBoxesScenario::Frame(int index) const {
  MarkerBoxesFrame f = FrameTruth(index);
  f.image = renderer_.Render(SceneForFrame(index), f.T_w_c, f.photometric);
  return f;
}

Dataset MarkerBoxesScenario::MakeDataset(const std::string& frame_dir) const {
  const RobotModel robot = RobotModel::LittleDog();
  const Rigid3d T_b_c = robot.T_b_c();
  Dataset d;
  d.info.robot = "littledog";
  d.info.scenario = "marker_boxes";
  d.info.seed = options_.seed;
  d.info.rates_hz["cam0"] = 1.0 / options_.frame_period_s;
  d.info.notes = std::to_string(options_.num_boxes) +
                 " boxes with coloured-band markers (thesis 5.4.1) on three faces; "
                 "varied camera poses, lighting, gain and white balance.";
  d.joint_names = robot.joint_names();
  for (int k = 0; k < options_.num_frames; ++k) {
    MarkerBoxesFrame f = Frame(k);
    FrameImage image;
    image.pixels = f.image;
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", k);
    if (!frame_dir.empty()) {
      const std::string path = (std::filesystem::path(frame_dir) / name).string();
      if (!WritePngFile(path, image.pixels))
        throw std::runtime_error("MarkerBoxesScenario: cannot write " + path);
      image.source_png = std::filesystem::absolute(path).string();
      image.pixels.release();
    }
    CameraFrame frame;
    frame.t_ns = f.t_ns;
    frame.file = name;
    d.frames.push_back(frame);
    d.frame_images.push_back(std::move(image));
    JointSample joints;
    joints.t_ns = f.t_ns;
    joints.q = Eigen::VectorXd::Zero(robot.num_joints());
    d.joints.push_back(joints);
    Rigid3d T_w_b = f.T_w_c * T_b_c.Inverse();
    T_w_b.Normalize();
    d.mocap.push_back(MocapSample{f.t_ns, kMocapBodyObject, T_w_b.t, T_w_b.q});
    for (size_t b = 0; b < scene_.boxes.size(); ++b) {
      const Rigid3d& T_w_box = scene_.boxes[b].T_w_box;
      d.mocap.push_back(MocapSample{f.t_ns, "box" + std::to_string(b), T_w_box.t, T_w_box.q.normalized()});
    }
  }
  Calibration truth;
  truth.camera = ToIntrinsics(options_.camera, options_.renderer.image_width, options_.renderer.image_height);
  truth.T_b_c = StoredTransform{T_b_c.t, T_b_c.q.normalized()};
  truth.td_s = 0.0;
  d.truth.calibration = truth;
  d.calibration = truth;
  return d;
}

}  // namespace freedog
