#include "kinematics/robot_model.h"

#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <console_bridge/console.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include "kinematics/leg_ik.h"
#include "kinematics/leg_kinematics.h"

#ifndef FREEDOG_DATA_DIR
#define FREEDOG_DATA_DIR "datasets"
#endif

namespace freedog {
namespace {

const char* const kBodyLink = "body";
const char* const kCameraLink = "camera";
const char* const kImuLink = "imu";
const char* const kLegNames[] = {"fl", "fr", "hl", "hr"};

// Collects urdfdom's diagnostics (it reports through console_bridge) so that they end up in
// the exception message instead of on the console.
class CaptureOutput : public console_bridge::OutputHandler {
 public:
  CaptureOutput() { console_bridge::useOutputHandler(this); }
  ~CaptureOutput() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

Rigid3d ToRigid(const urdf::Pose& pose) {
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  return Rigid3d(q.normalized(), Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z));
}

const char* JointTypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

// The sphere of a foot link: collision first (what touches the ground), else visual.
bool FindSphere(const urdf::Link& link, double* radius, Rigid3d* T_link_sphere) {
  auto try_geometry = [&](const urdf::GeometrySharedPtr& g, const urdf::Pose& origin) {
    if (g && g->type == urdf::Geometry::SPHERE) {
      *radius = std::static_pointer_cast<urdf::Sphere>(g)->radius;
      *T_link_sphere = Rigid3d::FromTranslation(ToRigid(origin).t);
      return true;
    }
    return false;
  };
  for (const auto& c : link.collision_array) {
    if (c && try_geometry(c->geometry, c->origin)) return true;
  }
  if (link.collision && try_geometry(link.collision->geometry, link.collision->origin)) return true;
  for (const auto& v : link.visual_array) {
    if (v && try_geometry(v->geometry, v->origin)) return true;
  }
  if (link.visual && try_geometry(link.visual->geometry, link.visual->origin)) return true;
  return false;
}

}  // namespace

// Builds a RobotModel from a parsed urdfdom model; every error names the source.
class RobotModelBuilder {
 public:
  explicit RobotModelBuilder(const std::string& source) : source_(source) {}

  [[noreturn]] void Fail(const std::string& what) const {
    throw RobotModelError("robot model '" + source_ + "': " + what);
  }

  RobotModel Build(const urdf::ModelInterface& urdf) {
    RobotModel model;
    model.source_ = source_;
    model.name_ = urdf.getName();

    const urdf::LinkConstSharedPtr root = urdf.getRoot();
    if (!root) Fail("no root link");
    if (root->name != kBodyLink) {
      Fail("root link is '" + root->name + "', expected a root link named '" + kBodyLink + "'");
    }

    // Only revolute and fixed joints: a floating base plus 12 actuated revolute joints is the
    // model every estimator assumes.
    for (const auto& [name, joint] : urdf.joints_) {
      if (joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::FIXED) {
        Fail("joint '" + name + "' has unsupported type " + JointTypeName(joint->type) +
             " (only revolute and fixed joints are supported)");
      }
    }

    std::set<std::string> leg_joints;
    for (int l = 0; l < 4; ++l) {
      LegModel leg = BuildLeg(urdf, kLegNames[l]);
      leg.first_joint_index = 3 * l;
      for (const JointModel& j : leg.joints) {
        model.joint_names_.push_back(j.name);
        leg_joints.insert(j.name);
      }
      model.foot_names_.push_back(leg.name);
      model.legs_.push_back(leg);
    }
    for (const auto& [name, joint] : urdf.joints_) {
      if (joint->type == urdf::Joint::REVOLUTE && leg_joints.count(name) == 0) {
        Fail("revolute joint '" + name +
             "' is not on a leg (body -> <leg>_foot); it has no place in the joint vector");
      }
    }

    for (const auto& [name, link] : urdf.links_) {
      if (!link->inertial) continue;
      LinkInertia li;
      li.name = name;
      li.mass = link->inertial->mass;
      li.com = ToRigid(link->inertial->origin).t;
      const auto& in = *link->inertial;
      li.inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      model.total_mass_ += li.mass;
      model.link_inertias_.push_back(li);
    }

    // Links rigidly attached to the body (sensors, payload), by a walk over fixed joints.
    std::vector<RobotModel::FixedLink> stack = {{kBodyLink, Rigid3d::Identity()}};
    while (!stack.empty()) {
      RobotModel::FixedLink current = stack.back();
      stack.pop_back();
      model.fixed_links_.push_back(current);
      const urdf::LinkConstSharedPtr link = urdf.getLink(current.name);
      for (const auto& joint : link->child_joints) {
        if (joint->type != urdf::Joint::FIXED) continue;
        stack.push_back(
            {joint->child_link_name, current.T_b_link * ToRigid(joint->parent_to_joint_origin_transform)});
      }
    }
    model.has_camera_ = false;
    for (const auto& f : model.fixed_links_) {
      if (f.name == kCameraLink) model.has_camera_ = true;
    }
    return model;
  }

