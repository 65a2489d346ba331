# freedog::calibration — offline calibration estimates on poses: hand-eye AX = XB and
# AX = ZB (closed forms + Ceres refinement) and readers for the pose lists they take; the
# body-to-camera extrinsic from a mocap-tracked chessboard rig (§5.2.2), which also detects
# the board and solves PnP per frame (hence vision/ and OpenCV's calib3d), its joint
# corner-level refinement with td, and the latency by the thesis' sway procedure (Lucas–Kanade:
# OpenCV's video module).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs calib3d video)
freedog_add_library(calibration
  SOURCES
    hand_eye.cc
    hand_eye_io.cc
    extrinsic_calibration.cc
    extrinsic_refinement.cc
    latency_calibration.cc
  DEPS
    freedog::estimation
    freedog::datasets
    freedog::kinematics
    freedog::vision
    Eigen3::Eigen
    Ceres::ceres
    ${OpenCV_LIBS}
)
