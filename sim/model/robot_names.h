// The names the scene's MJCF and the robot's URDF give their joints, links and objects. Both
// writers and the readers of their output (World, the URDF parser, the tests) use these, so a
// name is spelled in one place. They follow Franka's description (panda_link0..7,
// panda_joint1..7), so outside tools can drive the model.
#pragma once

#include <string>

namespace ortamp {

inline constexpr const char* kBaseJoint = "base_x";  // the base's prismatic joint along world x
std::string armJointName(int i);                     // i = 0..6 -> "panda_joint1".."panda_joint7"
std::string armLinkName(int i);                      // i = 0..7 -> "panda_link0".."panda_link7"
std::string objectBodyName(int i);                   // "object_<i>"; object 0 is the target

}  // namespace ortamp
