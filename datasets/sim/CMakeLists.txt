# freedog::sim — the MuJoCo LittleDog simulator: MJCF generated from the robot model, the
# crawl and trot controllers, sensor models (encoders with backlash, IMU, foot force, mocap,
# the camera's timing), truth, and the scenarios that write datasets. Above vision and the
# dataset core; the camera images come from freedog::sim_render (render/).
find_package(mujoco REQUIRED)

# Debian's libmujoco-dev 2.2.2 exports /usr/include/libqhull_r/ as an include directory of
# mujoco::mujoco although only libqhull-dev provides it, and CMake refuses a target with a
# missing include path. MuJoCo's public headers do not include qhull, so drop such entries.
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mujoco_existing_includes "")
foreach(_dir IN LISTS _mujoco_includes)
  if(EXISTS "${_dir}")
    list(APPEND _mujoco_existing_includes "${_dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_existing_includes}")

add_subdirectory(render)

freedog_add_library(sim
  SOURCES
    joint_encoder_model.cc
    imu_model.cc
    imu_increments.cc
    foot_force_model.cc
    mocap_model.cc
    mjcf_builder.cc
    robot_variation.cc
    mujoco_robot.cc
    contact_truth.cc
    body_motion.cc
    body_oscillation.cc
    motion_sequence.cc
    crawl_gait.cc
    heading_controller.cc
    terrain.cc
    trot_gait.cc
    pure_pursuit_steering.cc
    sim_camera_options.cc
    camera_frame_schedule.cc
    sim_scene.cc
    sim_camera.cc
    sim_scenario_options.cc
    simulation.cc
    chessboard_scenario.cc
    marker_scenario.cc
    marker_course.cc
  DEPS
    freedog::kinematics
    freedog::datasets
    freedog::sim_render
    freedog::vision
    mujoco::mujoco
    Eigen3::Eigen
    glog::glog
)

