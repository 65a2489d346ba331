// The intrinsic-calibration scenario (§5.2.2, "capturing frames of a chessboard of known
// geometry"): the robot stands still on a stand while a chessboard is held in front of its
// camera in varied poses; each pose gives one rendered still. The dataset carries the true
// intrinsics in truth/calibration.yaml and a perturbed, nominal camera (what one would
// start from: the lens' data sheet) in calibration.yaml.
#ifndef FREEDOG_DATASETS_SIM_CHESSBOARD_SCENARIO_H_
#define FREEDOG_DATASETS_SIM_CHESSBOARD_SCENARIO_H_

#include <cstdint>
#include <string>
#include <vector>

#include "datasets/dataset.h"
#include "datasets/sim/render/camera_renderer.h"
#include "datasets/sim/render/render_scene.h"
#include "kinematics/rigid_transform.h"
#include "vision/camera_model.h"

namespace freedog {

// The camera of the scenario: a 640x480 sensor behind a wide-ish lens with the barrel
// distortion of a small board-camera lens (fx ≈ fy ≈ 520, k1 ≈ -0.25, k2 ≈ 0.08).
PinholeRadtand DefaultChessboardScenarioCamera();

// Its sensor: 1 grey level of noise, linear response.
PhotometricOptions DefaultChessboardScenarioPhotometric();

struct ChessboardScenarioOptions {
  uint64_t seed = 1;
  // Stills to render; every one shows the complete board (poses are resampled until the
  // board and its border are inside the image).
  int num_views = 24;
  // Time between stills [s]; stamps start at 0.
  double frame_period_s = 0.5;

  PinholeRadtand camera = DefaultChessboardScenarioCamera();  // the truth
  // Renderer image size and anti-aliasing (CameraRendererOptions defaults: 640x480, 3x3).
  CameraRendererOptions renderer;

  // The board: 9x6 inner corners of 25 mm (25 x 17.5 cm of squares); at 0.3–0.6 m it spans
  // 40–85 % of the image width, large enough for accurate corners and small enough to be
  // moved into the image corners, where the distortion is observable.
  int board_cols = 9;
  int board_rows = 6;
  double square_size = 0.025;   // [m]
  double board_border = 0.015;  // white margin [m]

  // Board pose distribution, in the camera frame.
  double min_distance = 0.30;  // distance of the board centre from the camera [m]
  double max_distance = 0.60;
  double max_tilt = 0.785;  // angle of the board normal from the optical axis [rad] (45°)
  double max_roll = 0.35;   // rotation about the board normal [rad] (±20°)
  // The board (with its border) must stay this far inside the image [px].
  double image_margin_px = 8.0;

  // Sensor effects per still: noise, gain jitter uniform in [1 - gain_jitter, 1 + gain_jitter]
  // around photometric.gain (exposure changes as the board moves).
  PhotometricOptions photometric = DefaultChessboardScenarioPhotometric();
  double gain_jitter = 0.1;

  // Nominal camera in calibration.yaml: focal lengths scaled by 1 + U(-1, 1) *
  // nominal_focal_error, principal point shifted by U(-1, 1) * nominal_principal_point_error_px,
  // distortion coefficients scaled by 1 + U(-1, 1) * nominal_distortion_error.
  double nominal_focal_error = 0.03;
  double nominal_principal_point_error_px = 8.0;
  double nominal_distortion_error = 0.3;

  // Where the robot stands (on a stand, so that the ground behind the board is far below).
  Rigid3d T_w_b = Rigid3d::FromTranslation(Eigen::Vector3d(0.0, 0.0, 0.6));

  bool IsValid(std::string* error) const;
};

// One still's truth, for tests and later extrinsic calibration.
struct ChessboardView {
  int64_t t_ns = 0;
  Rigid3d T_c_board;  // board in the camera frame
  Rigid3d T_w_board;
};

// The scene of the scenario (ground far below, one chessboard at T_w_board).
RenderScene MakeChessboardScene(const ChessboardScenarioOptions& options, const Rigid3d& T_w_board);

// The board poses the scenario uses (deterministic per seed), in the camera frame.
std::vector<Rigid3d> SampleChessboardPoses(const ChessboardScenarioOptions& options);

// The dataset: dataset.yaml (scenario "chessboard_intrinsics"), joints.csv (the robot
// standing still, zero angles), mocap.csv ("body" and "chessboard" at every still),
// cam0/ stills, calibration.yaml with the nominal camera, truth/calibration.yaml with the
// true one (both with the robot model's T_b_c and td_s = 0). Deterministic per seed.
// Throws std::invalid_argument for invalid options, std::runtime_error when the pose
// constraints cannot be met. `views` (optional) receives the truth of every still.
Dataset MakeChessboardIntrinsicsDataset(const ChessboardScenarioOptions& options,
                                        std::vector<ChessboardView>* views = nullptr);

}  // namespace freedog

#endif  // FREEDOG_DATASETS_SIM_CHESSBOARD_SCENARIO_H_
