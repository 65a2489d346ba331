# Tests of the camera renderer and the chessboard scenario (datasets/sim/camera_renderer.cmake).
# Included from tests/sim/CMakeLists.txt.
freedog_add_test(sim_camera_renderer_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/camera_renderer_test.cc
  DEPS freedog::sim freedog::vision)

freedog_add_test(sim_chessboard_scenario_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/chessboard_scenario_test.cc
  DEPS freedog::sim freedog::vision freedog::datasets)
# The end-to-end test runs the calibration tool on a written dataset.
if(TARGET freedog-calibrate)
  target_compile_definitions(sim_chessboard_scenario_test PRIVATE
    FREEDOG_CALIBRATE_BIN="$<TARGET_FILE:freedog-calibrate>")
  add_dependencies(sim_chessboard_scenario_test freedog-calibrate)
endif()

# The coloured-band detector scored on rendered marker_boxes frames (datasets/sim/marker_scenario.h).
freedog_add_test(sim_marker_boxes_detection_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/marker_boxes_detection_test.cc
  DEPS freedog::sim freedog::vision)

# AprilTags rendered from the families' codes and detected (vision/apriltag_detector.h).
freedog_add_test(sim_apriltag_render_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/apriltag_render_test.cc
  DEPS freedog::sim freedog::vision)

# Marker pose at 1 m from rendered markers (vision/marker_pose.h).
freedog_add_test(sim_marker_pose_render_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/marker_pose_render_test.cc
  DEPS freedog::sim freedog::vision)

# Detect-then-track on a rendered sequence (vision/marker_tracker.h).
freedog_add_test(sim_marker_tracker_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/marker_tracker_test.cc
  DEPS freedog::sim freedog::vision)

# Ground rectification and mosaic on rendered ground (vision/ground_rectification.h, §5.3.1).
freedog_add_test(sim_ground_rectification_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/ground_rectification_test.cc
  DEPS freedog::sim freedog::vision)

# Line following on rendered line frames (vision/line_follower.h, §3.3).
freedog_add_test(sim_line_follower_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/line_follower_test.cc
  DEPS freedog::sim freedog::vision)
