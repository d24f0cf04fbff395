#include "sim/relocation_search.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/errors.h"
#include "sim/random.h"

namespace ortamp {
namespace {

uint64_t hashMix(uint64_t h, double v) {
  // Positions to 10 um: boards that differ less than that are the same board.
  return splitmix64(h ^ static_cast<uint64_t>(std::llround(v * 1e5)));
}

uint64_t boardKey(const std::vector<ObjectXY>& objects) {
  uint64_t h = 0x51ed2701;
  for (const ObjectXY& p : objects) h = hashMix(hashMix(h, p.x_m), p.y_m);
  return h;
}

}  // namespace

const char* searchStatusName(SearchStatus s) {
  switch (s) {
    case SearchStatus::kFound:
      return "found";
    case SearchStatus::kUnsolvable:
      return "unsolvable";
    case SearchStatus::kNotFound:
      return "not_found";
  }
  return "?";
}

RelocationSearch::RelocationSearch(const SceneConfig& scene, RelocationSearchOptions options)
    : scene_(scene), options_(options) {
  if (options_.base_step_m <= 0) throw UserError("search base_step_m must be > 0");
  if (options_.spot_columns < 2 || options_.spot_rows < 2)
    throw UserError("the search's spot grid needs at least 2 x 2 spots");
  // Forward first: from the front of the rail the arm reaches most of the board. A micrometre
  // inside the rail's ends, so that the round trip through an action's [-1, 1] stays on it.
  const double front = scene.base.x_max_m - 1e-6, back = scene.base.x_min_m + 1e-6;
  for (double b = front; b >= back; b -= options_.base_step_m) bases_.push_back(b);
  if (bases_.back() - back > 1e-9) bases_.push_back(back);
  // The placeable board: what Env::placeCommand maps onto, edges included.
  const double m = scene.object.radius_m + scene.object.clearance_m;
  const double x0 = scene.workspaceXMin() + m, x1 = scene.workspaceXMax() - m;
  const double y0 = scene.workspaceYMin() + m, y1 = scene.workspaceYMax() - m;
  for (int i = 0; i < options_.spot_columns; ++i)
    for (int j = 0; j < options_.spot_rows; ++j)
      spots_.push_back({x0 + (x1 - x0) * i / (options_.spot_columns - 1),
                        y0 + (y1 - y0) * j / (options_.spot_rows - 1)});
  yaws_ = scene.corridor.yaws();
}

ObjectXY RelocationSearch::parked(int id) const {
  // Far behind the robot, apart from each other: nothing there to collide with.
  return {-50.0 - 0.5 * id, 0.0};
}

bool RelocationSearch::budgetLeft(FeasibilityQuery& query) const {
  return query.queries() - start_queries_ < options_.max_queries;
}

bool RelocationSearch::canGrasp(FeasibilityQuery& query, const std::vector<ObjectXY>& objects,
                                int id, double base) {
  const uint64_t key = hashMix(hashMix(boardKey(objects) ^ 0x67, id), base);
  const auto it = memo_.find(key);
  if (it != memo_.end()) return it->second;
  const bool ok = query.canGrasp(objects, id, base);
  memo_[key] = ok;
  return ok;
}

bool RelocationSearch::canPlace(FeasibilityQuery& query, const std::vector<ObjectXY>& objects,
                                int id, const ObjectXY& spot, double base) {
  const uint64_t key =
      hashMix(hashMix(hashMix(hashMix(boardKey(objects) ^ 0x70, id), base), spot.x_m), spot.y_m);
  const auto it = memo_.find(key);
  if (it != memo_.end()) return it->second;
  const bool ok = query.canPlace(objects, id, spot, base);
  memo_[key] = ok;
  return ok;
}

std::optional<double> RelocationSearch::graspBase(FeasibilityQuery& query,
                                                  const std::vector<ObjectXY>& objects, int id) {
  for (double b : bases_) {
    if (!budgetLeft(query)) return std::nullopt;
    if (canGrasp(query, objects, id, b)) return b;
  }
  return std::nullopt;
}

bool RelocationSearch::inTheWay(const std::vector<ObjectXY>& objects, int id,
                                const ObjectXY& p) const {
  const ObjectXY& t = objects[id];
  const double r = scene_.object.radius_m;
  const double half = scene_.gripper.knuckle_outer_m + scene_.object.clearance_m;
  // Side neighbours and the object just behind, where the finger tips reach.
  if (distance(p, t) < 2 * r + half) return true;
  for (double yaw : yaws_) {
    const double ux = std::cos(yaw), uy = std::sin(yaw);
    const double ox = p.x_m - t.x_m, oy = p.y_m - t.y_m;
    const double along = ox * ux + oy * uy;  // < 0: in front, towards the robot
    if (along < 0 && std::abs(-ox * uy + oy * ux) < half + r) return true;
  }
  return false;
}

bool RelocationSearch::hasRoom(const std::vector<ObjectXY>& objects, int id,
                               const ObjectXY& p) const {
  const double r = scene_.object.radius_m, gap = scene_.object.generation_gap_m;
  if (std::abs(p.y_m) > scene_.workspaceYMax() - r - gap) return false;
  for (size_t k = 0; k < objects.size(); ++k)
    if (static_cast<int>(k) != id && distance(objects[k], p) < 2 * r + gap) return false;
  return true;
}

bool RelocationSearch::provablyUnsolvable(FeasibilityQuery& query,
                                          const std::vector<ObjectXY>& objects,
                                          std::vector<int>* fixed_out) {
  const int n = static_cast<int>(objects.size());
  std::vector<bool> fixed(n, false);
  // The fixed point: an obstacle is fixed when it is not graspable on a board that holds only
  // the target, the fixed obstacles and itself. Each round can only add obstacles.
  for (bool changed = true; changed;) {
    changed = false;
    for (int j = 1; j < n; ++j) {
      if (fixed[j]) continue;
      std::vector<ObjectXY> board = objects;
      for (int k = 1; k < n; ++k)
        if (k != j && !fixed[k]) board[k] = parked(k);
      if (!graspBase(query, board, j)) {
        if (!budgetLeft(query)) return false;  // not proven
        fixed[j] = true;
        changed = true;
      }
    }
  }
  if (fixed_out) {
    fixed_out->clear();
    for (int j = 1; j < n; ++j)
      if (fixed[j]) fixed_out->push_back(j);
  }
  std::vector<ObjectXY> board = objects;
  for (int k = 1; k < n; ++k)
    if (!fixed[k]) board[k] = parked(k);
  const bool graspable = graspBase(query, board, 0).has_value();
  return !graspable && budgetLeft(query);
}

RelocationPlan RelocationSearch::solve(FeasibilityQuery& query,
                                       const std::vector<ObjectXY>& objects, int max_relocations) {
  memo_.clear();
  explored_.clear();
  start_queries_ = query.queries();
  RelocationPlan plan;
  const auto finish = [&](SearchStatus s, const std::string& note) {
    plan.status = s;
    plan.queries = query.queries() - start_queries_;
    plan.note = note;
    return plan;
  };
  if (const auto b = graspBase(query, objects, 0)) {
    plan.steps.push_back({0, {}, *b, *b});
    return finish(SearchStatus::kFound, "the target is graspable");
  }
  if (provablyUnsolvable(query, objects))
    return finish(SearchStatus::kUnsolvable,
                  "relaxed test: not graspable with every removable obstacle gone");
  int depth_limit = max_relocations;
  if (options_.max_depth > 0) depth_limit = std::min(depth_limit, options_.max_depth);
  std::vector<ObjectXY> board = objects;
  for (int depth = 1; depth <= depth_limit && budgetLeft(query); ++depth) {
    std::vector<RelocationStep> steps;
    if (dfs(query, board, depth, &steps)) {
      plan.steps = steps;
      return finish(SearchStatus::kFound, "plan with " + std::to_string(depth) + " relocations");
    }
  }
  char note[160];
  std::snprintf(note, sizeof note, "no plan within %d relocations (%s, %zu boards explored)",
                depth_limit, budgetLeft(query) ? "every candidate tried" : "query budget spent",
                explored_.size());
  return finish(SearchStatus::kNotFound, note);
}

bool RelocationSearch::dfs(FeasibilityQuery& query, std::vector<ObjectXY>& objects, int remaining,
                           std::vector<RelocationStep>* steps) {
  const uint64_t key = boardKey(objects);
  const auto seen = explored_.find(key);
  if (seen != explored_.end() && seen->second >= remaining) return false;
  explored_[key] = remaining;
  if (!budgetLeft(query)) return false;

  // Candidates: the obstacles in the target's way first (nearest the robot first), then those
  // in their way; at the last level only an obstacle whose removal frees the target is worth
  // moving.
  const int n = static_cast<int>(objects.size());
  std::vector<int> first, second;
  for (int j = 1; j < n; ++j) (inTheWay(objects, 0, objects[j]) ? first : second).push_back(j);
  const auto nearer = [&](int a, int b) { return objects[a].x_m < objects[b].x_m; };
  std::sort(first.begin(), first.end(), nearer);
  std::vector<int> candidates = first;
  if (remaining > 1) {
    std::vector<int> helpers;
    for (int j : second)
      for (int f : first)
        if (inTheWay(objects, f, objects[j])) {
          helpers.push_back(j);
          break;
        }
    std::sort(helpers.begin(), helpers.end(), nearer);
    candidates.insert(candidates.end(), helpers.begin(), helpers.end());
  }
  if (static_cast<int>(candidates.size()) > options_.max_branch)
    candidates.resize(static_cast<size_t>(options_.max_branch));

  for (int j : candidates) {
    if (!budgetLeft(query)) return false;
    if (remaining == 1) {
      std::vector<ObjectXY> without = objects;
      without[j] = parked(j);
      if (!graspBase(query, without, 0)) continue;
    }
    const std::optional<double> grasp_base = graspBase(query, objects, j);
    if (!grasp_base) continue;
    // Spots off the target's way, the front of the board first (an approach through no
    // clutter), then farther to the side of the target.
    // Spots that leave a finger's room (the generation gap) to the neighbours and the side
    // walls come before those that are merely free.
    std::vector<ObjectXY> spots;
    std::vector<bool> roomy;
    for (const ObjectXY& s : spots_)
      if (query.spotIsFree(objects, j, s) && !inTheWay(objects, 0, s)) {
        spots.push_back(s);
        roomy.push_back(hasRoom(objects, j, s));
      }
    std::vector<size_t> order(spots.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      if (roomy[a] != roomy[b]) return static_cast<bool>(roomy[a]);
      if (spots[a].x_m != spots[b].x_m) return spots[a].x_m < spots[b].x_m;
      return std::abs(spots[a].y_m - objects[0].y_m) > std::abs(spots[b].y_m - objects[0].y_m);
    });
    std::vector<ObjectXY> sorted;
    for (size_t k : order) sorted.push_back(spots[k]);
    spots = sorted;
    int kept = 0;
    for (const ObjectXY& spot : spots) {
      if (kept >= options_.spots_per_obstacle || !budgetLeft(query)) break;
      // Placing from where it was grasped first, then forward of it.
      std::optional<double> place_base;
      for (double b : {*grasp_base, bases_.front()})
        if (!place_base && canPlace(query, objects, j, spot, b)) place_base = b;
      if (!place_base) continue;
      ++kept;
      const ObjectXY from = objects[j];
      objects[j] = spot;
      steps->push_back({j, spot, *grasp_base, *place_base});
      bool done = false;
      if (remaining == 1) {
        if (const auto b = graspBase(query, objects, 0)) {
          steps->push_back({0, {}, *b, *b});
          done = true;
        }
      } else {
        done = dfs(query, objects, remaining - 1, steps);
      }
      objects[j] = from;
      if (done) return true;
      steps->pop_back();
    }
  }
  return false;
}

}  // namespace ortamp
