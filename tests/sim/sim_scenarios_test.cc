// The named scenarios: every preset is valid; the calibration, obstacle and line scenes
// put what they promise in front of the camera; same seed, same bytes.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "datasets/sim/pure_pursuit_steering.h"
#include "datasets/sim/sim_scene.h"
#include "datasets/sim/simulation.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

// A preset with a small, quick camera.
SimScenarioOptions Small(const std::string& name) {
  SimScenarioOptions options = ScenarioPreset(name);
  options.camera_options.image_width = 96;
  options.camera_options.image_height = 72;
  return options;
}

TEST(SimScenarios, EveryPresetIsValidAndNamed) {
  for (const std::string& name : ScenarioNames()) {
    const SimScenarioOptions options = ScenarioPreset(name);
    std::string error;
    EXPECT_TRUE(options.IsValid(&error)) << name << ": " << error;
    EXPECT_EQ(options.scenario, name);
  }
  EXPECT_EQ(ScenarioPreset("sway_latency").camera, "usb");
  EXPECT_EQ(ScenarioPreset("line_course").steering, "line");
  EXPECT_EQ(ScenarioPreset("walk_straight").camera, "none");
}

// The chessboard (inner corners and border) is inside the first image of the sway.
TEST(SimScenarios, SwayLatencySeesTheWholeChessboard) {
  SimScenarioOptions options = Small("sway_latency");
  options.oscillation.duration_s = 2.0;
  const SimResult r = RunSimulation(RobotModel::LittleDog(), options, 0);
  ASSERT_GT(r.dataset.frames.size(), 30u);
  const RobotModel robot = RobotModel::LittleDog();
  // The scene is laid out from the described mount, the image taken through the true one.
  const Rigid3d T_w_b0(Eigen::Quaterniond::Identity(), r.dataset.truth.body.front().p_w_b);
  const StoredTransform& mount = *r.dataset.truth.calibration->T_b_c;
  const Rigid3d T_w_c0 = T_w_b0 * Rigid3d(mount.rotation, mount.translation);
  const RenderScene scene = MakeSimScene(options.scene, T_w_b0 * robot.T_b_c(), 0);
  ASSERT_EQ(scene.chessboards.size(), 1u);
  const RenderChessboard& board = scene.chessboards[0];
  const PinholeRadtand camera = FromIntrinsics(*r.dataset.truth.calibration->camera);
  for (const Eigen::Vector3d& corner : board.Corners()) {
    const Eigen::Vector3d p_c = T_w_c0.Inverse() * (board.T_w_board * corner);
    ASSERT_GT(p_c.z(), 0.2);
    const Eigen::Vector2d uv = Project(camera, p_c);
    EXPECT_GT(uv.x(), 2.0);
    EXPECT_LT(uv.x(), 96 - 3.0);
    EXPECT_GT(uv.y(), 2.0);
    EXPECT_LT(uv.y(), 72 - 3.0);
  }
  // Above the ground, on its stand.
  EXPECT_GT((board.T_w_board * board.Corner(0, board.rows - 1)).z(), 0.02);
  // Dark squares and white border both in the image.
  double lo, hi;
  cv::minMaxLoc(r.dataset.frame_images.front().pixels.reshape(1), &lo, &hi);
  EXPECT_LT(lo, 60);
  EXPECT_GT(hi, 150);  // white paper, shaded: the board leans back, away from the light
}

TEST(SimScenarios, WiggleExtrinsicTracksBodyAndChessboardRig) {
  SimScenarioOptions options = Small("wiggle_extrinsic");
  options.oscillation.duration_s = 2.0;
  const SimResult r = RunSimulation(RobotModel::LittleDog(), options, 4);
  int body = 0, board = 0;
  Eigen::Vector3d first_board = Eigen::Vector3d::Zero();
  for (const MocapSample& m : r.dataset.mocap) {
    if (m.object == kMocapBodyObject) ++body;
    if (m.object == "chessboard") {
      if (board == 0) first_board = m.p;
      ++board;
      EXPECT_LT((m.p - first_board).norm(), 0.003);  // a static rig, sub-mm noise
    }
  }
  EXPECT_GT(body, 100);
  EXPECT_EQ(board, body);
  EXPECT_FALSE(r.dataset.frames.empty());
}

