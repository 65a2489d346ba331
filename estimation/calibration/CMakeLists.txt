# freedog::calibration — offline calibration estimates on poses: hand-eye AX = XB and
# AX = ZB (closed forms + Ceres refinement) and readers for the pose lists they take; the
# body-to-camera extrinsic from a mocap-tracked chessboard rig (§5.2.2), which also detects
# the board and solves PnP per frame (hence vision/ and OpenCV's calib3d).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs calib3d)
freedog_add_library(calibration
  SOURCES
    hand_eye.cc
    hand_eye_io.cc
    extrinsic_calibration.cc
  DEPS
    freedog::datasets
    freedog::kinematics
    freedog::vision
    Eigen3::Eigen
    Ceres::ceres
    ${OpenCV_LIBS}
)
