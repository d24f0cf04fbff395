// Collision-free arm motions between two joint configurations, the base fixed: first the
// straight joint-space line, and if that collides, OMPL's RRT-Connect followed by a greedy,
// deterministic shortcut. Every waypoint returned was collision-checked, and consecutive
// waypoints are at most `waypoint_spacing_m` of gripper travel apart.
//
// Determinism: RRT-Connect runs with its own seeded sampler and generator, linear nearest
// neighbours, and a budget counted in collision checks (not seconds), so a seed gives the same
// path on any thread and machine. The wall-clock limit is only a safety net.
//
// Thread rules: an ArmPlanner uses the mjData it is given; give each thread its own.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/arm_kinematics.h"
#include "sim/world.h"

namespace ortamp {

struct ArmPath {
  bool ok = false;
  std::string cause;    // why not, when !ok
  std::vector<ArmQ> q;  // from the start to the goal, both included
  int collision_checks = 0;
};

class ArmPlanner {
 public:
  ArmPlanner(const World& world, const ArmKinematics& kinematics);

  // The objects, the held object and the gripper must already be set in d.
  ArmPath plan(mjData* d, double base_x_m, const ArmQ& from, const ArmQ& to, uint64_t seed) const;

  // Checks the straight joint-space line from `from` to `to` densely; appends the waypoints
  // after `from` (up to and including `to`) to out. False with a cause on the first collision.
  bool checkLine(mjData* d, double base_x_m, const ArmQ& from, const ArmQ& to,
                 std::vector<ArmQ>* out, std::string* cause, int* checks) const;

  // Collision check of one configuration (objects, held object as set in d).
  bool isFree(mjData* d, double base_x_m, const ArmQ& q, std::string* cause) const;

  // How far any point of the gripper (or a held object) moves between two configurations: the
  // largest displacement of the corners of a box around gripper and held object (exact for the
  // endpoints of a rigid motion, since the largest displacement of a box is at a corner).
  double gripperTravel(double base_x_m, const ArmQ& a, const ArmQ& b) const;

 private:
  // Checks b, after splitting a..b in halves until each moves the gripper by <= spacing.
  bool checkArc(mjData* d, double base_x_m, const ArmQ& a, const ArmQ& b, double spacing, int depth,
                std::vector<ArmQ>* out, std::string* cause, int* checks) const;

  const World& world_;
  const ArmKinematics& kin_;
  std::array<Eigen::Vector3d, 8> gripper_corners_;  // in the hand frame
};

}  // namespace ortamp