 private:
  LegModel BuildLeg(const urdf::ModelInterface& urdf, const std::string& leg_name) {
    LegModel leg;
    leg.name = leg_name;
    leg.foot_link = leg_name + "_foot";
    const urdf::LinkConstSharedPtr foot = urdf.getLink(leg.foot_link);
    if (!foot) Fail("missing foot link '" + leg.foot_link + "' (leg " + leg_name + ")");

    // Path body -> foot.
    std::vector<urdf::JointConstSharedPtr> chain;
    for (urdf::LinkConstSharedPtr link = foot; link->name != kBodyLink;) {
      if (!link->parent_joint) Fail("foot link '" + leg.foot_link + "' is not below '" + kBodyLink + "'");
      chain.insert(chain.begin(), link->parent_joint);
      link = urdf.getLink(link->parent_joint->parent_link_name);
      if (!link) Fail("joint '" + chain.front()->name + "' has an unknown parent link");
    }

    std::vector<std::string> revolute_names;
    for (const auto& j : chain) {
      if (j->type == urdf::Joint::REVOLUTE) revolute_names.push_back(j->name);
    }
    if (revolute_names.size() != 3) {
      std::string names;
      for (const auto& n : revolute_names) names += (names.empty() ? "" : ", ") + n;
      Fail("leg " + leg_name + " (" + kBodyLink + " -> " + leg.foot_link + "): found " +
           std::to_string(revolute_names.size()) + " revolute joints" +
           (names.empty() ? std::string() : " (" + names + ")") +
           ", need 3 (hip roll hx, hip pitch hy, knee k)");
    }

    // Fold fixed joints into the next revolute joint's origin, or into T_lower_foot.
    Rigid3d pending = Rigid3d::Identity();
    int next = 0;
    for (const auto& j : chain) {
      const Rigid3d origin = ToRigid(j->parent_to_joint_origin_transform);
      if (j->type == urdf::Joint::FIXED) {
        pending = pending * origin;
        continue;
      }
      JointModel& jm = leg.joints[next++];
      jm.name = j->name;
      jm.T_parent_joint = pending * origin;
      pending = Rigid3d::Identity();
      const Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
      if (!(axis.norm() > 1e-12)) Fail("joint '" + j->name + "' has a zero axis");
      jm.axis = axis.normalized();
      if (!j->limits) Fail("revolute joint '" + j->name + "' has no <limit>");
      jm.lower = j->limits->lower;
      jm.upper = j->limits->upper;
      jm.effort = j->limits->effort;
      jm.velocity = j->limits->velocity;
      jm.child_link = j->child_link_name;
      if (!(jm.lower <= jm.upper)) Fail("joint '" + j->name + "' has lower limit above upper limit");
    }
    Rigid3d T_foot_sphere = Rigid3d::Identity();
    double radius = 0.0;
    FindSphere(*foot, &radius, &T_foot_sphere);
    leg.foot_radius = radius;
    leg.T_lower_foot = pending * T_foot_sphere;
    return leg;
  }

