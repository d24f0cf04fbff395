// The ground-truth feasibility of the four sub-actions of one environment step:
//   base moves (i)/(iii): the target slide on the rail, the chassis clear of the shelf, and the
//     arm at home collision-free all the way (certified between its checked configurations,
//     as every motion below);
//   grasp (ii): for each approach yaw, IK (Ceres) at the grasp pose and every `line_step_m` back
//     along the approach line to a pre-grasp outside the shelf, no IK branch jump, no collision
//     with the hand open at its pre-grasp opening; the same line `object.lift_m` higher with the
//     object held, and the lift between the two; then home -> pre-grasp and pre-grasp -> home
//     planned (straight line or RRT-Connect);
//   place (iv): the spot inside the workspace and clear of every object by the clearance, then
//     the same in reverse: in holding the object on the lifted line, lower, release, out empty.
// Every motion is checked soundly between its checked configurations (see ArmPlanner).
// Each check returns a verdict with a cause and the motions it accepted.
//
// Thread rules: a FeasibilityChecker owns one mjData; use one per thread. The World it refers to
// may be shared.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/motion/arm_planner.h"
#include "sim/motion/grasp_seed_table.h"
#include "sim/motion/ik.h"
#include "sim/motion/motion.h"
#include "sim/physics/world.h"

namespace ortamp {

struct Verdict {
  bool ok = false;
  std::string cause;              // empty when ok
  std::vector<Segment> segments;  // the accepted motions (sub_action, phase, waypoints)
  int collision_checks = 0;
  int ik_solves = 0;
};

class FeasibilityChecker {
 public:
  explicit FeasibilityChecker(const World& world);

  // objects: positions by instance id; held: instance id or -1; base: where the base stands
  // (from, to: where a base move starts and ends).
  Verdict baseMove(const std::vector<ObjectXY>& objects, int held, const BasePose& from,
                   const BasePose& to);
  Verdict grasp(const std::vector<ObjectXY>& objects, int object, const BasePose& base,
                uint64_t seed);
  Verdict place(const std::vector<ObjectXY>& objects, int object, const ObjectXY& spot,
                const BasePose& base, uint64_t seed);

  // Is the spot free for object `object` (inside the workspace, clear of all others)?
  bool spotIsFree(const std::vector<ObjectXY>& objects, int object, const ObjectXY& spot,
                  std::string* cause) const;

  const World& world() const { return world_; }

 private:
  struct Line;  // one yaw's approach line of IK configurations
  // IK along the approach line to `at`, lift_m above the grasp height; warm-started from `warm`
  // (the same line at the grasp height) when given, else from the seed table with restarts.
  bool solveLine(const ObjectXY& at, double yaw, const BasePose& base, double lift_m,
                 const Line* warm, Line* out, std::string* cause, Verdict* v);
  // Held object and the gripper's opening for it (pre-grasp opening when empty).
  void setHand(int held);
  // The sound check of the polyline through `points` with the hand as set: the replay waypoints
  // from points[0] on into *path, the checks counted in v.
  bool checkPolyline(const std::vector<RobotConfig>& points, std::vector<RobotConfig>* path,
                     std::string* cause, Verdict* v);
  // A planned arm motion from `from` to `to` with the hand as set, the checks counted in v.
  ArmPath planMotion(const RobotConfig& from, const RobotConfig& to, uint64_t seed, Verdict* v);
  Verdict handOver(const std::vector<ObjectXY>& objects, int object, const ObjectXY& at,
                   const BasePose& base, uint64_t seed, bool picking);

  const World& world_;
  ArmKinematics kin_;
  PandaIk ik_;       // the grasp pose: warm start plus random restarts
  PandaIk line_ik_;  // along the approach line: warm start only
  ArmPlanner planner_;
  MjDataPtr data_;
  std::vector<double> yaws_;                     // tried in this order: 0 first, then outwards
  std::shared_ptr<const GraspSeedTable> seeds_;  // grasp IK warm starts, shared per scene
};

}  // namespace ortamp
