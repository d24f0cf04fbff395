// The open gripper's footprint on the board as it travels its straight approach line to a grasp,
// and which objects it meets: a geometric forecast of the grasp check's approach-line collisions
// (sim/task/feasibility.cc), for agents, which see only the Observation.
//
// Why not the corridor rule (graspableByCorridor, sim/model/instance.h): its strip is 2 x 0.06 m
// wide along the whole line, the instance generator's rule, kept so the stored sets stay
// reproducible.
// The knuckles and the linkage behind them stand 72 mm either side of the line at the pre-grasp
// opening, so a neighbour 95-107 mm off the line passes the corridor rule and meets the linkage.
// hybrid_sac's reach_first = 2 asks this test, so its argmax skips grasps the linkage would fail
// (docs/experiments.md).
//
// Pure geometry on metric positions; no MuJoCo, no state. Safe from any thread.
#pragma once

#include <vector>

#include "sim/model/instance.h"
#include "sim/model/scene_config.h"

namespace ortamp {

// The footprint in the approach line's frame: along the line from the TCP at the grasp pose (+:
// past it, away from the robot), across it either side. Metres.
struct GraspSweep {
  // The wide part, knuckles and linkage at the pre-grasp opening: this far either side of the
  // line, from the robot's side up to wide_front_m behind the TCP.
  double wide_half_m = 0;
  double wide_front_m = 0;
  // The fingers in front of it: this far either side, up to finger_tip_m past the TCP.
  double finger_half_m = 0;
  double finger_tip_m = 0;
};

// The footprint of the scene's gripper (scenes/README.md has the figures): the widest of the
// linkage and the knuckles (moved in from full opening to the pre-grasp one), the knuckles'
// near end, the fingers' outer faces and their tips.
GraspSweep graspSweepOf(const GripperConfig& gripper);

// For each approach yaw of `corridor` (only its yaws are used) whose line keeps the wide part
// inside the side walls (at +-y_half_m) from the shelf front (front_x_m) to the grasp, the indices
// of the objects (circles of radius_m) that the footprint meets on the way to object `index`; an
// empty list is a clear way in. Throws UserError for an index out of range.
std::vector<std::vector<int>> sweptStrips(const CorridorConfig& corridor, const GraspSweep& sweep,
                                          double front_x_m, double y_half_m, double radius_m,
                                          const std::vector<ObjectXY>& objects, int index);

// Does some yaw's line reach object `index` with nothing in the way (sweptStrips)?
bool graspableBySweep(const CorridorConfig& corridor, const GraspSweep& sweep, double front_x_m,
                      double y_half_m, double radius_m, const std::vector<ObjectXY>& objects,
                      int index);

}  // namespace ortamp