  std::string source_;
};

RobotModel RobotModel::FromUrdfString(const std::string& xml, const std::string& source_name) {
  urdf::ModelInterfaceSharedPtr urdf;
  std::string diagnostics;
  {
    CaptureOutput capture;
    try {
      urdf = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      urdf.reset();
      diagnostics = e.what();
    }
    if (diagnostics.empty()) diagnostics = capture.text();
  }
  if (!urdf) {
    throw RobotModelError("robot model '" + source_name + "': invalid URDF" +
                          (diagnostics.empty() ? std::string() : " (" + diagnostics + ")"));
  }
  return RobotModelBuilder(source_name).Build(*urdf);
}

RobotModel RobotModel::FromUrdfFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw RobotModelError("robot model '" + path + "': cannot open the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw RobotModelError("robot model '" + path + "': read error");
  return FromUrdfString(buffer.str(), path);
}

std::string RobotModel::LittleDogUrdfPath() {
  const char* env = std::getenv("FREEDOG_DATA_DIR");
  const std::string dir = (env != nullptr && *env != '\0') ? std::string(env) : std::string(FREEDOG_DATA_DIR);
  return dir + "/robots/littledog.urdf";
}

RobotModel RobotModel::LittleDog() { return FromUrdfFile(LittleDogUrdfPath()); }

const LegModel& RobotModel::leg(int index) const {
  if (index < 0 || index >= num_legs()) {
    throw RobotModelError("robot model '" + source_ + "': leg index " + std::to_string(index) +
                          " out of range");
  }
  return legs_[index];
}

int RobotModel::joint_index(const std::string& joint_name) const {
  for (size_t i = 0; i < joint_names_.size(); ++i) {
    if (joint_names_[i] == joint_name) return static_cast<int>(i);
  }
  return -1;
}

int RobotModel::leg_index(const std::string& leg_name) const {
  for (size_t i = 0; i < legs_.size(); ++i) {
    if (legs_[i].name == leg_name) return static_cast<int>(i);
  }
  return -1;
}

Eigen::VectorXd RobotModel::joint_lower_limits() const {
  Eigen::VectorXd v(num_joints());
  for (const LegModel& l : legs_) {
    for (int i = 0; i < 3; ++i) v(l.first_joint_index + i) = l.joints[i].lower;
  }
  return v;
}

Eigen::VectorXd RobotModel::joint_upper_limits() const {
  Eigen::VectorXd v(num_joints());
  for (const LegModel& l : legs_) {
    for (int i = 0; i < 3; ++i) v(l.first_joint_index + i) = l.joints[i].upper;
  }
  return v;
}

double RobotModel::link_mass(const std::string& link_name) const {
  for (const LinkInertia& l : link_inertias_) {
    if (l.name == link_name) return l.mass;
  }
  for (const FixedLink& f : fixed_links_) {
    if (f.name == link_name) return 0.0;  // massless link
  }
  for (const LegModel& leg : legs_) {
    if (leg.foot_link == link_name) return 0.0;
  }
  throw RobotModelError("robot model '" + source_ + "': no link '" + link_name + "' with mass properties");
}

Rigid3d RobotModel::FixedLinkPose(const std::string& link_name) const {
  for (const FixedLink& f : fixed_links_) {
    if (f.name == link_name) return f.T_b_link;
  }
  throw RobotModelError("robot model '" + source_ + "': no link '" + link_name +
                        "' attached to the body by fixed joints");
}

std::vector<std::string> RobotModel::fixed_link_names() const {
  std::vector<std::string> names;
  for (const FixedLink& f : fixed_links_) names.push_back(f.name);
  return names;
}

RobotModel RobotModel::WithParameters(const std::vector<LegModel>& legs,
                                      const std::vector<LinkInertia>& link_inertias,
                                      const std::string& source) const {
  auto fail = [&](const std::string& what) {
    throw RobotModelError("robot model '" + source_ + "': WithParameters: " + what);
  };
  if (legs.size() != legs_.size()) fail("expected " + std::to_string(legs_.size()) + " legs");
  for (size_t l = 0; l < legs.size(); ++l) {
    const LegModel& a = legs_[l];
    const LegModel& b = legs[l];
    if (b.name != a.name || b.foot_link != a.foot_link || b.first_joint_index != a.first_joint_index)
      fail("leg " + std::to_string(l) + " is '" + b.name + "', expected '" + a.name + "' in the same layout");
    for (int k = 0; k < 3; ++k) {
      if (b.joints[k].name != a.joints[k].name || b.joints[k].child_link != a.joints[k].child_link)
        fail("joint '" + b.joints[k].name + "' of leg " + a.name + ", expected '" + a.joints[k].name + "'");
      if (!(b.joints[k].lower <= b.joints[k].upper)) fail("joint '" + a.joints[k].name + "' limits reversed");
      if (!(b.joints[k].axis.norm() > 1e-12)) fail("joint '" + a.joints[k].name + "' has a zero axis");
    }
    if (!(b.foot_radius >= 0.0)) fail("leg " + a.name + " has a negative foot radius");
  }
  if (link_inertias.size() != link_inertias_.size())
    fail("expected " + std::to_string(link_inertias_.size()) + " links with mass properties");
  for (size_t i = 0; i < link_inertias.size(); ++i) {
    if (link_inertias[i].name != link_inertias_[i].name)
      fail("link '" + link_inertias[i].name + "', expected '" + link_inertias_[i].name + "'");
    if (!(link_inertias[i].mass >= 0.0)) fail("link '" + link_inertias[i].name + "' has a negative mass");
  }
  RobotModel model = *this;
  model.source_ = source;
  model.legs_ = legs;
  model.link_inertias_ = link_inertias;
  // Summed in the loader's order, so that unchanged masses give the same total bit for bit.
  model.total_mass_ = 0.0;
  for (const LinkInertia& li : model.link_inertias_) model.total_mass_ += li.mass;
  return model;
}

Rigid3d RobotModel::T_b_c() const {
  if (!has_camera_) {
    throw RobotModelError("robot model '" + source_ + "': no '" + kCameraLink +
                          "' link attached to the body by fixed joints");
  }
  return FixedLinkPose(kCameraLink);
}

Rigid3d RobotModel::T_b_i() const {
  for (const FixedLink& f : fixed_links_) {
    if (f.name == kImuLink) return f.T_b_link;
  }
  return Rigid3d::Identity();
}

std::vector<Eigen::Vector3d> RobotModel::NominalStanceFeet(double foot_depth) const {
  std::vector<Eigen::Vector3d> feet;
  for (const LegModel& leg : legs_) {
    // Hip-pitch joint origin in B at q = 0.
    const Eigen::Vector3d p_hy = (leg.joints[0].T_parent_joint * leg.joints[1].T_parent_joint).t;
    feet.emplace_back(p_hy.x(), p_hy.y(), -foot_depth);
  }
  return feet;
}

Eigen::VectorXd RobotModel::NominalStanceJoints(double foot_depth) const {
  const std::vector<Eigen::Vector3d> feet = NominalStanceFeet(foot_depth);
  Eigen::VectorXd q(num_joints());
  for (int l = 0; l < num_legs(); ++l) {
    // Seed at zero: of the in-limit branches, the one nearest the straight leg (hip roll 0,
    // the knee bending the way its limits allow).
    const LegIkResult ik = SolveLegIk(legs_[l], feet[l], Eigen::Vector3d::Zero());
    if (ik.status != LegIkStatus::kOk) {
      throw RobotModelError("robot model '" + source_ + "': nominal stance at depth " +
                            std::to_string(foot_depth) + " m not reachable: " + ik.message);
    }
    q.segment<3>(legs_[l].first_joint_index) = ik.q;
  }
  return q;
}

}  // namespace freedog
