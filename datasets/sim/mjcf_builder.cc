#include "datasets/sim/mjcf_builder.h"

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "datasets/number_format.h"
#include "datasets/sim/terrain.h"
#include "kinematics/gravity.h"

namespace freedog {
namespace {

// Shortest exact text of a double, so the MJCF reproduces the model's numbers bit for bit.
std::string Num(double v) { return FormatDouble(v); }

std::string Vec(const Eigen::Vector3d& v) { return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z()); }

// MJCF quaternions are w x y z.
std::string Quat(const Eigen::Quaterniond& q) {
  return Num(q.w()) + " " + Num(q.x()) + " " + Num(q.y()) + " " + Num(q.z());
}

std::string PoseAttributes(const Rigid3d& T) {
  return "pos=\"" + Vec(T.t) + "\" quat=\"" + Quat(T.q.normalized()) + "\"";
}

// <inertial> of a link whose frame is offset by T_body_link from the MuJoCo body frame.
std::string Inertial(const LinkInertia& link, const Rigid3d& T_body_link) {
  const Eigen::Vector3d com = T_body_link * link.com;
  const Eigen::Matrix3d R = T_body_link.Rotation();
  const Eigen::Matrix3d I = R * link.inertia * R.transpose();
  return "<inertial pos=\"" + Vec(com) + "\" mass=\"" + Num(link.mass) + "\" fullinertia=\"" + Num(I(0, 0)) +
         " " + Num(I(1, 1)) + " " + Num(I(2, 2)) + " " + Num(I(0, 1)) + " " + Num(I(0, 2)) + " " +
         Num(I(1, 2)) + "\"/>";
}

// Where each link's mass goes: a MuJoCo body and the link frame in it.
struct Placement {
  std::string mujoco_body;
  Rigid3d T_body_link;
};

}  // namespace

bool MjcfOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "MjcfOptions: " + what;
    return false;
  };
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(timestep_s) || timestep_s > 0.01) return fail("timestep_s must be in (0, 0.01]");
  if (!std::isfinite(friction) || friction < 0.0 || friction > 5.0) return fail("friction must be in [0, 5]");
  for (double mu : foot_friction) {
    if (!std::isfinite(mu) || mu < 0.0 || mu > 5.0) return fail("foot_friction must be in [0, 5]");
  }
  if (!std::isfinite(foot_radius_m) || foot_radius_m < 0.0 || foot_radius_m > 0.05)
    return fail("foot_radius_m must be in [0, 0.05]");
  if (!positive(kp)) return fail("kp must be > 0");
  if (!std::isfinite(damping) || damping < 0.0) return fail("damping must be >= 0");
  if (!std::isfinite(armature) || armature < 0.0) return fail("armature must be >= 0");
  if (!positive(torque_limit_nm)) return fail("torque_limit_nm must be > 0");
  if (!std::isfinite(contact_time_constant_s) || contact_time_constant_s < 2.0 * timestep_s)
    return fail("contact_time_constant_s must be >= 2 timestep_s (MuJoCo's stability rule)");
  if (!std::isfinite(impratio) || impratio < 1.0 || impratio > 1000.0)
    return fail("impratio must be in [1, 1000]");
  if (solver != "Newton" && solver != "CG" && solver != "PGS")
    return fail("solver must be Newton, CG or PGS, not '" + solver + "'");
  if (!positive(solver_tolerance) || solver_tolerance > 1e-3)
    return fail("solver_tolerance must be in (0, 1e-3]");
  if (solver_iterations < 1 || solver_iterations > 10000)
    return fail("solver_iterations must be in [1, 10000]");
  if (noslip_iterations < 0 || noslip_iterations > 100) return fail("noslip_iterations must be in [0, 100]");
  if (integrator != "Euler" && integrator != "implicit" && integrator != "RK4")
    return fail("integrator must be Euler, implicit or RK4, not '" + integrator + "'");
  if (!(body_box_half_size.array() > 0.0).all() || !body_box_half_size.allFinite())
    return fail("body_box_half_size must be positive");
  return true;
}