TEST(SimScenarios, ChessboardIntrinsicsRunsThroughTheSimulator) {
  SimScenarioOptions options = ScenarioPreset("chessboard_intrinsics");
  options.stills.num_views = 2;
  const SimResult r = RunSimulation(RobotModel::LittleDog(), options, 3);
  EXPECT_EQ(r.dataset.info.scenario, "chessboard_intrinsics");
  EXPECT_EQ(r.dataset.info.seed, 3u);
  EXPECT_EQ(r.dataset.frames.size(), 2u);
  EXPECT_EQ(r.summary.camera_frames, 2);
}

std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    files[fs::relative(entry.path(), dir).string()] = s.str();
  }
  return files;
}

// marker_boxes through the simulator: a version-1 dataset with its cam0 frames, the same
// bytes for the same seed, other frames for another seed.
TEST(SimScenarios, MarkerBoxesRunsThroughTheSimulator) {
  SimScenarioOptions options = ScenarioPreset("marker_boxes");
  std::string error;
  ASSERT_TRUE(SetScenarioOption(&options, "markers.num_frames", "3", &error)) << error;
  const RobotModel robot = RobotModel::LittleDog();
  const SimResult r = RunSimulation(robot, options, 5);
  EXPECT_EQ(r.dataset.info.scenario, "marker_boxes");
  EXPECT_EQ(r.dataset.info.seed, 5u);
  ASSERT_EQ(r.dataset.frames.size(), 3u);
  ASSERT_EQ(r.dataset.frame_images.size(), 3u);
  EXPECT_EQ(r.summary.camera_frames, 3);
  for (const FrameImage& image : r.dataset.frame_images) {
    EXPECT_EQ(image.pixels.type(), CV_8UC3);
    EXPECT_FALSE(image.pixels.empty());
  }
  const fs::path root = fs::temp_directory_path() / ("freedog_sim_markers_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "frames");
  WriteDataset(r.dataset, (root / "a").string());
  SimOutputOptions streamed;
  streamed.frame_dir = (root / "frames").string();
  WriteDataset(RunSimulation(robot, options, 5, {}, streamed).dataset, (root / "b").string());
  WriteDataset(RunSimulation(robot, options, 6).dataset, (root / "c").string());
  const auto a = Snapshot(root / "a"), b = Snapshot(root / "b"), c = Snapshot(root / "c");
  const Dataset read = ReadDataset((root / "a").string());
  fs::remove_all(root);
  EXPECT_EQ(read.info.version, 1);
  EXPECT_EQ(read.info.scenario, "marker_boxes");
  EXPECT_EQ(read.frames.size(), 3u);
  ASSERT_GT(a.count("cam0/000002.png"), 0u);
  ASSERT_EQ(a.size(), b.size());
  // Images streamed to PNG files and images kept in memory may be encoded differently:
  // compare their pixels.
  auto decode = [](const std::string& bytes) {
    return cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())),
                        cv::IMREAD_UNCHANGED);
  };
  for (const auto& [name, bytes] : a) {
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".png") == 0) {
      const cv::Mat ia = decode(bytes), ib = decode(b.at(name));
      ASSERT_FALSE(ia.empty()) << name;
      ASSERT_EQ(ia.size(), ib.size()) << name;
      EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0) << name;
    } else {
      EXPECT_TRUE(b.at(name) == bytes) << name;
    }
  }
  EXPECT_GT(cv::norm(decode(a.at("cam0/000000.png")), decode(c.at("cam0/000000.png")), cv::NORM_L1), 0.0);
}

TEST(SimScenarios, PlanarObstaclesPaintsColouredPatchesInView) {
  SimScenarioOptions options = Small("planar_obstacles");
  options.gait.steps = 2;
  const SimResult r = RunSimulation(RobotModel::LittleDog(), options, 0);
  const RenderScene scene = MakeSimScene(options.scene, Rigid3d(), 0);
  EXPECT_EQ(scene.patches.size(), 6u);
  for (const RenderGroundPatch& p : scene.patches) {
    for (const Eigen::Vector2d& v : p.polygon_xy) EXPECT_GT(v.x(), 0.25);  // ahead of the feet
  }
  // Some pixels carry a patch's saturated colour (one channel far above the others).
  const cv::Mat& image = r.dataset.frame_images.back().pixels;
  int saturated = 0;
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      const cv::Vec3b c = image.at<cv::Vec3b>(v, u);
      const int mx = std::max({c[0], c[1], c[2]}), mn = std::min({c[0], c[1], c[2]});
      saturated += mx - mn > 80;
    }
  }
  EXPECT_GT(saturated, 20);
}

