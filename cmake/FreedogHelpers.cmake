# freedog_add_library(<module> SOURCES ... DEPS ...)
# One static library per module folder, aliased as freedog::<module>; includes are written
# from the repository root ("kinematics/leg_kinematics.h").
function(freedog_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(freedog_${name} STATIC ${ARG_SOURCES})
  add_library(freedog::${name} ALIAS freedog_${name})
  target_include_directories(freedog_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(freedog_${name} PUBLIC ${ARG_DEPS})
  set_target_properties(freedog_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# freedog_add_test(<name> SOURCES ... DEPS ...)
# A GoogleTest executable registered with ctest test by test (gtest_discover_tests), so that
# ctest's summary counts individual tests and --output-on-failure shows the failing one.
function(freedog_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  include(GoogleTest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "FREEDOG_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()
