find_package(Ceres REQUIRED)

freedog_add_test(vision_camera_model_test
  SOURCES camera_model_test.cc
  DEPS freedog::vision Ceres::ceres)

freedog_add_test(vision_intrinsic_calibration_test
  SOURCES intrinsic_calibration_test.cc
  DEPS freedog::vision)

# Runs the built freedog-calibrate on synthetic images (bad input, exit codes, output file).
freedog_add_test(vision_freedog_calibrate_test
  SOURCES freedog_calibrate_test.cc
  DEPS freedog::vision freedog::datasets)
target_compile_definitions(vision_freedog_calibrate_test PRIVATE
  FREEDOG_CALIBRATE_BIN="$<TARGET_FILE:freedog-calibrate>")
add_dependencies(vision_freedog_calibrate_test freedog-calibrate)

# Coloured-band markers (§5.4.1): library, YAML, detector on synthetic frames.
freedog_add_test(vision_color_band_detector_test
  SOURCES color_band_detector_test.cc
  DEPS freedog::vision)

# Marker pose by PnP with reprojection errors and covariance (§5.4.2).
freedog_add_test(vision_marker_pose_test
  SOURCES marker_pose_test.cc
  DEPS freedog::vision)

# Förstner's corner covariance (the covariance the detectors report with their corners).
freedog_add_test(vision_corner_covariance_test
  SOURCES corner_covariance_test.cc
  DEPS freedog::vision)
