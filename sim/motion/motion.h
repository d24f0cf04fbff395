// Motions the feasibility checks planned and accepted, as replayable joint-space waypoints.
#pragma once

#include <string>
#include <vector>

#include "sim/model/robot_config.h"

namespace ortamp {

struct Segment {
  int step = 0;            // the environment step it belongs to (0-based)
  std::string sub_action;  // "i", "ii", "iii", "iv"
  // base_move, to_pregrasp, approach, lift (after a grasp), lower (before a release), retreat,
  // to_home.
  std::string phase;
  int object = -1;  // instance id of the object grasped or placed (-1: none)
  int held = -1;    // instance id of the object held while moving (-1: none)
  // What the gripper does at the end of the segment: "grasp" (close on `object`), "release"
  // (open and leave it on the board), or "" (nothing).
  std::string event;
  // False when a later sub-action of the same step failed: the step changed nothing, so the
  // motion was checked but not executed.
  bool executed = true;
  std::vector<RobotConfig> path;  // waypoints at most waypoint_spacing_m of gripper travel apart
};

}  // namespace ortamp
