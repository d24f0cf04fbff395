#include "sim/task/relocation_search.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <queue>
#include <tuple>

#include "sim/common/errors.h"
#include "sim/common/random.h"
#include "sim/model/instance.h"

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

std::optional<double> RelocationSearch::targetBase(FeasibilityQuery& query,
                                                   const std::vector<ObjectXY>& objects) {
  for (double b : target_bases_) {
    if (!budgetLeft(query)) return std::nullopt;
    if (canGrasp(query, objects, 0, b)) return b;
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

std::vector<std::vector<int>> RelocationSearch::strips(const std::vector<ObjectXY>& objects,
                                                       int id) const {
  return corridorStrips(scene_.corridor, scene_.shelf.front_x_m, scene_.workspaceYMax(),
                        scene_.object.radius_m, objects, id);
}

int RelocationSearch::corridorBlockers(const std::vector<ObjectXY>& objects, int id,
                                       std::vector<int>* sole) const {
  int best = static_cast<int>(objects.size());
  for (const std::vector<int>& in : strips(objects, id)) {
    const int count = static_cast<int>(in.size());
    if (count == 1 && sole && std::find(sole->begin(), sole->end(), in[0]) == sole->end())
      sole->push_back(in[0]);
    best = std::min(best, count);
  }
  return best;
}

int RelocationSearch::clearingEstimate(const std::vector<ObjectXY>& objects) const {
  // The relocations to empty one strip of the target, each object in it counted with the
  // objects in its own emptiest strip (those have to move first): a guide, not a bound.
  const int n = static_cast<int>(objects.size());
  int best = 2 * n;
  for (const std::vector<int>& in : strips(objects, 0)) {
    int cost = 0;
    for (int j : in) cost += 1 + std::min(corridorBlockers(objects, j), n);
    best = std::min(best, cost);
  }
  return best;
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
  std::vector<int> fixed;
  if (provablyUnsolvable(query, objects, &fixed))
    return finish(SearchStatus::kUnsolvable,
                  "relaxed test: not graspable with every removable obstacle gone");
  // Removing objects only removes collisions, so a base at which the target is not graspable
  // even on the relaxed board (only the obstacles that never move) fails on every board the
  // search can reach: the target's grasp is swept over the others only. Most queries of a
  // search are the target's grasp on boards where it fails, at every base of the sweep.
  {
    std::vector<ObjectXY> relaxed = objects;
    std::vector<bool> keep(objects.size(), false);
    for (int k : fixed) keep[k] = true;
    for (size_t k = 1; k < objects.size(); ++k)
      if (!keep[k]) relaxed[k] = parked(static_cast<int>(k));
    target_bases_.clear();
    for (double b : bases_)
      if (budgetLeft(query) && canGrasp(query, relaxed, 0, b)) target_bases_.push_back(b);
  }
  int depth_limit = max_relocations;
  if (options_.max_depth > 0) depth_limit = std::min(depth_limit, options_.max_depth);
  std::vector<ObjectXY> board = objects;
  // Iterative deepening (shortest plans) on a share of the budget, then the best-first search.
  const int full_budget = options_.max_queries;
  options_.max_queries = static_cast<int>(full_budget * options_.deepening_share);
  for (int depth = 1; depth <= depth_limit && budgetLeft(query); ++depth) {
    std::vector<RelocationStep> steps;
    if (dfs(query, board, depth, &steps)) {
      options_.max_queries = full_budget;
      plan.steps = steps;
      return finish(SearchStatus::kFound, "plan with " + std::to_string(depth) + " relocations");
    }
  }
  options_.max_queries = full_budget;
  {
    std::vector<RelocationStep> steps;
    if (bestFirst(query, objects, depth_limit, &steps)) {
      plan.steps = steps;
      return finish(SearchStatus::kFound,
                    "best-first plan with " + std::to_string(steps.size() - 1) + " relocations");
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
  // A pruning by the corridor rule: the target needs at least one approach strip cleared, and
  // each relocation clears at most one object from it (a guide, not a proof: the rule and the
  // environment disagree on a few boards).
  if (corridorBlockers(objects, 0) > remaining) return false;
  return forEachMove(query, objects, remaining, [&](const RelocationStep& step) {
    steps->push_back(step);
    bool done = false;
    if (remaining == 1) {
      if (const auto b = targetBase(query, objects)) {
        steps->push_back({0, {}, *b, *b});
        done = true;
      }
    } else {
      done = dfs(query, objects, remaining - 1, steps);
    }
    if (!done) steps->pop_back();
    return done;
  });
}

bool RelocationSearch::forEachMove(FeasibilityQuery& query, std::vector<ObjectXY>& objects,
                                   int remaining,
                                   const std::function<bool(const RelocationStep&)>& visit) {
  std::vector<int> sole;  // the only object in one of the target's strips
  const int blockers = corridorBlockers(objects, 0, &sole);
  const int n = static_cast<int>(objects.size());
  // The blocking relation by the corridor rule, level by level: 1 = in the target's way,
  // k + 1 = in the way of a level-k obstacle. The deeper levels matter when the blockers are
  // themselves boxed in (at N = 15 the target's blockers are rarely graspable at the start).
  std::vector<int> level(n, 0);
  std::vector<int> frontier = {0};
  for (int l = 1; !frontier.empty(); ++l) {
    std::vector<int> next;
    for (int j = 1; j < n; ++j) {
      if (level[j]) continue;
      for (int f : frontier)
        if (inTheWay(objects, f, objects[j])) {
          level[j] = l;
          next.push_back(j);
          break;
        }
    }
    frontier = next;
  }
  // At the last level only an obstacle whose removal frees the target is worth moving (with a
  // strip of the target holding one object, that object). Otherwise every obstacle is a
  // candidate: the ones the corridor rule finds graspable first (an ungraspable candidate costs
  // a query at every base of the sweep to reject), then those of the blocking relation, the
  // shallower levels first, then the others nearest the target first (moving them makes room).
  std::vector<int> candidates;
  for (int j = 1; j < n; ++j)
    if (remaining > 1 ||
        (blockers == 1 ? std::find(sole.begin(), sole.end(), j) != sole.end() : level[j] == 1))
      candidates.push_back(j);
  std::vector<bool> open(n, false);
  for (int j : candidates) open[j] = graspableByCorridor(scene_, objects, j);
  const auto rank = [&](int j) { return level[j] ? level[j] : n; };
  std::stable_sort(candidates.begin(), candidates.end(), [&](int a, int b) {
    if (open[a] != open[b]) return static_cast<bool>(open[a]);
    if (rank(a) != rank(b)) return rank(a) < rank(b);
    if (!level[a]) return distance(objects[a], objects[0]) < distance(objects[b], objects[0]);
    return objects[a].x_m < objects[b].x_m;
  });
  if (remaining == 1) {
    // One relocation frees the target only if parking all the candidates at once does.
    std::vector<ObjectXY> without = objects;
    for (int j : candidates) without[j] = parked(j);
    if (!targetBase(query, without)) return false;
  }
  // The first max_branch candidates that are graspable (at most twice as many tried), and the
  // branches of a node shared among them: with few graspable, each gets more spots (at N = 15
  // often one or two obstacles can move at all, and two spots each left nothing to search).
  std::vector<std::pair<int, double>> movable;
  int tried = 0;
  for (int j : candidates) {
    if (static_cast<int>(movable.size()) >= options_.max_branch ||
        tried >= 2 * options_.max_branch || !budgetLeft(query))
      break;
    if (remaining == 1) {
      std::vector<ObjectXY> without = objects;
      without[j] = parked(j);
      if (!targetBase(query, without)) continue;
    }
    ++tried;
    if (const std::optional<double> b = graspBase(query, objects, j)) movable.push_back({j, *b});
  }
  if (movable.empty()) return false;
  const int per_obstacle = std::min(
      4 * options_.spots_per_obstacle,
      std::max(options_.spots_per_obstacle, options_.max_branch * options_.spots_per_obstacle /
                                                static_cast<int>(movable.size())));

  for (const auto& [j, grasp_b] : movable) {
    if (!budgetLeft(query)) return false;
    const std::optional<double> grasp_base = grasp_b;
    // Spots ranked: one the corridor rule finds reachable (a place is the grasp in reverse, so
    // a boxed-in spot fails the place check); one that leaves a finger's room (the generation
    // gap) to the neighbours and the side walls (spots against a wall fail at every yaw); one in
    // the way of no obstacle of the blocking relation (those may still have to move); then the
    // front of the board first (an approach through no clutter), farther to the side of the
    // target.
    struct Spot {
      ObjectXY p;
      int score;
    };
    std::vector<Spot> spots;
    const ObjectXY from = objects[j];
    // A spot is off the target's way when it adds an object to none of the target's emptiest
    // strips and leaves the finger tips' room around it: the target needs one strip, not all
    // of them (the union of the strips covered most of the front of the board at N = 15).
    objects[j] = parked(j);
    const int target_blockers = corridorBlockers(objects, 0);
    const double near_target =
        2 * scene_.object.radius_m + scene_.gripper.knuckle_outer_m + scene_.object.clearance_m;
    for (const ObjectXY& s : spots_) {
      if (!query.spotIsFree(objects, j, s) || distance(s, objects[0]) < near_target) continue;
      objects[j] = s;
      if (corridorBlockers(objects, 0) > target_blockers) continue;
      int score = 0;
      if (!graspableByCorridor(scene_, objects, j)) score += 4;
      if (!hasRoom(objects, j, s)) score += 2;
      for (int k = 1; k < n && !(score & 1); ++k)
        if (k != j && level[k] && inTheWay(objects, k, s)) score += 1;
      spots.push_back({s, score});
    }
    objects[j] = from;
    std::stable_sort(spots.begin(), spots.end(), [&](const Spot& a, const Spot& b) {
      if (a.score != b.score) return a.score < b.score;
      if (a.p.x_m != b.p.x_m) return a.p.x_m < b.p.x_m;
      return std::abs(a.p.y_m - objects[0].y_m) > std::abs(b.p.y_m - objects[0].y_m);
    });
    int kept = 0, failed = 0;
    std::vector<ObjectXY> kept_spots;
    for (const Spot& sp : spots) {
      const ObjectXY& spot = sp.p;
      if (kept >= per_obstacle || !budgetLeft(query)) break;
      // The best-ranked spots pass if any do: past these the budget goes to other branches.
      if (failed >= options_.spot_tries) break;
      // Branches that differ: a spot next to one kept makes nearly the same board.
      bool near = false;
      for (const ObjectXY& k : kept_spots)
        near = near || distance(k, spot) < 2 * scene_.object.radius_m;
      if (near) continue;
      // Placing from where it was grasped first, then forward of it.
      std::optional<double> place_base;
      for (double b : {*grasp_base, bases_.front()})
        if (!place_base && canPlace(query, objects, j, spot, b)) place_base = b;
      if (!place_base) {
        ++failed;
        continue;
      }
      ++kept;
      kept_spots.push_back(spot);
      objects[j] = spot;
      const bool done = visit({j, spot, *grasp_base, *place_base});
      objects[j] = from;
      if (done) return true;
    }
  }
  return false;
}

bool RelocationSearch::bestFirst(FeasibilityQuery& query, const std::vector<ObjectXY>& objects,
                                 int depth_limit, std::vector<RelocationStep>* steps) {
  // Weighted A* (f = g + 2 h, h = clearingEstimate): it follows the relocations that empty a
  // strip of the target, where iterative deepening spends its budget on every order of the
  // first few moves. Its plans need not be the shortest.
  struct Node {
    std::vector<ObjectXY> objects;
    std::vector<RelocationStep> steps;
  };
  std::vector<Node> nodes;
  using Entry = std::tuple<int, int, int>;  // priority, strip count, node (FIFO among equals)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  std::unordered_map<uint64_t, int> seen;  // board -> the fewest relocations it was reached with
  const auto push = [&](Node node) {
    const int g = static_cast<int>(node.steps.size());
    if (g + corridorBlockers(node.objects, 0) > depth_limit) return;
    const int h = clearingEstimate(node.objects);
    const uint64_t key = boardKey(node.objects);
    const auto it = seen.find(key);
    if (it != seen.end() && it->second <= g) return;
    seen[key] = g;
    nodes.push_back(std::move(node));
    open.emplace(g + 2 * h, h, static_cast<int>(nodes.size()) - 1);
  };
  push({objects, {}});
  while (!open.empty() && budgetLeft(query)) {
    const int id = std::get<2>(open.top());
    open.pop();
    std::vector<ObjectXY> board = nodes[static_cast<size_t>(id)].objects;
    const std::vector<RelocationStep> path = nodes[static_cast<size_t>(id)].steps;
    const int remaining = depth_limit - static_cast<int>(path.size());
    if (remaining < 1) continue;
    const bool found = forEachMove(query, board, remaining, [&](const RelocationStep& step) {
      std::vector<RelocationStep> next = path;
      next.push_back(step);
      // The goal test only where the rule finds a strip empty, or one move from the end (where
      // forEachMove offers only the moves that free the target).
      if (remaining == 1 || corridorBlockers(board, 0) == 0) {
        if (const auto b = targetBase(query, board)) {
          next.push_back({0, {}, *b, *b});
          *steps = next;
          return true;
        }
      }
      push({board, next});
      return false;
    });
    if (found) return true;
  }
  return false;
}

}  // namespace ortamp
