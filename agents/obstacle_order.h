// The order in which a learned agent's networks see the obstacles. The environment numbers them by
// their distance to the robot (paper, Sec. 3.2.1), so the obstacle that blocks the target can sit
// in any column of the state. What blocks a grasp of the target is what lies on the gripper's way
// in (at yaw 0 it comes along +x, from the front) or beside the target, so this order puts those
// obstacles first. A network trained at N_s in this order and embedded at a larger N (hybrid_sac's
// curriculum) then sees the N_s - 1 obstacles that matter most to the target.
//
//   wayInDistance(t, o)  the distance (m) from an obstacle's centre o to the ray from the target t
//                        toward -x: |dy| for an obstacle in front of the target, the distance to
//                        the target itself for one behind it.
//   wayInOrder(obs)      a permutation of 0..N-1, view index -> observation index: the target (0),
//                        then the obstacles by wayInDistance, nearest first, ties to the lower
//                        number.
//
// Pure functions of the observation, so a transition's view is the same whenever it is computed.
// Safe from any thread.
#pragma once

#include <vector>

#include "sim/task/env.h"

namespace ortamp {

double wayInDistance(const ObjectXY& target, const ObjectXY& obstacle);
std::vector<int> wayInOrder(const Observation& obs);

}  // namespace ortamp
