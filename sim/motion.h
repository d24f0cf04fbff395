// Motions the feasibility checks planned and accepted, as replayable joint-space waypoints.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace ortamp {

// [base_x, q1, ..., q7]: the slide of the base in metres, the arm joints in radians.
using Waypoint = std::array<double, 8>;

struct Segment {
  int step = 0;                     // the environment step it belongs to (0-based)
  std::string sub_action;           // "i", "ii", "iii", "iv"
  std::string phase;                // base_move, to_pregrasp, approach, retreat, to_home
  int object = -1;                  // instance id of the object grasped or placed (-1: none)
  int held = -1;                    // instance id of the object held while moving (-1: none)
  std::vector<Waypoint> waypoints;  // at most waypoint_spacing_m of gripper travel apart
};

}  // namespace ortamp
