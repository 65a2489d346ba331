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

freedog_add_test(sim_dataset_test
  SOURCES sim_dataset_test.cc
  DEPS freedog::sim freedog::datasets)

# The command-line contract of freedog-sim (built by apps/ when the simulator exists).
if(TARGET freedog-sim)
  add_test(NAME SimCli.FreedogSimContract
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/freedog_sim_cli_test.sh $<TARGET_FILE:freedog-sim>)
endif()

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
include(${CMAKE_CURRENT_SOURCE_DIR}/renderer_tests.cmake)

# Line following measured on the frames of a short line_course run against the true offset.
freedog_add_test(sim_line_course_following_test
  SOURCES line_course_following_test.cc
  DEPS freedog::sim freedog::vision freedog::datasets)
