#include "datasets/sim/chessboard_scenario.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "datasets/random_stream.h"
#include "datasets/sim/sim_camera.h"
#include "kinematics/robot_model.h"
#include "kinematics/rotation.h"

namespace freedog {

PinholeRadtand DefaultChessboardScenarioCamera() {
  PinholeRadtand c;
  c.fx = 522.4;
  c.fy = 519.7;
  c.cx = 323.1;
  c.cy = 237.6;
  c.k1 = -0.25;
  c.k2 = 0.08;
  c.p1 = 6e-4;
  c.p2 = -4e-4;
  c.k3 = 0.0;
  return c;
}

PhotometricOptions DefaultChessboardScenarioPhotometric() {
  PhotometricOptions p;
  p.noise_sigma = 1.0;
  return p;
}

bool ChessboardScenarioOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "ChessboardScenarioOptions: " + what;
    return false;
  };
  if (num_views < 1) return fail("num_views must be positive");
  if (!(frame_period_s > 0.0)) return fail("frame_period_s must be positive");
  std::string sub;
  if (!freedog::IsValid(camera, &sub)) return fail(sub);
  if (!renderer.IsValid(&sub) || !photometric.IsValid(&sub)) return fail(sub);
  if (board_cols < 3 || board_rows < 3 || !(square_size > 0.0) || !(board_border >= 0.0)) {
    return fail("board needs >= 3x3 inner corners, a positive square size and a non-negative border");
  }
  if (!(min_distance > 0.0) || !(max_distance >= min_distance))
    return fail("need 0 < min_distance <= max_distance");
  if (!(max_tilt >= 0.0 && max_tilt < 1.4) || !(max_roll >= 0.0 && max_roll <= M_PI)) {
    return fail("max_tilt must be in [0, 1.4) rad and max_roll in [0, pi]");
  }
  if (!(image_margin_px >= 0.0)) return fail("image_margin_px must be non-negative");
  if (!(gain_jitter >= 0.0 && gain_jitter < 1.0)) return fail("gain_jitter must be in [0, 1)");
  if (!(nominal_focal_error >= 0.0 && nominal_focal_error < 0.5) ||
      !(nominal_principal_point_error_px >= 0.0) || !(nominal_distortion_error >= 0.0)) {
    return fail("nominal perturbations must be non-negative (focal error below 0.5)");
  }
  return true;
}

RenderScene MakeChessboardScene(const ChessboardScenarioOptions& options, const Rigid3d& T_w_board) {
  RenderScene scene;
  RenderChessboard board;
  board.cols = options.board_cols;
  board.rows = options.board_rows;
  board.square_size = options.square_size;
  board.border = options.board_border;
  board.T_w_board = T_w_board;
  scene.chessboards.push_back(board);
  scene.ground.noise_seed = options.seed;
  return scene;
}

