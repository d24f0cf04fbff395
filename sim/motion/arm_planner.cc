#include "sim/motion/arm_planner.h"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <cmath>
#include <cstdio>
#include <mutex>

namespace ortamp {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, uint64_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(static_cast<std::uint_fast32_t>(seed ^ (seed >> 32)));
  }
};

class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, uint64_t seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(static_cast<std::uint_fast32_t>((seed * 0x9e3779b97f4a7c15ULL) >> 32));
    // GNAT picks pivots with a globally seeded generator; linear search is exact and small
    // trees make it cheap.
    setNearestNeighbors<ompl::NearestNeighborsLinear>();
  }
};

void quietOmpl() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_ERROR); });
}

ArmQ fromState(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  ArmQ q;
  for (int i = 0; i < 7; ++i) q[i] = v->values[i];
  return q;
}

}  // namespace

ArmPlanner::ArmPlanner(const World& world, const ArmKinematics& kinematics)
    : world_(world), kin_(kinematics) {
  const SceneConfig& s = world.scene();
  const GripperConfig& g = s.gripper;
  const double along = g.flange_to_tcp_m + std::max(g.fingertip_past_tcp_m, s.object.radius_m);
  const double across =
      std::max({g.housing_half_m[1], g.linkage_half_m[1], g.knuckle_outer_m, s.object.radius_m});
  // Hand x is vertical in a side grasp: the held object reaches half its height along it.
  const double up = std::max({g.housing_half_m[0], g.finger_half_m[0], 0.5 * s.object.height_m});
  for (int k = 0; k < 8; ++k)
    gripper_corners_[k] = {(k & 1 ? up : -up), (k & 2 ? across : -across), (k & 4 ? along : 0.0)};
  quietOmpl();
}

double ArmPlanner::gripperTravel(const RobotConfig& a, const RobotConfig& b) const {
  return gripperTravel(kin_.handPose(a), kin_.handPose(b));
}

double ArmPlanner::gripperTravel(const Eigen::Isometry3d& hand_a,
                                 const Eigen::Isometry3d& hand_b) const {
  double travel = 0;
  for (const Eigen::Vector3d& c : gripper_corners_)
    travel = std::max(travel, (hand_a * c - hand_b * c).norm());
  return travel;
}

bool ArmPlanner::isFree(mjData* d, const RobotConfig& c, std::string* cause) const {
  world_.setRobot(d, c);
  std::string pair;
  const bool hit =
      world_.inCollision(d, world_.scene().env.collision_tolerance_m, cause ? &pair : nullptr);
  if (hit && cause) *cause = "collision " + pair;
  return !hit;
}

ArmPlanner::Probe ArmPlanner::probe(mjData* d, const RobotConfig& c, std::string* cause) const {
  const EnvConfig& e = world_.scene().env;
  world_.setRobot(d, c);
  std::string pair;
  Probe p;
  p.config = c;
  p.m = world_.probeMotion(d, e.clearance_cap_m, e.clearance_margin_m, e.collision_tolerance_m,
                           cause ? &pair : nullptr);
  if (p.m.clearance_m < -e.collision_tolerance_m && cause) *cause = "collision " + pair;
  return p;
}

bool ArmPlanner::certify(mjData* d, const Probe& a, const Probe& b, int depth, std::string* cause,
                         int* checks) const {
  const double tol = world_.scene().env.collision_tolerance_m;
  const auto bounds = world_.certificateBounds(a.config, a.m, b.config, b.m);
  int worst = -1;
  double worst_excess = 0;
  for (int g = 0; g < World::kMotionGroups; ++g) {
    const double excess =
        bounds[g] - (a.m.group_clearance_m[g] + b.m.group_clearance_m[g] + 2 * tol);
    if (excess > worst_excess) {
      worst_excess = excess;
      worst = g;
    }
  }
  if (worst < 0) return true;
  if (depth >= kMaxSplitDepth) {
    if (cause) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "no clearance to certify the motion (%.1f and %.1f mm at the ends of a %.2f mm "
                    "piece)",
                    1000 * a.m.group_clearance_m[worst], 1000 * b.m.group_clearance_m[worst],
                    1000 * bounds[worst]);
      *cause = buf;
    }
    return false;
  }
  ++*checks;
  const Probe mid = probe(d, interpolate(a.config, b.config, 0.5), cause);
  if (mid.m.clearance_m < -tol) return false;
  return certify(d, a, mid, depth + 1, cause, checks) &&
         certify(d, mid, b, depth + 1, cause, checks);
}

