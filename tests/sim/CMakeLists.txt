freedog_add_test(sim_sensor_models_test
  SOURCES
    joint_encoder_model_test.cc
    imu_model_test.cc
    imu_increments_test.cc
    foot_force_model_test.cc
    mocap_model_test.cc
  DEPS freedog::sim)

freedog_add_test(sim_mjcf_builder_test
  SOURCES mjcf_builder_test.cc
  DEPS freedog::sim)

freedog_add_test(sim_walk_straight_test
  SOURCES walk_straight_test.cc
  DEPS freedog::sim)

freedog_add_test(sim_crawl_gait_test
  SOURCES crawl_gait_test.cc
  DEPS freedog::sim)

freedog_add_test(sim_walk_rough_test
  SOURCES walk_rough_test.cc
  DEPS freedog::sim)

freedog_add_test(sim_dataset_test
  SOURCES sim_dataset_test.cc
  DEPS freedog::sim freedog::datasets)

# The command-line contract of freedog-sim.
add_test(NAME SimCli.FreedogSimContract
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/freedog_sim_cli_test.sh $<TARGET_FILE:freedog-sim>)

freedog_add_test(sim_trot_gait_test
  SOURCES trot_gait_test.cc
  DEPS freedog::sim)

freedog_add_test(sim_camera_test
  SOURCES sim_camera_test.cc
  DEPS freedog::sim freedog::vision freedog::datasets)

freedog_add_test(sim_scenarios_test
  SOURCES sim_scenarios_test.cc
  DEPS freedog::sim freedog::vision freedog::datasets)

freedog_add_test(sim_crawl_footsteps_test
  SOURCES crawl_footsteps_test.cc
  DEPS freedog::sim)

freedog_add_test(sim_body_oscillation_test
  SOURCES body_oscillation_test.cc
  DEPS freedog::sim)

freedog_add_test(sim_motion_sequence_test
  SOURCES motion_sequence_test.cc
  DEPS freedog::sim)
# The camera renderer (datasets/sim/render/) and the scenarios that use it alone.
freedog_add_test(sim_camera_renderer_test
  SOURCES camera_renderer_test.cc
  DEPS freedog::sim freedog::sim_render freedog::vision)

freedog_add_test(sim_chessboard_scenario_test
  SOURCES chessboard_scenario_test.cc
  DEPS freedog::sim freedog::vision freedog::datasets)
# The end-to-end test runs the calibration tool on a written dataset.
target_compile_definitions(sim_chessboard_scenario_test PRIVATE
  FREEDOG_CALIBRATE_BIN="$<TARGET_FILE:freedog-calibrate>")
add_dependencies(sim_chessboard_scenario_test freedog-calibrate)

# The coloured-band detector scored on rendered marker_boxes frames (datasets/sim/marker_scenario.h).
freedog_add_test(sim_marker_boxes_detection_test
  SOURCES marker_boxes_detection_test.cc
  DEPS freedog::sim freedog::sim_render freedog::vision)

# AprilTags rendered from the families' codes and detected (vision/apriltag_detector.h).
freedog_add_test(sim_apriltag_render_test
  SOURCES apriltag_render_test.cc
  DEPS freedog::sim freedog::sim_render freedog::vision)

# Marker pose at 1 m from rendered markers (vision/marker_pose.h).
freedog_add_test(sim_marker_pose_render_test
  SOURCES marker_pose_render_test.cc
  DEPS freedog::sim freedog::sim_render freedog::vision)

# Detect-then-track on a rendered sequence (vision/marker_tracker.h).
freedog_add_test(sim_marker_tracker_test
  SOURCES marker_tracker_test.cc
  DEPS freedog::sim freedog::sim_render freedog::vision)

# Ground rectification and mosaic on rendered ground (vision/ground_rectification.h, §5.3.1).
freedog_add_test(sim_ground_rectification_test
  SOURCES ground_rectification_test.cc
  DEPS freedog::sim freedog::sim_render freedog::vision)

# Line following on rendered line frames (vision/line_follower.h, §3.3).
freedog_add_test(sim_line_follower_test
  SOURCES line_follower_test.cc
  DEPS freedog::sim freedog::sim_render freedog::vision)

# Line following measured on the frames of a short line_course run against the true offset.
freedog_add_test(sim_line_course_following_test
  SOURCES line_course_following_test.cc
  DEPS freedog::sim freedog::vision freedog::datasets)

freedog_add_test(sim_contact_physics_test
  SOURCES contact_physics_test.cc
  DEPS freedog::sim)

freedog_add_test(sim_terrain_test
  SOURCES terrain_test.cc
  DEPS freedog::sim)

# The robot as built, not as described (datasets/sim/robot_variation.h).
freedog_add_test(sim_robot_variation_test
  SOURCES robot_variation_test.cc
  DEPS freedog::sim)

# marker_walk (the trot round the marker course): the scene, the maps it writes, the detector
# on a rendered frame; DISABLED_MeasureDataset gives the figures of a whole run.
freedog_add_test(sim_marker_walk_test
  SOURCES marker_walk_test.cc
  DEPS freedog::sim freedog::sim_render freedog::vision freedog::datasets)
