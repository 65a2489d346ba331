// A 5 s wiggle_extrinsic (4 s of wiggle, 0.5 s standing either side: ~75 frames at 15 fps,
// about 4 s to simulate and render), simulated once per test binary, with calibrated
// intrinsics and td in calibration.yaml (nominal errors off: extrinsic calibration follows the
// intrinsic (§5.2.2) and latency (§5.2.3) calibrations).
#ifndef FREEDOG_TESTS_ESTIMATION_CALIBRATION_SHORT_WIGGLE_H_
#define FREEDOG_TESTS_ESTIMATION_CALIBRATION_SHORT_WIGGLE_H_

#include "datasets/sim/simulation.h"
#include "kinematics/robot_model.h"

namespace freedog {

inline const SimResult& ShortWiggle() {
  static const SimResult sim = [] {
    SimScenarioOptions options = ScenarioPreset("wiggle_extrinsic");
    options.oscillation.duration_s = 4.0;
    options.camera_options.nominal_focal_error = 0.0;
    options.camera_options.nominal_principal_point_error_px = 0.0;
    options.camera_options.nominal_distortion_error = 0.0;
    options.camera_options.nominal_td_error_s = 0.0;
    return RunSimulation(RobotModel::LittleDog(), options, 0);
  }();
  return sim;
}

}  // namespace freedog

#endif  // FREEDOG_TESTS_ESTIMATION_CALIBRATION_SHORT_WIGGLE_H_
