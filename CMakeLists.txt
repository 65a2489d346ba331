cmake_minimum_required(VERSION 3.22)
project(freedog VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the estimators and the simulator are far too slow in Debug to be
# measured, and the test suite leans on them.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs imgproc)
find_package(glog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Ceres 2.1 REQUIRED)

# Where the robot descriptions shipped with the source live; compiled into the libraries
# so that tools and tests find them without a working-directory convention.
set(FREEDOG_DATA_DIR ${CMAKE_SOURCE_DIR}/datasets)

include(cmake/FreedogHelpers.cmake)

# Layers, lowest first; each library uses only those above it in this list (see
# docs/architecture.md, "Layers").
add_subdirectory(kinematics)      # freedog::kinematics
add_subdirectory(vision)          # freedog::vision
add_subdirectory(datasets)        # freedog::datasets
add_subdirectory(datasets/sim)    # freedog::sim_render, freedog::sim
add_subdirectory(estimation)      # freedog::odometry, freedog::estimation, freedog::evaluation
add_subdirectory(online)          # freedog::online (the wire schema, the estimator process)
add_subdirectory(apps)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/bench)
endif()
