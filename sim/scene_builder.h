// Writes the MJCF of the whole scene (robot, shelf, N objects) from the scene configuration.
//
// The geometry lives in the configuration; this file only turns it into MuJoCo bodies. Naming
// follows Franka's description (panda_link0..7, panda_joint1..7, panda_hand, panda_leftfinger,
// panda_rightfinger, panda_finger_joint1/2), so outside tools can drive the model.
//
// Collision filtering by bits: the robot (contype 1, conaffinity 3) collides with itself, the
// shelf and the objects; shelf and objects (contype 2, conaffinity 1) never with each other,
// since resting contacts are not collisions. Objects are mocap bodies, so one compiled model
// serves every instance with N objects and positions live in mjData. The geom `held_object`
// in the hand stands for the carried object; World moves whichever of the two is inactive out of
// the scene before a collision pass.
#pragma once

#include <string>

#include "sim/instance.h"
#include "sim/scene_config.h"

namespace ortamp {

// Names used in the MJCF, shared with World and the tests.
inline constexpr const char* kBaseJoint = "base_x";
inline constexpr const char* kHeldGeom = "held_object";
std::string armJointName(int i);    // i = 0..6 -> "panda_joint1".."panda_joint7"
std::string armLinkName(int i);     // i = 0..7 -> "panda_link0".."panda_link7"
std::string objectBodyName(int i);  // "object_<i>"

// The MJCF of the scene with the objects of `instance` at their positions (self-contained: it
// loads in MuJoCo's `simulate` and `compile` as it is).
std::string buildSceneXml(const SceneConfig& scene, const Instance& instance);

}  // namespace ortamp
