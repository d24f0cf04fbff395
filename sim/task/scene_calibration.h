// Measurements that calibrate a scene against the gripper and the arm, made with the
// environment's own grasp check (FeasibilityChecker::grasp: IK, approach lines, lift, planned
// motions, collisions), not with a proxy:
//   reach: which lone-object grasp positions on the board are graspable from the nominal base,
//     from the best single base position, and from some base position on the rail;
//   gaps: the smallest gap a neighbour must leave beside the target (side by side, and at 45
//     degrees towards the robot), and the smallest gap to a side wall, for the target to be
//     graspable from some base position.
// `ortamp calibrate` writes both to JSON; results/README.md reports them.
#pragma once

#include <vector>

#include "sim/model/scene_config.h"

namespace ortamp {

struct ReachReport {
  double grid_m = 0;                // spacing of the grasp positions (object centres) on the board
  double base_step_m = 0;           // spacing of the base positions tried along the rail
  int poses = 0;                    // grasp positions tried
  std::vector<double> base_x_m;     // the base positions tried
  std::vector<int> reachable_from;  // per base position: graspable positions
  int from_nominal = 0;             // graspable with the base at x_nominal_m
  int from_best_base = 0;           // the best single base position
  double best_base_x_m = 0;
  int from_any_base = 0;  // graspable from at least one base position
  // Per grasp position (row-major over x then y): the base positions it is graspable from.
  std::vector<double> pose_x_m, pose_y_m;
  std::vector<std::vector<int>> pose_bases;
};

// Gaps are searched up to kLargestGapM; NaN where the target is not graspable even then.
struct GapReport {
  static constexpr double kLargestGapM = 0.1;
  double target_x_m = 0;     // where the target stands (y = 0)
  double side_gap_m = 0;     // neighbour beside the target (same x)
  double front45_gap_m = 0;  // neighbour at 45 degrees towards the robot
  double wall_gap_m = 0;     // lone object to a side wall
  double resolution_m = 0;   // the search's step
};

ReachReport measureReach(const SceneConfig& scene, double grid_m, double base_step_m);
// Throws UserError when target_x_m does not put the target on the board.
GapReport measureGaps(const SceneConfig& scene, double target_x_m, double base_step_m,
                      double resolution_m);

}  // namespace ortamp
