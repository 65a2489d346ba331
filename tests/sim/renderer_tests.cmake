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