TEST(SimScenarios, LineCourseFollowsThePaintedLine) {
  SimScenarioOptions options = ScenarioPreset("line_course");
  SetCameraPreset(&options, "none", nullptr);  // the steering uses the true pose
  const SimResult r = RunSimulation(RobotModel::LittleDog(), options, 0);
  std::cout << r.summary.BriefReport() << "\n";
  EXPECT_FALSE(r.summary.body_touched_ground);
  const std::vector<Eigen::Vector2d> line = LineCoursePoints(options.scene);
  // Cross-track error of the body (its centre, ahead of the centre of mass) while it is
  // alongside the line, i.e. not yet past its end.
  double worst = 0.0;
  for (const BodyStateSample& s : r.dataset.truth.body) {
    const Eigen::Vector2d p = s.p_w_b.head<2>();
    double nearest = 1e9;
    bool past_end = false;
    for (size_t i = 0; i + 1 < line.size(); ++i) {
      const Eigen::Vector2d a = line[i], d = line[i + 1] - line[i];
      const double u = (p - a).dot(d) / d.squaredNorm();
      const double dist = (a + std::clamp(u, 0.0, 1.0) * d - p).norm();
      if (dist < nearest) nearest = dist, past_end = i + 2 == line.size() && u > 1.0;
    }
    if (!past_end) worst = std::max(worst, nearest);
  }
  std::cout << "line_course: max cross-track error " << worst << " m\n";
  EXPECT_LT(worst, 0.04);
  // It turned through the arc and got to the end of the line.
  const Eigen::Quaterniond& q = r.dataset.truth.body.back().q_w_b;
  EXPECT_NEAR(2.0 * std::atan2(q.z(), q.w()), options.scene.line_turn_angle_rad, 0.15);
  EXPECT_LT((r.dataset.truth.body.back().p_w_b.head<2>() - line.back()).norm(), 0.1);
}

TEST(SimScenarios, PurePursuitTurnsTowardTheLine) {
  const std::vector<Eigen::Vector2d> line = {Eigen::Vector2d(0, 0), Eigen::Vector2d(2, 0)};
  PurePursuitOptions options;
  const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
  // Right of the line (y < 0), heading along it: turn left (positive).
  EXPECT_GT(PurePursuitTurnRate(line, Eigen::Vector3d(0.5, -0.05, 0.15), level, 0.1, options), 0.0);
  EXPECT_LT(PurePursuitTurnRate(line, Eigen::Vector3d(0.5, 0.05, 0.15), level, 0.1, options), 0.0);
  EXPECT_NEAR(PurePursuitTurnRate(line, Eigen::Vector3d(0.5, 0.0, 0.15), level, 0.1, options), 0.0, 1e-12);
}

TEST(SimScenarios, SameSeedSameBytesWithTheCamera) {
  SimScenarioOptions options = Small("planar_obstacles");
  options.gait.steps = 1;
  options.camera_options.stale_rate_hz = 2.0;
  const fs::path root = fs::temp_directory_path() / ("freedog_sim_scenarios_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const RobotModel robot = RobotModel::LittleDog();
  WriteDataset(RunSimulation(robot, options, 9).dataset, (root / "a").string());
  WriteDataset(RunSimulation(robot, options, 9).dataset, (root / "b").string());
  WriteDataset(RunSimulation(robot, options, 10).dataset, (root / "c").string());
  const auto a = Snapshot(root / "a"), b = Snapshot(root / "b"), c = Snapshot(root / "c");
  fs::remove_all(root);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) EXPECT_TRUE(b.at(name) == bytes) << name;
  EXPECT_GT(a.count("cam0/000003.png"), 0u);
  EXPECT_NE(a.at("cam0/frames.csv"), c.at("cam0/frames.csv"));
}

}  // namespace
}  // namespace freedog
