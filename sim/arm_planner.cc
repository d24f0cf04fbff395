#include "sim/arm_planner.h"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <chrono>
#include <cmath>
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
  const double along = std::max(s.gripper.flange_to_tcp_m + s.gripper.finger_half_m[2],
                                s.gripper.flange_to_tcp_m + s.object.radius_m);
  const double across =
      std::max({s.gripper.palm_half_m[1], 0.5 * s.gripper.stroke_m + 2 * s.gripper.finger_half_m[1],
                s.object.radius_m});
  // Hand x is vertical in a side grasp: the held object reaches half its height along it.
  const double up = std::max(s.gripper.palm_half_m[0], 0.5 * s.object.height_m);
  for (int k = 0; k < 8; ++k)
    gripper_corners_[k] = {(k & 1 ? up : -up), (k & 2 ? across : -across), (k & 4 ? along : 0.0)};
  quietOmpl();
}

double ArmPlanner::gripperTravel(double base_x_m, const ArmQ& a, const ArmQ& b) const {
  const Eigen::Isometry3d ha = kin_.handPose(base_x_m, a), hb = kin_.handPose(base_x_m, b);
  double travel = 0;
  for (const Eigen::Vector3d& c : gripper_corners_)
    travel = std::max(travel, (ha * c - hb * c).norm());
  return travel;
}

bool ArmPlanner::isFree(mjData* d, double base_x_m, const ArmQ& q, std::string* cause) const {
  world_.setBase(d, base_x_m);
  world_.setArm(d, q);
  std::string pair;
  const bool hit = world_.inCollision(d, world_.scene().env.collision_tolerance_m, &pair);
  if (hit && cause) *cause = "collision " + pair;
  return !hit;
}

bool ArmPlanner::checkArc(mjData* d, double base_x_m, const ArmQ& a, const ArmQ& b, double spacing,
                          int depth, std::vector<ArmQ>* out, std::string* cause,
                          int* checks) const {
  if (depth < 12 && gripperTravel(base_x_m, a, b) > spacing) {
    ArmQ mid;
    for (int i = 0; i < 7; ++i) mid[i] = 0.5 * (a[i] + b[i]);
    return checkArc(d, base_x_m, a, mid, spacing, depth + 1, out, cause, checks) &&
           checkArc(d, base_x_m, mid, b, spacing, depth + 1, out, cause, checks);
  }
  ++*checks;
  if (!isFree(d, base_x_m, b, cause)) return false;
  if (out) out->push_back(b);
  return true;
}

bool ArmPlanner::checkLine(mjData* d, double base_x_m, const ArmQ& from, const ArmQ& to,
                           std::vector<ArmQ>* out, std::string* cause, int* checks) const {
  const double spacing = world_.scene().env.waypoint_spacing_m;
  // Split until every piece moves the gripper by at most the spacing; check each new end.
  const int pieces =
      std::max(1, static_cast<int>(std::ceil(gripperTravel(base_x_m, from, to) / spacing)));
  ArmQ prev = from;
  for (int k = 1; k <= pieces; ++k) {
    const double t = static_cast<double>(k) / pieces;
    ArmQ q;
    for (int i = 0; i < 7; ++i) q[i] = from[i] + t * (to[i] - from[i]);
    // Pieces of equal joint length move the gripper unequally: split a long one until it fits.
    if (!checkArc(d, base_x_m, prev, q, spacing, 0, out, cause, checks)) return false;
    prev = q;
  }
  return true;
}

ArmPath ArmPlanner::plan(mjData* d, double base_x_m, const ArmQ& from, const ArmQ& to,
                         uint64_t seed) const {
  ArmPath path;
  std::string cause;
  if (!isFree(d, base_x_m, from, &cause)) {
    path.cause = "start configuration in " + cause;
    return path;
  }
  if (!isFree(d, base_x_m, to, &cause)) {
    path.cause = "goal configuration in " + cause;
    return path;
  }
  path.collision_checks = 2;
  path.q = {from};
  if (checkLine(d, base_x_m, from, to, &path.q, &cause, &path.collision_checks)) {
    path.ok = true;
    return path;
  }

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
    return isFree(d, base_x_m, fromState(s), nullptr);
  });
  // About 0.03 rad between checks on OMPL's edges; the result is re-checked densely below.
  si->setStateValidityCheckingResolution(0.0025);
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(space), goal(space);
  for (int i = 0; i < 7; ++i) {
    start[i] = from[i];
    goal[i] = to[i];
  }
  pdef->setStartAndGoalStates(start, goal);
  SeededRRTConnect planner(si, seed);
  planner.setProblemDefinition(pdef);
  planner.setup();
  const auto t0 = std::chrono::steady_clock::now();
  const int budget = env.planner_max_checks;
  const double limit = env.planner_time_limit_s;
  bool timed_out = false;
  const ob::PlannerTerminationCondition ptc([&] {
    if (checks >= budget) return true;
    timed_out =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > limit;
    return timed_out;
  });
  const ob::PlannerStatus status = planner.solve(ptc);
  path.collision_checks += checks;
  checks = 0;
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    path.cause = std::string("RRT-Connect found no path within ") +
                 (timed_out ? std::to_string(limit) + " s" : std::to_string(budget) + " checks") +
                 " (straight line: " + cause + ")";
    return path;
  }
  const auto& states = pdef->getSolutionPath()->as<og::PathGeometric>()->getStates();
  std::vector<ArmQ> sparse;
  for (const ob::State* s : states) sparse.push_back(fromState(s));

  // Greedy shortcut with OMPL's own (coarser) motion check: from each state jump to the farthest
  // one reachable in a straight line. Then every kept edge is checked densely once.
  std::vector<size_t> kept = {0};
  while (kept.back() + 1 < states.size()) {
    size_t j = states.size() - 1;
    while (j > kept.back() + 1 && !si->checkMotion(states[kept.back()], states[j])) --j;
    kept.push_back(j);
  }
  path.collision_checks += checks;  // the shortcut's own checks (the solve's were added above)
  path.q = {from};
  for (size_t k = 1; k < kept.size(); ++k) {
    if (!checkLine(d, base_x_m, sparse[kept[k - 1]], sparse[kept[k]], &path.q, &cause,
                   &path.collision_checks)) {
      path.cause = "RRT-Connect path fails the dense check: " + cause;
      return path;
    }
  }
  path.ok = true;
  return path;
}

}  // namespace ortamp
