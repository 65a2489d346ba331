# freedog::datasets — measurement types, the on-disk dataset format (dataset.h) with its
# validating reader and atomic writer, calibration.yaml (camera intrinsics as vision defines
# them), TUM trajectories, time-ordered replay and a synthetic example dataset. The simulator
# (datasets/sim/, freedog::sim and freedog::sim_render) sits above it and is added by the
# top-level CMakeLists.txt.
set(_datasets_sources
  atomic_file.cc
  calibration.cc
  csv_reader.cc
  dataset_error.cc
  dataset_reader.cc
  dataset_writer.cc
  example_dataset.cc
  marker_map.cc
  fault_injection.cc
  measurements.cc
  options_io.cc
  number_format.cc
  png_file.cc
  random_stream.cc
  recording.cc
  replay.cc
  robot_order.cc
  tum_trajectory.cc
  yaml_fields.cc
  dataset_compare.cc
)

freedog_add_library(datasets
  SOURCES ${_datasets_sources}
  DEPS
    freedog::kinematics
    freedog::vision
    Eigen3::Eigen
    yaml-cpp
    nlohmann_json::nlohmann_json
    ${OpenCV_LIBS}
    glog::glog
)
