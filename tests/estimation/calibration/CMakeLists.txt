# Tests of freedog::calibration (estimation/calibration/).
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d)

# Where real recordings live; the tests that read them skip when the folder is absent. The
# environment variable of the same name overrides it at run time.
set(FREEDOG_REALDATA_DIR "${CMAKE_SOURCE_DIR}/../shared/realdata" CACHE PATH
    "Folder holding real datasets (tabb-rwhe-dataset1/ ...) for the real-data tests")

# Closed forms, refinement, Jacobians, covariance, unobservable input, pose-file readers.
freedog_add_test(calibration_hand_eye_test
  SOURCES hand_eye_test.cc
  DEPS freedog::calibration Ceres::ceres)

# OpenCV's hand-eye protocol (reimplemented), ours against cv::calibrateHandEye's five methods
# and cv::calibrateRobotWorldHandEye's two.
freedog_add_test(calibration_hand_eye_opencv_protocol_test
  SOURCES hand_eye_opencv_protocol_test.cc
  DEPS freedog::calibration ${OpenCV_LIBS})

# Amy Tabb's robot-world hand-eye dataset 1 (skips without it).
freedog_add_test(calibration_hand_eye_tabb_test
  SOURCES hand_eye_tabb_test.cc
  DEPS freedog::calibration)
target_compile_definitions(calibration_hand_eye_tabb_test PRIVATE
  FREEDOG_REALDATA_DIR="${FREEDOG_REALDATA_DIR}")

# freedog-calibrate hand-eye as a process: a good run, bad input (message, no output file).
freedog_add_test(calibration_freedog_calibrate_hand_eye_test
  SOURCES freedog_calibrate_hand_eye_test.cc
  DEPS freedog::calibration yaml-cpp)
target_compile_definitions(calibration_freedog_calibrate_hand_eye_test PRIVATE
  FREEDOG_CALIBRATE_BIN="$<TARGET_FILE:freedog-calibrate>")
add_dependencies(calibration_freedog_calibrate_hand_eye_test freedog-calibrate)

# Extrinsic T_b_c (§5.2.2): mocap interpolation, the thesis' RANSAC averaging with outliers,
# and a 5 s simulated wiggle_extrinsic on which the baseline, ours and OpenCV's Park recover
# the true mount; the joint corner-level refinement with T_b_c, td and the rig offset free on
# the same wiggle (a far start, mis-ordered corners, refusals).
freedog_add_test(calibration_extrinsic_test
  SOURCES extrinsic_calibration_test.cc extrinsic_refinement_test.cc
  DEPS freedog::calibration freedog::sim)

# freedog-calibrate extrinsics as a process: a short simulated wiggle (YAML and report), bad
# datasets (message, no output files).
freedog_add_test(calibration_freedog_calibrate_extrinsics_test
  SOURCES freedog_calibrate_extrinsics_test.cc
  DEPS freedog::datasets freedog::sim yaml-cpp)
target_compile_definitions(calibration_freedog_calibrate_extrinsics_test PRIVATE
  FREEDOG_CALIBRATE_BIN="$<TARGET_FILE:freedog-calibrate>")
add_dependencies(calibration_freedog_calibrate_extrinsics_test freedog-calibrate)

# Latency (§5.2.3): the phase offset on synthetic curves, and short simulated sways (usb
# −60 ms, firewire +30 ms) through the thesis procedure and the joint refinement.
freedog_add_test(calibration_latency_test
  SOURCES latency_calibration_test.cc
  DEPS freedog::calibration freedog::sim)

# freedog-calibrate latency as a process: a short simulated sway (YAML, report, PNG), a still
# one and a missing dataset (message, no output files).
freedog_add_test(calibration_freedog_calibrate_latency_test
  SOURCES freedog_calibrate_latency_test.cc
  DEPS freedog::datasets freedog::sim yaml-cpp)
target_compile_definitions(calibration_freedog_calibrate_latency_test PRIVATE
  FREEDOG_CALIBRATE_BIN="$<TARGET_FILE:freedog-calibrate>")
add_dependencies(calibration_freedog_calibrate_latency_test freedog-calibrate)

# freedog-calibrate all as a process: stills, a short wiggle and a short sway into one
# calibration.yaml with 1σ (and a refusal that writes nothing).
freedog_add_test(calibration_freedog_calibrate_all_test
  SOURCES freedog_calibrate_all_test.cc
  DEPS freedog::datasets freedog::sim)
target_compile_definitions(calibration_freedog_calibrate_all_test PRIVATE
  FREEDOG_CALIBRATE_BIN="$<TARGET_FILE:freedog-calibrate>")
add_dependencies(calibration_freedog_calibrate_all_test freedog-calibrate)