void ArmPlanner::appendWaypoints(const RobotConfig& a, const Eigen::Isometry3d& hand_a,
                                 const RobotConfig& b, const Eigen::Isometry3d& hand_b, int depth,
                                 std::vector<RobotConfig>* out) const {
  if (depth < 12 && gripperTravel(hand_a, hand_b) > world_.scene().env.waypoint_spacing_m) {
    const RobotConfig mid = interpolate(a, b, 0.5);
    const Eigen::Isometry3d hand_mid = kin_.handPose(mid);
    appendWaypoints(a, hand_a, mid, hand_mid, depth + 1, out);
    appendWaypoints(mid, hand_mid, b, hand_b, depth + 1, out);
    return;
  }
  out->push_back(b);
}

bool ArmPlanner::checkPath(mjData* d, const std::vector<RobotConfig>& points,
                           std::vector<RobotConfig>* out, std::string* cause, int* checks) const {
  const double tol = world_.scene().env.collision_tolerance_m;
  if (points.empty()) return true;
  ++*checks;
  Probe prev = probe(d, points[0], cause);
  if (prev.m.clearance_m < -tol) return false;
  for (size_t k = 1; k < points.size(); ++k) {
    ++*checks;
    Probe next = probe(d, points[k], cause);
    if (next.m.clearance_m < -tol) return false;
    if (!certify(d, prev, next, 0, cause, checks)) return false;
    if (out)
      appendWaypoints(points[k - 1], kin_.handPose(points[k - 1]), points[k],
                      kin_.handPose(points[k]), 0, out);
    prev = std::move(next);
  }
  return true;
}

ArmPath ArmPlanner::plan(mjData* d, const RobotConfig& from, const RobotConfig& to,
                         uint64_t seed) const {
  ArmPath path;
  std::string cause;
  path.collision_checks = 2;
  if (!isFree(d, from, &cause)) {
    path.cause = "start configuration in " + cause;
    return path;
  }
  if (!isFree(d, to, &cause)) {
    path.cause = "goal configuration in " + cause;
    return path;
  }
  path.path = {from};
  if (checkLine(d, from, to, &path.path, &cause, &path.collision_checks)) {
    path.ok = true;
    return path;
  }
  const BasePose base = from.base();

  // RRT-Connect in the 7-D joint box.
  const EnvConfig& env = world_.scene().env;
  auto space = std::make_shared<ob::RealVectorStateSpace>(7);
  ob::RealVectorBounds bounds(7);
  for (int i = 0; i < 7; ++i) {
    bounds.setLow(i, kin_.qMin()[i]);
    bounds.setHigh(i, kin_.qMax()[i]);
  }
  space->setBounds(bounds);
  space->setStateSamplerAllocator([seed](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, seed);
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  int checks = 0;
  si->setStateValidityChecker([&](const ob::State* s) {
    ++checks;
    return isFree(d, RobotConfig::at(base, fromState(s)), nullptr);
  });
  // About 0.03 rad between checks on OMPL's edges; the result is re-checked soundly below.
  si->setStateValidityCheckingResolution(0.0025);
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(space), goal(space);
  for (int i = 0; i < 7; ++i) {
    start[i] = from.arm_q_rad[i];
    goal[i] = to.arm_q_rad[i];
  }
  pdef->setStartAndGoalStates(start, goal);
  SeededRRTConnect planner(si, seed);
  planner.setProblemDefinition(pdef);
  planner.setup();
  // The budget is counted in collision checks only, so the verdict never depends on the load.
  const int budget = env.planner_max_checks;
  const ob::PlannerTerminationCondition ptc([&] { return checks >= budget; });
  const ob::PlannerStatus status = planner.solve(ptc);
  path.collision_checks += checks;
  checks = 0;
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    path.cause = "RRT-Connect found no path within " + std::to_string(budget) +
                 " checks (straight line: " + cause + ")";
    return path;
  }
  const auto& states = pdef->getSolutionPath()->as<og::PathGeometric>()->getStates();
  std::vector<RobotConfig> sparse;
  for (const ob::State* s : states) sparse.push_back(RobotConfig::at(base, fromState(s)));

  // Greedy shortcut with OMPL's own (coarser) motion check: from each state jump to the farthest
  // one reachable in a straight line. Then every kept edge is checked densely once.
  std::vector<size_t> kept = {0};
  while (kept.back() + 1 < states.size()) {
    size_t j = states.size() - 1;
    while (j > kept.back() + 1 && !si->checkMotion(states[kept.back()], states[j])) --j;
    kept.push_back(j);
  }
  path.collision_checks += checks;  // the shortcut's own checks (the solve's were added above)
  std::vector<RobotConfig> corners;
  for (size_t k : kept) corners.push_back(sparse[k]);
  path.path = {from};
  if (!checkPath(d, corners, &path.path, &cause, &path.collision_checks)) {
    path.cause = "RRT-Connect path fails the sound check: " + cause;
    return path;
  }
  path.ok = true;
  return path;
}

}  // namespace ortamp
