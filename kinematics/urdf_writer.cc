#include "kinematics/urdf_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

namespace freedog {
namespace {

// Shortest text that reads back as the same double; "+ 0.0" turns -0 into 0.
std::string Num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v + 0.0);
  return buffer;
}

std::string Vec(const Eigen::Vector3d& v) { return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z()); }

// URDF's rpy: fixed axes, R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d RollPitchYaw(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  if (std::abs(R(2, 0)) > 1.0 - 1e-12) {
    // Gimbal lock: only roll - yaw (or roll + yaw) is defined; put it all in roll.
    return Eigen::Vector3d(std::atan2(-R(1, 2), R(1, 1)), pitch, 0.0);
  }
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0)));
}

std::string Origin(const Rigid3d& T) {
  return "<origin xyz=\"" + Vec(T.t) + "\" rpy=\"" + Vec(RollPitchYaw(T.q)) + "\"/>";
}

std::string Inertial(const LinkInertia& li, const std::string& indent) {
  const Eigen::Matrix3d& I = li.inertia;
  return indent + "<inertial>\n" + indent + "  <origin xyz=\"" + Vec(li.com) + "\" rpy=\"0 0 0\"/>\n" +
         indent + "  <mass value=\"" + Num(li.mass) + "\"/>\n" + indent + "  <inertia ixx=\"" + Num(I(0, 0)) +
         "\" ixy=\"" + Num(I(0, 1)) + "\" ixz=\"" + Num(I(0, 2)) + "\" iyy=\"" + Num(I(1, 1)) + "\" iyz=\"" +
         Num(I(1, 2)) + "\" izz=\"" + Num(I(2, 2)) + "\"/>\n" + indent + "</inertial>\n";
}

}  // namespace

std::string WriteUrdf(const RobotModel& robot, const std::string& comment) {
  std::map<std::string, const LinkInertia*> inertia_of;
  for (const LinkInertia& li : robot.link_inertias()) inertia_of[li.name] = &li;
  std::set<std::string> written;
  auto link = [&](const std::string& name, const std::string& extra = "") {
    written.insert(name);
    std::string text = "  <link name=\"" + name + "\">\n";
    auto it = inertia_of.find(name);
    if (it != inertia_of.end()) text += Inertial(*it->second, "    ");
    return text + extra + "  </link>\n";
  };

  std::ostringstream xml;
  xml << "<?xml version=\"1.0\"?>\n";
  if (!comment.empty()) {
    // "--" may not appear inside an XML comment.
    std::string text = comment;
    for (size_t i = text.find("--"); i != std::string::npos; i = text.find("--", i))
      text.replace(i, 2, "- -");
    xml << "<!--\n" << text << "\n-->\n";
  }
  xml << "<robot name=\"" << robot.name() << "\">\n";
  // The fixed links by name, the body first: the loader's order follows the URDF's tree,
  // which the written file flattens, and a model read back must write the same text.
  std::vector<std::string> fixed = robot.fixed_link_names();
  std::sort(fixed.begin(), fixed.end(), [](const std::string& a, const std::string& b) {
    return (a == "body") != (b == "body") ? a == "body" : a < b;
  });
  for (const std::string& name : fixed) {
    xml << link(name);
    if (name == "body") continue;
    xml << "  <joint name=\"" << name << "_joint\" type=\"fixed\">\n    <parent link=\"body\"/>\n"
        << "    <child link=\"" << name << "\"/>\n    " << Origin(robot.FixedLinkPose(name))
        << "\n  </joint>\n";
  }
  for (const LegModel& leg : robot.legs()) {
    std::string parent = "body";
    for (const JointModel& j : leg.joints) {
      xml << link(j.child_link) << "  <joint name=\"" << j.name << "\" type=\"revolute\">\n"
          << "    <parent link=\"" << parent << "\"/>\n    <child link=\"" << j.child_link << "\"/>\n    "
          << Origin(j.T_parent_joint) << "\n    <axis xyz=\"" << Vec(j.axis) << "\"/>\n"
          << "    <limit lower=\"" << Num(j.lower) << "\" upper=\"" << Num(j.upper) << "\" effort=\""
          << Num(j.effort) << "\" velocity=\"" << Num(j.velocity) << "\"/>\n  </joint>\n";
      parent = j.child_link;
    }
    // The foot link frame is the sphere centre F (the model folded any sphere offset into
    // T_lower_foot), so the sphere sits at the link origin. Radius 0 is a point foot.
    const std::string sphere = leg.foot_radius > 0.0
                                   ? "    <collision>\n      <geometry><sphere radius=\"" +
                                         Num(leg.foot_radius) + "\"/></geometry>\n    </collision>\n"
                                   : "";
    xml << link(leg.foot_link, sphere) << "  <joint name=\"" << leg.foot_link << "_joint\" type=\"fixed\">\n"
        << "    <parent link=\"" << parent << "\"/>\n    <child link=\"" << leg.foot_link << "\"/>\n    "
        << Origin(leg.T_lower_foot) << "\n  </joint>\n";
  }
  xml << "</robot>\n";
  for (const LinkInertia& li : robot.link_inertias()) {
    if (written.count(li.name) == 0) {
      throw RobotModelError("WriteUrdf: robot model '" + robot.source() + "': link '" + li.name +
                            "' has mass properties but is neither on a leg nor fixed to the body");
    }
  }
  return xml.str();
}

}  // namespace freedog
