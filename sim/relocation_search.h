// A search for the shortest relocation plan that makes the target graspable, through the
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
// The search is complete only within its own candidate rules: per board the obstacles in the
// target's way (then those in theirs), at most max_branch of them, and per obstacle the first
// spots_per_obstacle placements that pass, from spots off the target's way. "Not found" with
// every candidate tried is no proof.
//
// Used by the `oracle` agent (one search per step, playing the plan's first step) and by the
// instance certificates (sim/instance_certificate.h).
//
// Thread rules: a RelocationSearch holds its memo; use one per thread.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "sim/feasibility_query.h"
#include "sim/scene_config.h"

namespace ortamp {

struct RelocationStep {
  int object = 0;  // instance id; 0: grasp the target (spot unused)
  ObjectXY spot;
  double grasp_base_x_m = 0;
  double place_base_x_m = 0;
};

struct RelocationSearchOptions {
  int max_queries = 3000;      // feasibility queries per solve() (canGrasp, canPlace)
  double base_step_m = 0.04;   // the base sweep along the rail
  int spot_columns = 17;       // spot grid along x (depth), front edge and back edge included
  int spot_rows = 33;          // along y, both sides included
  int spots_per_obstacle = 2;  // placements kept as branches per obstacle and node
  int max_branch = 6;          // obstacles tried per node
  int max_depth = 0;           // relocations searched at most (0: up to what the caller allows)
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

  // The shortest plan of at most max_relocations relocations, then the target's grasp.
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
  // Objects whose presence can spoil the grasp of `id`: neighbours and those in front of it
  // within the gripper's width along an approach yaw.
  bool inTheWay(const std::vector<ObjectXY>& objects, int id, const ObjectXY& p) const;
  // Whether a spot leaves the generation gap to the other objects and the side walls.
  bool hasRoom(const std::vector<ObjectXY>& objects, int id, const ObjectXY& p) const;
  bool budgetLeft(FeasibilityQuery& query) const;
  bool canGrasp(FeasibilityQuery& query, const std::vector<ObjectXY>& objects, int id, double base);
  bool canPlace(FeasibilityQuery& query, const std::vector<ObjectXY>& objects, int id,
                const ObjectXY& spot, double base);
  ObjectXY parked(int id) const;

  SceneConfig scene_;
  RelocationSearchOptions options_;
  std::vector<double> bases_;  // forward first
  std::vector<ObjectXY> spots_;
  std::vector<double> yaws_;
  int start_queries_ = 0;
  std::unordered_map<uint64_t, bool> memo_;     // query results by board, object, base and spot
  std::unordered_map<uint64_t, int> explored_;  // board -> the largest depth explored from it
};

}  // namespace ortamp
