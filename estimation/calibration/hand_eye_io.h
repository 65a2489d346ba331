// Pose lists for hand-eye calibration (hand_eye.h): freedog's own text format and the two
// files of Amy Tabb's robot-world hand-eye datasets (Tabb & Ahmad Yousef 2017; the files
// OpenCV's hand-eye regression tests read). Every reader converts to SI metres, checks every
// field, and on the first problem throws HandEyeIoError naming the file, the 1-based line
// and the field; nothing is returned partially.
//
// freedog pose list, one pose per line:
//     stop px py pz qw qx qy qz
//   `stop` an integer key (a stop index or a t_ns stamp) shared by the body and the camera
//   file; p in metres; q a unit quaternion (|q| within 1e-3 of 1; normalised on reading).
//   Fields separated by spaces, tabs or commas; '#' starts a comment; blank lines are
//   skipped. Keys must be unique within a file; a body file and a camera file must list the
//   same keys (in any order). The body file holds T_w_b (the body/gripper pose in the world/
//   robot base: p_w = T_w_b p_b), the camera file T_c_t (the target/board pose in the camera:
//   p_c = T_c_t p_t).
#ifndef FREEDOG_ESTIMATION_CALIBRATION_HAND_EYE_IO_H_
#define FREEDOG_ESTIMATION_CALIBRATION_HAND_EYE_IO_H_

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "kinematics/rigid_transform.h"

namespace freedog {

class HandEyeIoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct KeyedPose {
  int64_t key = 0;
  Rigid3d pose;
};

// Reads a freedog pose list (format above).
std::vector<KeyedPose> ReadPoseList(const std::string& path);

// Writes a freedog pose list (17 significant digits, exact round trip); throws
// HandEyeIoError if the file cannot be written. Not atomic: for test and tool inputs.
void WritePoseList(const std::string& path, const std::vector<KeyedPose>& poses,
                   const std::string& comment = "");

// Pairs two lists by key, in the order of `first`; throws when a key is in one list only
// (naming it and both files).
void PairPoseLists(const std::vector<KeyedPose>& first, const std::string& first_name,
                   const std::vector<KeyedPose>& second, const std::string& second_name,
                   std::vector<Rigid3d>* first_poses, std::vector<Rigid3d>* second_poses,
                   std::vector<int64_t>* keys = nullptr);

// Tabb's robot_cali.txt: the count, then that many row-major 4×4 matrices B_i = T_gripper_base
// (millimetres; converted to metres). The bottom row must be 0 0 0 1 and the rotation
// orthonormal within 1e-3 (it is projected onto SO(3)).
std::vector<Rigid3d> ReadTabbRobotPoses(const std::string& path);

// Tabb's cali.txt: the count, then one line per image: name, the 3×3 camera matrix, the 3×3
// rotation and the translation (mm) of the board in the camera, A_i = T_camera_board, then 8
// distortion numbers. Returns A_i in metres; `names` receives the image names.
std::vector<Rigid3d> ReadTabbCameraPoses(const std::string& path, std::vector<std::string>* names = nullptr);

// Tabb's rwhe_*/transformations.txt: "X", a 4×4, "Z" (optionally followed by a number), a
// 4×4 (millimetres; converted to metres).
void ReadTabbTransformations(const std::string& path, Rigid3d* X, Rigid3d* Z);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_CALIBRATION_HAND_EYE_IO_H_
