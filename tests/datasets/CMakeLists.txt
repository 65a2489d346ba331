freedog_add_test(datasets_test
  SOURCES
    csv_reader_test.cc
    dataset_compare_test.cc
    dataset_io_test.cc
    replay_test.cc
    camera_arrival_test.cc
    tum_trajectory_test.cc
    png_file_test.cc
    options_io_test.cc
    robot_order_test.cc
    marker_map_test.cc
    recording_test.cc
  DEPS
    freedog::datasets
    freedog::kinematics
)

freedog_add_test(datasets_fault_injection_test
  SOURCES fault_injection_test.cc
  DEPS freedog::datasets)
