// Writes the MJCF of the whole scene (robot, shelf, N objects) from the scene configuration.
//
// The geometry lives in the configuration; this file only turns it into MuJoCo bodies. Naming
// follows Franka's description (panda_link0..7, panda_joint1..7, panda_hand, panda_leftfinger,
// panda_rightfinger, panda_finger_joint1/2), so outside tools can drive the model.
//
// Collision filtering by bits: the robot (contype 1, conaffinity 3) collides with itself, the
// shelf and the objects; the shelf (contype 2, conaffinity 1) with the robot and the objects;
// objects (contype 2, conaffinity 3) with everything, so in a simulation they rest on the board.
// Objects are free bodies: one compiled model serves every instance with N objects, positions
// live in mjData (qpos). A held object is the object's own body carried in the hand: World puts
// its geom at the grasp pose (centre at the site `tcp`, axis along the hand x) before a
// collision pass or a render. The keyframe `home` is the start of an episode.
#pragma once

#include <string>

#include "sim/model/instance.h"
#include "sim/model/robot_names.h"
#include "sim/model/scene_config.h"

namespace ortamp {

// The MJCF of the scene with the objects of `instance` at their positions (self-contained: it
// loads in MuJoCo's `simulate` and `compile` as it is).
std::string buildSceneXml(const SceneConfig& scene, const Instance& instance);

}  // namespace ortamp
