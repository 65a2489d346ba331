// The robot model: the kinematic tree of a quadruped read from URDF (urdfdom), reduced to
// what the estimators need: four legs of three revolute joints each, the foot spheres, the
// fixed sensor frames (IMU, camera) and the link masses.
//
// Structure the loader requires (and reports clearly when absent):
//  * a root link named `body` (frame B: x forward, y left, z up);
//  * foot links `fl_foot`, `fr_foot`, `hl_foot`, `hr_foot` (legs in this order everywhere);
//  * on the path body -> foot exactly three revolute joints (hip roll hx, hip pitch hy,
//    knee k, in that order from the body); fixed joints anywhere on the path are folded into
//    the neighbouring transforms;
//  * only revolute and fixed joints in the whole model, and every revolute joint on a leg.
// The foot radius is the foot link's collision sphere (else its visual sphere, else 0, a
// point foot). The foot frame F is the foot link frame moved to the sphere centre (they
// coincide when the sphere has no offset, as in the shipped LittleDog).
#ifndef FREEDOG_KINEMATICS_ROBOT_MODEL_H_
#define FREEDOG_KINEMATICS_ROBOT_MODEL_H_

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinematics/rigid_transform.h"

namespace freedog {

// Thrown by the loaders; the message names the file (or source name) and the problem.
class RobotModelError : public std::runtime_error {
 public:
  explicit RobotModelError(const std::string& message) : std::runtime_error(message) {}
};

// One revolute joint: its frame in the parent link frame at q = 0 (fixed joints between the
// previous revolute joint and this one already composed in), and its unit axis in its own
// frame. The child link frame equals the joint frame rotated by q about the axis.
struct JointModel {
  std::string name;
  Rigid3d T_parent_joint;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double lower = 0.0;  // rad
  double upper = 0.0;  // rad
  // The URDF's effort and velocity limits (N m, rad/s) and the joint's child link: only kept
  // so that WriteUrdf (kinematics/urdf_writer.h) can write the model back.
  double effort = 0.0;
  double velocity = 0.0;
  std::string child_link;
};

// One leg. Joint k's parent frame is the child frame of joint k-1 (the body for joint 0), so
// T_b_f(q) = T_parent_joint[0] R(q0) T_parent_joint[1] R(q1) T_parent_joint[2] R(q2) T_lower_foot.
struct LegModel {
  std::string name;                  // "fl", "fr", "hl", "hr"
  std::string foot_link;             // "fl_foot", ...
  std::array<JointModel, 3> joints;  // hx, hy, k
  Rigid3d T_lower_foot;              // knee child (lower leg) frame -> foot centre frame, fixed
  double foot_radius = 0.0;          // m
  int first_joint_index = 0;         // index of joints[0] in the robot's joint vector
};

// Mass properties of one link, as written in the URDF.
struct LinkInertia {
  std::string name;
  double mass = 0.0;                                  // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      // centre of mass in the link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, in the URDF inertial frame
};

class RobotModel {
 public:
  // Loaders. Throw RobotModelError (message names the file / source name).
  static RobotModel FromUrdfFile(const std::string& path);
  static RobotModel FromUrdfString(const std::string& xml, const std::string& source_name);
  // The LittleDog shipped in datasets/robots/littledog.urdf. The data folder is the
  // FREEDOG_DATA_DIR environment variable if set, else the source tree's datasets/ folder.
  static RobotModel LittleDog();
  // Path of the shipped LittleDog URDF (same lookup as LittleDog()).
  static std::string LittleDogUrdfPath();

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }
  const std::vector<LegModel>& legs() const { return legs_; }
  const LegModel& leg(int index) const;
  int num_legs() const { return static_cast<int>(legs_.size()); }
  int num_joints() const { return static_cast<int>(joint_names_.size()); }
  // {"fl_hx", "fl_hy", "fl_k", "fr_hx", ...}: the order of every joint vector.
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  // {"fl", "fr", "hl", "hr"}.
  const std::vector<std::string>& foot_names() const { return foot_names_; }
  // Index of a joint or a leg by name, -1 if absent.
  int joint_index(const std::string& joint_name) const;
  int leg_index(const std::string& leg_name) const;
  // Joint limits in joint-vector order.
  Eigen::VectorXd joint_lower_limits() const;
  Eigen::VectorXd joint_upper_limits() const;

  // Sum of all link masses (kg), payload included.
  double total_mass() const { return total_mass_; }
  const std::vector<LinkInertia>& link_inertias() const { return link_inertias_; }
  // Mass of a named link; throws RobotModelError if the link is unknown.
  double link_mass(const std::string& link_name) const;

  // Body -> camera (frame C, OpenCV convention). Throws RobotModelError if there is no
  // `camera` link or it is not attached to the body by fixed joints only.
  Rigid3d T_b_c() const;
  // Body -> IMU; identity if there is no `imu` link.
  Rigid3d T_b_i() const;
  bool has_camera() const { return has_camera_; }
  // Body -> any link attached to the body through fixed joints only; throws otherwise.
  Rigid3d FixedLinkPose(const std::string& link_name) const;
  // Names of the links attached to the body through fixed joints only, the body first.
  std::vector<std::string> fixed_link_names() const;

  // A copy of this robot with other numbers in the same structure: the legs (joint origins,
  // axes and limits, knee -> foot transforms, foot radii) and the link mass properties
  // replaced, total_mass() re-summed, the sensor frames kept. For a physically different
  // robot of the same design (the simulator's datasets/sim/robot_variation.h). Throws
  // RobotModelError if a leg, joint or link differs from this robot's by name or order.
  RobotModel WithParameters(const std::vector<LegModel>& legs, const std::vector<LinkInertia>& link_inertias,
                            const std::string& source) const;

  // Depth of the nominal foot centres below the body origin (m). The LittleDog's upper and
  // lower legs are 0.0751 m and 0.102 m long; at 0.14 m the knees bend by about 1.6 rad
  // (hip pitch about 0.79 rad), well inside the limits, and the ground is at -(0.14 + r) = -0.1503 m.
  static constexpr double kNominalFootDepth = 0.14;

  // Nominal standing pose: each foot centre straight below its hip-pitch joint (at q = 0) at
  // `foot_depth` below the body origin, hip roll zero. The knees take the IK branch inside
  // the limits (front and hind knees bend opposite ways on the LittleDog).
  std::vector<Eigen::Vector3d> NominalStanceFeet(double foot_depth = kNominalFootDepth) const;
  // Joint vector (num_joints()) whose forward kinematics gives NominalStanceFeet(foot_depth).
  // Throws RobotModelError if a foot cannot be placed within the joint limits.
  Eigen::VectorXd NominalStanceJoints(double foot_depth = kNominalFootDepth) const;

 private:
  struct FixedLink {
    std::string name;
    Rigid3d T_b_link;
  };

  std::string name_;
  std::string source_;
  std::vector<LegModel> legs_;
  std::vector<std::string> joint_names_;
  std::vector<std::string> foot_names_;
  std::vector<LinkInertia> link_inertias_;
  std::vector<FixedLink> fixed_links_;  // links rigidly attached to the body
  double total_mass_ = 0.0;
  bool has_camera_ = false;

  friend class RobotModelBuilder;
};

}  // namespace freedog

#endif  // FREEDOG_KINEMATICS_ROBOT_MODEL_H_
