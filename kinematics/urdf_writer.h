// A RobotModel written back as URDF: what the model holds (the legs' joints and limits, the
// foot spheres, the link masses and inertias, the links fixed to the body), so that
// RobotModel::FromUrdfString of the text gives the same model again (translations, masses,
// inertias, limits and radii bit for bit; rotations, written as roll-pitch-yaw, to about
// 1e-16). Visuals, materials and the body's collision box are not part of the model and are
// not written; the links fixed to the body are written as children of the body itself.
// Used for the simulator's varied robots (truth/robot.urdf, datasets/sim/robot_variation.h).
#ifndef FREEDOG_KINEMATICS_URDF_WRITER_H_
#define FREEDOG_KINEMATICS_URDF_WRITER_H_

#include <string>

#include "kinematics/robot_model.h"

namespace freedog {

// The URDF text of `robot`; `comment` (if not empty) goes into an XML comment at the top.
// Throws RobotModelError if a link with mass is neither on a leg nor fixed to the body
// (there would be nowhere to write it).
std::string WriteUrdf(const RobotModel& robot, const std::string& comment = "");

}  // namespace freedog

#endif  // FREEDOG_KINEMATICS_URDF_WRITER_H_
