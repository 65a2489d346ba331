# The camera renderer, the chessboard and marker_boxes scenarios, part of freedog::sim (included at the end
# of datasets/sim/CMakeLists.txt). They need no MuJoCo, only the camera model of freedog::vision.
target_sources(freedog_sim PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/camera_renderer.cc
  ${CMAKE_CURRENT_LIST_DIR}/render_scene.cc
  ${CMAKE_CURRENT_LIST_DIR}/chessboard_scenario.cc
  ${CMAKE_CURRENT_LIST_DIR}/marker_scenario.cc
)
target_link_libraries(freedog_sim PUBLIC freedog::vision ${OpenCV_LIBS})
