# Test programs mirror the module folders (tests/sim/ holds datasets/sim/'s).
add_subdirectory(kinematics)
add_subdirectory(vision)
add_subdirectory(datasets)
add_subdirectory(sim)
add_subdirectory(estimation)
add_subdirectory(apps)
add_subdirectory(online)