std::string MjcfOptionElement(const MjcfOptions& options) {
  return "<option timestep=\"" + Num(options.timestep_s) + "\" gravity=\"0 0 " + Num(-kGravity) +
         "\" integrator=\"" + options.integrator + "\" cone=\"" +
         (options.elliptic_cone ? "elliptic" : "pyramidal") + "\" impratio=\"" + Num(options.impratio) +
         "\" solver=\"" + options.solver + "\" tolerance=\"" + Num(options.solver_tolerance) +
         "\" iterations=\"" + std::to_string(options.solver_iterations) + "\" noslip_iterations=\"" +
         std::to_string(options.noslip_iterations) + "\"/>";
}

std::string MjcfContactAttributes(const MjcfOptions& options, double friction) {
  // Torsional and rolling friction are inactive at condim 3; their figures are MuJoCo's
  // defaults. A sphere then rolls freely, as the §4.2 rolling-contact model assumes.
  return "condim=\"3\" friction=\"" + Num(friction) + " 0.005 0.0001\" solref=\"" +
         Num(options.contact_time_constant_s) + " 1\"";
}

std::string BuildMjcf(const RobotModel& robot, const MjcfOptions& options, const Terrain* terrain) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (!options.foot_friction.empty() && static_cast<int>(options.foot_friction.size()) != robot.num_legs())
    throw std::invalid_argument("MjcfOptions: foot_friction needs one value per foot");

  // Leg link names follow the URDF convention <leg>_hip, <leg>_upper_leg, <leg>_lower_leg
  // for the child links of hx, hy and k; the foot link is named by the model.
  static const char* kLegLinkSuffix[3] = {"_hip", "_upper_leg", "_lower_leg"};
  std::map<std::string, Placement> placement;
  placement["body"] = {"body", Rigid3d::Identity()};
  for (const LegModel& leg : robot.legs()) {
    for (int k = 0; k < 3; ++k) {
      const std::string link = leg.name + kLegLinkSuffix[k];
      placement[link] = {link, Rigid3d::Identity()};
    }
    placement[leg.foot_link] = {leg.foot_link, Rigid3d::Identity()};
  }

  // Links fixed to the body (camera boom, camera, ...) become welded child bodies of the
  // body; the model knows their poses. Massless ones (the IMU frame) need no body.
  std::ostringstream fixed_bodies;
  for (const LinkInertia& link : robot.link_inertias()) {
    if (placement.count(link.name)) continue;
    Rigid3d T_b_link;
    try {
      T_b_link = robot.FixedLinkPose(link.name);
    } catch (const RobotModelError&) {
      if (link.mass == 0.0) continue;
      throw RobotModelError("BuildMjcf: link '" + link.name + "' (" + Num(link.mass) +
                            " kg) is neither a leg link nor fixed to the body; its mass "
                            "cannot be placed");
    }
    if (link.mass <= 0.0) continue;
    fixed_bodies << "      <body name=\"" << link.name << "\" " << PoseAttributes(T_b_link) << ">\n        "
                 << Inertial(link, Rigid3d::Identity()) << "\n      </body>\n";
  }

  std::map<std::string, const LinkInertia*> inertia_of;
  double placed_mass = 0.0;
  for (const LinkInertia& link : robot.link_inertias()) {
    inertia_of[link.name] = &link;
    placed_mass += link.mass;
  }
  if (std::abs(placed_mass - robot.total_mass()) > 1e-9) {
    throw RobotModelError("BuildMjcf: link masses sum to " + Num(placed_mass) +
                          " kg but the model's total is " + Num(robot.total_mass()) + " kg");
  }
  auto inertial_of = [&](const std::string& link) -> std::string {
    auto it = inertia_of.find(link);
    if (it == inertia_of.end() || it->second->mass <= 0.0) {
      // A moving MuJoCo body needs mass; a leg link without an inertial in the URDF gets a
      // negligible one rather than failing to load.
      return "<inertial pos=\"0 0 0\" mass=\"1e-6\" diaginertia=\"1e-10 1e-10 1e-10\"/>";
    }
    return Inertial(*it->second, Rigid3d::Identity());
  };

  const std::string contact = MjcfContactAttributes(options, options.friction);
  std::ostringstream xml;
  xml << "<mujoco model=\"" << robot.name() << "\">\n"
      << "  <!-- Generated by BuildMjcf from " << robot.source() << " -->\n"
      << "  <compiler angle=\"radian\" autolimits=\"true\" inertiafromgeom=\"false\"/>\n"
      << "  " << MjcfOptionElement(options) << "\n"
      << "  <size nconmax=\"100\" njmax=\"400\"/>\n";
  const bool rough = terrain && terrain->rough();
  if (rough) xml << "  <asset>\n    " << terrain->MjcfAssets() << "\n  </asset>\n";
  xml << "  <worldbody>\n"
      // Ground: contype 1 / conaffinity 2 and the robot's geoms 2 / 1, so the robot collides
      // with the ground and never with itself.
      // On rough ground the floor lies below the height field (which carries the robot).
      << "    <geom name=\"floor\" type=\"plane\" size=\"0 0 1\" pos=\"0 0 "
      << Num(rough ? -terrain->options().rough_amplitude_m - 0.06 : 0.0)
      << "\" contype=\"1\" conaffinity=\"2\" " << contact << "/>\n"
      << (terrain ? terrain->MjcfGeoms(options) : std::string()) << "    <body name=\"body\" pos=\"0 0 0\">\n"
      << "      <freejoint name=\"root\"/>\n"
      << "      " << inertial_of("body") << "\n"
      << "      <geom name=\"body_box\" type=\"box\" size=\"" << Vec(options.body_box_half_size)
      << "\" contype=\"2\" conaffinity=\"1\" condim=\"3\"/>\n"
      << "      <site name=\"imu\" " << PoseAttributes(robot.T_b_i()) << "/>\n"
      << fixed_bodies.str();

  for (const LegModel& leg : robot.legs()) {
    std::string indent = "      ";
    for (int k = 0; k < 3; ++k) {
      const JointModel& joint = leg.joints[k];
      const std::string link = leg.name + kLegLinkSuffix[k];
      xml << indent << "<body name=\"" << link << "\" " << PoseAttributes(joint.T_parent_joint) << ">\n";
      indent += "  ";
      xml << indent << "<joint name=\"" << joint.name << "\" type=\"hinge\" axis=\"" << Vec(joint.axis)
          << "\" range=\"" << Num(joint.lower) << " " << Num(joint.upper) << "\" damping=\""
          << Num(options.damping) << "\" armature=\"" << Num(options.armature) << "\"/>\n"
          << indent << inertial_of(link) << "\n";
    }
    xml << indent << "<body name=\"" << leg.foot_link << "\" " << PoseAttributes(leg.T_lower_foot) << ">\n"
        << indent << "  " << inertial_of(leg.foot_link) << "\n"
        << indent << "  <geom name=\"" << leg.foot_link << "\" type=\"sphere\" size=\""
        << Num(options.foot_radius_m > 0.0 ? options.foot_radius_m : leg.foot_radius)
        << "\" contype=\"2\" conaffinity=\"1\" priority=\"1\" "
        << MjcfContactAttributes(options, options.foot_friction.empty()
                                              ? options.friction
                                              : options.foot_friction[robot.leg_index(leg.name)])
        << "/>\n"
        << indent << "</body>\n";
    for (int k = 2; k >= 0; --k) {
      indent.resize(indent.size() - 2);
      xml << indent << "</body>\n";
    }
  }
  xml << "    </body>\n  </worldbody>\n  <actuator>\n";
  for (const LegModel& leg : robot.legs()) {
    for (const JointModel& joint : leg.joints) {
      xml << "    <position name=\"" << joint.name << "\" joint=\"" << joint.name << "\" kp=\""
          << Num(options.kp) << "\" ctrlrange=\"" << Num(joint.lower) << " " << Num(joint.upper)
          << "\" forcerange=\"" << Num(-options.torque_limit_nm) << " " << Num(options.torque_limit_nm)
          << "\"/>\n";
    }
  }
  xml << "  </actuator>\n  <sensor>\n"
      << "    <gyro name=\"imu_gyro\" site=\"imu\"/>\n"
      << "    <accelerometer name=\"imu_accel\" site=\"imu\"/>\n"
      << "  </sensor>\n</mujoco>\n";
  return xml.str();
}

}  // namespace freedog
