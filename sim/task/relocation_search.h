// A search for a short relocation plan that makes the target graspable, through the
// environment's own checks (a FeasibilityQuery): iterative deepening over removal orders, the
// base swept along the rail for every grasp and placement, spots on a grid that covers the
// placeable board (front edge and sides included), the query results memoised per board.
//
// Before searching it runs the relaxed test, a proof of unsolvability: removing objects only
// removes collisions, so an obstacle that cannot be grasped even with every other removable
// obstacle gone can never move, and if the target is not graspable with only those obstacles on
// the board (at any base position of the sweep), no plan exists. The removed objects are parked
// far off the board, where they meet nothing. (A proof up to the sweep's step, and up to the
// planners: a grasp RRT-Connect misses with one seed may pass with another.)
//
// The search: iterative deepening (shortest plans) on deepening_share of the budget, then a
// weighted best-first search on the rest (plans that may be longer). Both expand a board with
// the same candidate rules, guided by the corridor rule's approach strips (one per yaw, the
// strips of graspableByCorridor) as a heuristic only, never as a verdict:
// - obstacles: every obstacle; those whose own strip is clear first, then by the level of the
//   blocking relation (1 = in the target's way, k + 1 = in the way of a level-k obstacle:
//   second- and higher-order blockers), then the rest nearest the target first (moving them
//   makes room). The first max_branch graspable ones are
//   kept (at most 2 max_branch tried); at the last relocation only the objects alone in a strip
//   of the target (else those in its way), and only if parking them all frees the target.
// - spots: the grid's free spots that add no object to the target's emptiest strips and keep
//   the finger tips' distance from it; ranked reachable by the corridor rule, then with a
//   finger's room to the neighbours and walls, then off the strips of the blocking relation,
//   then front first; up to spots_per_obstacle placements that pass (up to four times as many
//   when few obstacles can move), spread at least a diameter apart, and no more than
//   spot_tries failed placements per obstacle.
// - pruning: a board whose target strips all hold more objects than relocations left.
// - the target's grasp is swept only over the bases where it passes on the relaxed board
//   (removing objects only removes collisions).
// The search is complete only within these rules (and the rule-based pruning can lose a plan
// where the corridor rule and the environment disagree): "not found" with every candidate
// tried is no proof.
//
// Used by the `oracle` agent (one search per step, playing the plan's first step) and by the
// instance certificates (sim/task/instance_certificate.h).
//
// Thread rules: a RelocationSearch holds its memo; use one per thread.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "sim/model/scene_config.h"
#include "sim/task/feasibility_query.h"

namespace ortamp {

struct RelocationStep {
  int object = 0;  // instance id; 0: grasp the target (spot unused)
  ObjectXY spot;
  double grasp_base_x_m = 0;
  double place_base_x_m = 0;
};

struct RelocationSearchOptions {
  int max_queries = 3000;        // feasibility queries per solve() (canGrasp, canPlace)
  double base_step_m = 0.04;     // the base sweep along the rail
  int spot_columns = 17;         // spot grid along x (depth), front edge and back edge included
  int spot_rows = 33;            // along y, both sides included
  int spots_per_obstacle = 2;    // placements kept as branches per obstacle and node
  int spot_tries = 12;           // failed placements per obstacle and node before giving up on it
  int max_branch = 6;            // obstacles tried per node
  double deepening_share = 0.5;  // of max_queries, for iterative deepening before best-first
  int max_depth = 0;             // relocations searched at most (0: up to what the caller allows)
};

enum class SearchStatus {
  kFound,       // steps end with the target's grasp
  kUnsolvable,  // the relaxed test proves that no plan exists
  kNotFound,    // the budget or the depth ran out
};
const char* searchStatusName(SearchStatus s);

struct RelocationPlan {
  SearchStatus status = SearchStatus::kNotFound;
  std::vector<RelocationStep> steps;
  int queries = 0;
  std::string note;  // what was tried, in a line
};

class RelocationSearch {
 public:
  RelocationSearch(const SceneConfig& scene, RelocationSearchOptions options);

  // A plan of at most max_relocations relocations, then the target's grasp: the shortest if
  // iterative deepening finds one, else the best-first search's.
  RelocationPlan solve(FeasibilityQuery& query, const std::vector<ObjectXY>& objects,
                       int max_relocations);

  // The relaxed test. Fills `fixed` (if given) with the obstacles that can never move.
  bool provablyUnsolvable(FeasibilityQuery& query, const std::vector<ObjectXY>& objects,
                          std::vector<int>* fixed = nullptr);

  // The first base position (forward first) at which object `id` is graspable, if any.
  std::optional<double> graspBase(FeasibilityQuery& query, const std::vector<ObjectXY>& objects,
                                  int id);

  const std::vector<double>& bases() const { return bases_; }
  const RelocationSearchOptions& options() const { return options_; }

 private:
  bool dfs(FeasibilityQuery& query, std::vector<ObjectXY>& objects, int remaining,
           std::vector<RelocationStep>* steps);
  bool bestFirst(FeasibilityQuery& query, const std::vector<ObjectXY>& objects, int depth_limit,
                 std::vector<RelocationStep>* steps);
  // The candidate relocations of a board, best first; `visit` sees the board with the move
  // made and returns true to stop (forEachMove then returns true).
  bool forEachMove(FeasibilityQuery& query, std::vector<ObjectXY>& objects, int remaining,
                   const std::function<bool(const RelocationStep&)>& visit);
  // Objects whose presence can spoil the grasp of `id`: neighbours and those in front of it
  // within the gripper's width along an approach yaw.
  bool inTheWay(const std::vector<ObjectXY>& objects, int id, const ObjectXY& p) const;
  // Per approach yaw whose strip stays clear of the side walls, the objects in the strip.
  std::vector<std::vector<int>> strips(const std::vector<ObjectXY>& objects, int id) const;
  // The best-first search's heuristic: relocations to empty one of the target's strips.
  int clearingEstimate(const std::vector<ObjectXY>& objects) const;
  // The fewest objects in one approach strip of object `id` (the corridor rule's strips).
  // `sole` (if given) gets the objects that are alone in a strip.
  int corridorBlockers(const std::vector<ObjectXY>& objects, int id,
                       std::vector<int>* sole = nullptr) const;
  // Whether a spot leaves the generation gap to the other objects and the side walls.
  bool hasRoom(const std::vector<ObjectXY>& objects, int id, const ObjectXY& p) const;
  bool budgetLeft(FeasibilityQuery& query) const;
  // The first base of target_bases_ at which the target is graspable.
  std::optional<double> targetBase(FeasibilityQuery& query, const std::vector<ObjectXY>& objects);
  bool canGrasp(FeasibilityQuery& query, const std::vector<ObjectXY>& objects, int id, double base);
  bool canPlace(FeasibilityQuery& query, const std::vector<ObjectXY>& objects, int id,
                const ObjectXY& spot, double base);
  ObjectXY parked(int id) const;

  SceneConfig scene_;
  RelocationSearchOptions options_;
  std::vector<double> bases_;  // forward first
  std::vector<ObjectXY> spots_;
  std::vector<double> yaws_;
  std::vector<double> target_bases_;  // where the target is graspable on the relaxed board
  int start_queries_ = 0;
  std::unordered_map<uint64_t, bool> memo_;     // query results by board, object, base and spot
  std::unordered_map<uint64_t, int> explored_;  // board -> the largest depth explored from it
};

}  // namespace ortamp