namespace {

// Is the whole board (squares and border) inside the image with the margin, in front of
// the camera and not seen too obliquely?
bool BoardFitsImage(const ChessboardScenarioOptions& o, const Rigid3d& T_c_board) {
  const double s = o.square_size, m = s + o.board_border;
  const double x0 = -m, y0 = -m, x1 = (o.board_cols - 1) * s + m, y1 = (o.board_rows - 1) * s + m;
  // Sample the outline densely: distortion bends straight edges, so corners alone are not
  // enough near the image border.
  for (int k = 0; k <= 40; ++k) {
    const double a = k / 40.0;
    const std::array<Eigen::Vector3d, 4> outline = {
        Eigen::Vector3d(x0 + a * (x1 - x0), y0, 0), Eigen::Vector3d(x0 + a * (x1 - x0), y1, 0),
        Eigen::Vector3d(x0, y0 + a * (y1 - y0), 0), Eigen::Vector3d(x1, y0 + a * (y1 - y0), 0)};
    for (const Eigen::Vector3d& p_board : outline) {
      const Eigen::Vector3d p_c = T_c_board * p_board;
      if (p_c.z() < 0.05) return false;
      // Beyond the fold the model cannot be trusted (and the renderer shows background).
      const Eigen::Vector2d xy = p_c.head<2>() / p_c.z();
      if (DistortJacobian(o.camera, xy).determinant() <= 0.0) return false;
      const Eigen::Vector2d px = Project(o.camera, p_c);
      if (px.x() < o.image_margin_px || px.y() < o.image_margin_px ||
          px.x() > o.renderer.image_width - 1 - o.image_margin_px ||
          px.y() > o.renderer.image_height - 1 - o.image_margin_px) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

std::vector<Rigid3d> SampleChessboardPoses(const ChessboardScenarioOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  RandomStream random(o.seed, "chessboard_poses");
  const double w = o.renderer.image_width, h = o.renderer.image_height;
  const Eigen::Vector3d centre_board((o.board_cols - 1) * o.square_size / 2.0,
                                     (o.board_rows - 1) * o.square_size / 2.0, 0.0);
  std::vector<Rigid3d> poses;
  for (int k = 0; k < o.num_views; ++k) {
    // Cycle the board centre through a 3x3 grid of image cells so that the views cover the
    // image corners, where radial distortion is largest and best observed (§5.2.2).
    const int cell = k % 9;
    const double cu0 = (cell % 3) * w / 3.0, cv0 = (cell / 3) * h / 3.0;
    bool found = false;
    for (int attempt = 0; attempt < 2000 && !found; ++attempt) {
      const Eigen::Vector2d pixel(random.Uniform(cu0, cu0 + w / 3.0), random.Uniform(cv0, cv0 + h / 3.0));
      Eigen::Vector3d ray;
      if (!Unproject(o.camera, pixel, &ray)) continue;
      // Later attempts lean towards far boards, which fit into the corner cells.
      const double lo = o.min_distance + (o.max_distance - o.min_distance) * std::min(1.0, attempt / 1000.0);
      const double distance = random.Uniform(lo, o.max_distance);
      const Eigen::Vector3d p_c_centre = ray.normalized() * distance;
      // Tilt about an axis in the board plane, then roll about the normal; the board normal
      // (z) points away from the camera like OpenCV's object frame seen from the front.
      const double axis_angle = random.Uniform(0.0, 2.0 * M_PI);
      const double tilt = random.Uniform(0.0, o.max_tilt);
      const double roll = random.Uniform(-o.max_roll, o.max_roll);
      const Eigen::Vector3d axis(std::cos(axis_angle), std::sin(axis_angle), 0.0);
      const Eigen::Matrix3d R_c_board =
          ExpSO3<double>(Eigen::Vector3d(axis * tilt)) * ExpSO3<double>(Eigen::Vector3d(0.0, 0.0, roll));
      const Rigid3d T_c_board(R_c_board, Eigen::Vector3d(p_c_centre - R_c_board * centre_board));
      if (!BoardFitsImage(o, T_c_board)) continue;
      poses.push_back(T_c_board);
      found = true;
    }
    if (!found) {
      throw std::runtime_error("chessboard scenario: no board pose fits the image for view " +
                               std::to_string(k) + " (board too large for the distances?)");
    }
  }
  return poses;
}

Dataset MakeChessboardIntrinsicsDataset(const ChessboardScenarioOptions& o,
                                        std::vector<ChessboardView>* views) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  const RobotModel robot = RobotModel::LittleDog();
  const Rigid3d T_b_c = robot.T_b_c();
  const Rigid3d T_w_c = o.T_w_b * T_b_c;
  const std::vector<Rigid3d> poses = SampleChessboardPoses(o);
  const CameraRenderer renderer(o.camera, o.renderer);
  RandomStream photometric_random(o.seed, "chessboard_photometric");

  Dataset d;
  d.info.robot = "littledog";
  d.info.scenario = "chessboard_intrinsics";
  d.info.seed = o.seed;
  d.info.rates_hz["cam0"] = 1.0 / o.frame_period_s;
  d.info.notes = "Robot on a stand, chessboard " + std::to_string(o.board_cols) + "x" +
                 std::to_string(o.board_rows) + " inner corners of " + std::to_string(o.square_size) +
                 " m in front of cam0 (intrinsic calibration, "
                 "thesis 5.2.2).";
  d.joint_names = robot.joint_names();
  if (views) views->clear();
  for (size_t k = 0; k < poses.size(); ++k) {
    const int64_t t_ns = static_cast<int64_t>(std::llround(k * o.frame_period_s * 1e9));
    const Rigid3d T_w_board = T_w_c * poses[k];
    PhotometricOptions photometric = o.photometric;
    photometric.gain *= 1.0 + photometric_random.Uniform(-o.gain_jitter, o.gain_jitter);
    photometric.noise_seed = o.seed * 1000003ull + k + 1;
    FrameImage image;
    image.pixels = renderer.Render(MakeChessboardScene(o, T_w_board), T_w_c, photometric);
    char name[32];
    std::snprintf(name, sizeof(name), "%06zu.png", k);
    d.frames.push_back(CameraFrame{t_ns, name, std::nullopt});
    d.frame_images.push_back(std::move(image));

    JointSample joints;
    joints.t_ns = t_ns;
    joints.q = Eigen::VectorXd::Zero(robot.num_joints());
    d.joints.push_back(joints);
    MocapSample body{t_ns, kMocapBodyObject, o.T_w_b.t, o.T_w_b.q};
    MocapSample board{t_ns, "chessboard", T_w_board.t, T_w_board.q.normalized()};
    d.mocap.push_back(body);
    d.mocap.push_back(board);
    if (views) views->push_back(ChessboardView{t_ns, poses[k], T_w_board});
  }

  Calibration truth;
  truth.camera = ToIntrinsics(o.camera, o.renderer.image_width, o.renderer.image_height);
  truth.T_b_c = StoredTransform{T_b_c.t, T_b_c.q.normalized()};
  truth.td_s = 0.0;
  d.truth.calibration = truth;

  RandomStream nominal_random(o.seed, "chessboard_nominal_camera");
  const PinholeRadtand nominal =
      PerturbedIntrinsics(o.camera, o.nominal_focal_error, o.nominal_principal_point_error_px,
                          o.nominal_distortion_error, &nominal_random);
  d.calibration = truth;
  d.calibration.camera = ToIntrinsics(nominal, o.renderer.image_width, o.renderer.image_height);
  return d;
}

}  // namespace freedog
