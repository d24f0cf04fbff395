// Collision-free motions of the robot, checked soundly between the configurations it checks.
//
// Soundness: take one pair of geoms and the straight line from a to b in (base, joint) space.
// If every point of one member moves relative to the other so that |p(t) - p(0)| + |p(t) - p(1)|
// <= S for all t, and c_a, c_b are the pair's clearances at the ends (signed distances), then at
// every t either |p(t) - p(0)| <= c_a or |p(t) - p(1)| <= c_b when c_a + c_b >= S: the pair
// does not penetrate. World::certificateBounds gives such an S per group of pairs (the pairs
// moved by the same joints: the gripper against the shelf, link 4 against link 1, ...), and
// World::probeMotion the clearance per group (exact within the scene's clearance_margin_m, a
// bounding-volume lower bound up to clearance_cap_m). So when c_a + c_b + 2 tol >= S for every
// group, the line penetrates nothing by more than the collision tolerance tol; otherwise it is
// split at its middle, which is checked, and each half is certified the same way. Far from
// obstacles this checks a long motion with a few checks; in a narrow gap it refines until the
// gap certifies the motion, or gives up after kMaxSplitDepth halvings (a motion that grazes at
// zero clearance cannot be certified).
//
// Arm motions with the base fixed: first the straight joint-space line, and if that collides,
// OMPL's RRT-Connect followed by a greedy, deterministic shortcut, then the sound check above on
// every kept edge. The waypoints returned for replay are at most `waypoint_spacing_m` of gripper
// travel apart (those between checked configurations lie on certified lines).
//
// Determinism: RRT-Connect runs with its own seeded sampler and generator, linear nearest
// neighbours, and a budget counted in collision checks only (no wall clock), so a seed gives the
// same verdict and path on any thread, machine and load.
//
// Thread rules: an ArmPlanner uses the mjData it is given; give each thread its own.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/model/robot_config.h"
#include "sim/motion/arm_kinematics.h"
#include "sim/physics/world.h"

namespace ortamp {

struct ArmPath {
  bool ok = false;
  std::string cause;              // why not, when !ok
  std::vector<RobotConfig> path;  // from the start to the goal, both included
  int collision_checks = 0;
};

class ArmPlanner {
 public:
  static constexpr int kMaxSplitDepth = 14;

  ArmPlanner(const World& world, const ArmKinematics& kinematics);

  // Plans from `from` to `to` (the same base position). The objects, the held object and the
  // gripper must already be set in d.
  ArmPath plan(mjData* d, const RobotConfig& from, const RobotConfig& to, uint64_t seed) const;

  // Checks the polyline through points[0..n] soundly (every point, and the lines between them);
  // appends the replay waypoints after points[0], up to and including points[n], to out (if
  // given). False with a cause on the first collision or line that cannot be certified.
  bool checkPath(mjData* d, const std::vector<RobotConfig>& points, std::vector<RobotConfig>* out,
                 std::string* cause, int* checks) const;
  bool checkLine(mjData* d, const RobotConfig& from, const RobotConfig& to,
                 std::vector<RobotConfig>* out, std::string* cause, int* checks) const {
    return checkPath(d, {from, to}, out, cause, checks);
  }

  // Collision check of one configuration (objects, held object as set in d).
  bool isFree(mjData* d, const RobotConfig& c, std::string* cause) const;

  // How far any point of the gripper (or a held object) moves between two configurations: the
  // largest displacement of the corners of a box around gripper and held object (exact for the
  // endpoints of a rigid motion, since the largest displacement of a box is at a corner).
  double gripperTravel(const RobotConfig& a, const RobotConfig& b) const;
  double gripperTravel(const Eigen::Isometry3d& hand_a, const Eigen::Isometry3d& hand_b) const;

 private:
  // One checked configuration: its clearance (see World::clearance, capped at the scene's
  // margin) and the reach of each joint's distal points from its axis (World::axisReach).
  struct Probe {
    RobotConfig config;
    World::MotionProbe m;
  };
  Probe probe(mjData* d, const RobotConfig& c, std::string* cause) const;
  // Certifies the line a..b given what was probed at its ends, splitting as described above.
  bool certify(mjData* d, const Probe& a, const Probe& b, int depth, std::string* cause,
               int* checks) const;
  // Appends waypoints after a up to b, each piece at most the spacing of gripper travel.
  void appendWaypoints(const RobotConfig& a, const Eigen::Isometry3d& hand_a, const RobotConfig& b,
                       const Eigen::Isometry3d& hand_b, int depth,
                       std::vector<RobotConfig>* out) const;

  const World& world_;
  const ArmKinematics& kin_;
  std::array<Eigen::Vector3d, 8> gripper_corners_;  // in the hand frame
};

}  // namespace ortamp
