// `oracle`: a best-first search over removal orders with the environment's real feasibility
// checks, run once at the first act of an episode; the actions of the plan it found follow.
// Each removal puts the obstacle on the first spot of a fixed candidate list (away from the
// target's approach) that the checks accept, with the base at the spot where the checks pass
// (nominal first, then forward). It reports whether the instance is solvable within M_a and its
// query budget, and the fewest relocations it found: the upper bound for the learned agents
// (an upper bound within the budget; a larger budget can only find more).
#include <algorithm>
#include <cmath>
#include <queue>
#include <tuple>

#include "agents/agent.h"
#include "agents/observation_view.h"
#include "baselines/vfh_histogram.h"

namespace ortamp {
namespace {

class OracleAgent : public Agent {
 public:
  OracleAgent()
      : max_queries_(declareParam("max_queries", 600, "feasibility checks per episode")),
        max_branch_(
            declareParam("max_branch", 14, "obstacles tried per search node (blockers first)")),
        spots_per_obstacle_(declareParam("spots_per_obstacle", 6,
                                         "relocation spots checked per obstacle and base pose")) {}

  std::string name() const override { return "oracle"; }
  void reset(uint64_t /*seed*/) override {
    plan_.clear();
    planned_ = false;
    next_ = 0;
  }

  Action act(const Observation& o) override {
    if (!o.query) throw UserError("oracle needs the environment's feasibility query");
    if (!planned_) search(o);
    if (next_ < plan_.size()) {
      const Step& s = plan_[next_++];
      return s.object == 0 ? graspTargetAction(o, s.base)
                           : relocationAction(o, s.object, s.spot, s.base);
    }
    // No plan (or it ran out): try the target from the nominal base; the step will tell.
    return graspTargetAction(o, o.base_nominal_x_m);
  }

 private:
  struct Step {
    int object;  // instance id; 0 = grasp the target
    ObjectXY spot;
    double base;
  };
  struct Node {
    std::vector<ObjectXY> objects;
    std::vector<Step> steps;
  };

  void search(const Observation& o) {
    planned_ = true;
    const int max_relocations = o.max_actions - o.actions_taken - 1;
    const int start_queries = o.query->queries();
    const auto budget_left = [&] { return o.query->queries() - start_queries < max_queries_; };
    // Base poses tried: nominal, and two further forward for the back of the board.
    const std::vector<double> bases = {o.base_nominal_x_m, o.base_nominal_x_m + 0.1,
                                       o.base_nominal_x_m + 0.2};
    VfhParams geometry;
    geometry.r_object_m = o.object_radius_m;
    // Best-first: fewest relocations first (so the first plan found has the fewest within the
    // budget), then the fewest geometric blockers left around the target.
    struct Ranked {
      int relocations, blockers;
      size_t order;
      bool operator<(const Ranked& r) const {
        return std::tie(relocations, blockers, order) >
               std::tie(r.relocations, r.blockers, r.order);
      }
    };
    std::vector<Node> nodes{{objectsById(o), {}}};
    std::priority_queue<Ranked> open;
    const auto blockers = [&](const std::vector<ObjectXY>& objects) {
      return vfhBlockers(objects, o.robot_reference, std::vector<bool>(objects.size(), false),
                         geometry);
    };
    open.push({0, static_cast<int>(blockers(nodes[0].objects).size()), 0});
    while (!open.empty() && budget_left()) {
      const Ranked top = open.top();
      open.pop();
      const Node node = nodes[top.order];
      for (double b : bases) {
        if (budget_left() && o.query->canGrasp(node.objects, 0, b)) {
          plan_ = node.steps;
          plan_.push_back({0, {}, b});
          return;
        }
      }
      if (static_cast<int>(node.steps.size()) >= max_relocations) continue;
      for (int id : candidates(node.objects, blockers(node.objects), o.robot_reference)) {
        if (!budget_left()) break;
        Step step{};
        if (!relocate(o, node.objects, id, bases, &step)) continue;
        Node child{node.objects, node.steps};
        child.objects[id] = step.spot;
        child.steps.push_back(step);
        const int left = static_cast<int>(blockers(child.objects).size());
        nodes.push_back(std::move(child));
        open.push({static_cast<int>(nodes.back().steps.size()), left, nodes.size() - 1});
      }
    }
  }

  // The geometric blockers first, then the others (they may stand in the blockers' way), each
  // group nearest the robot first: those are the ones the gripper reaches.
  std::vector<int> candidates(const std::vector<ObjectXY>& objects, std::vector<int> ids,
                              const ObjectXY& robot) const {
    const auto d = [](const ObjectXY& a, const ObjectXY& b) {
      return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
    };
    std::sort(ids.begin(), ids.end(),
              [&](int x, int y) { return d(objects[x], robot) < d(objects[y], robot); });
    std::vector<int> rest;
    for (size_t j = 1; j < objects.size(); ++j)
      if (std::find(ids.begin(), ids.end(), static_cast<int>(j)) == ids.end())
        rest.push_back(static_cast<int>(j));
    std::sort(rest.begin(), rest.end(),
              [&](int x, int y) { return d(objects[x], robot) < d(objects[y], robot); });
    ids.insert(ids.end(), rest.begin(), rest.end());
    if (ids.size() > static_cast<size_t>(max_branch_)) ids.resize(static_cast<size_t>(max_branch_));
    return ids;
  }

  bool relocate(const Observation& o, const std::vector<ObjectXY>& objects, int id,
                const std::vector<double>& bases, Step* step) const {
    // Candidate spots: a 4 x 4 grid over the board, kept off the side walls (where the palm
    // meets the wall at an angled approach), farthest from the target first.
    const ObjectXY& t = objects[0];
    std::vector<ObjectXY> spots;
    for (double ux : {-0.7, -0.2, 0.3, 0.8})
      for (double uy : {-0.6, -0.2, 0.2, 0.6}) spots.push_back(spotOf(o, ux, uy));
    const auto far = [&](const ObjectXY& p) { return std::hypot(p.x_m - t.x_m, p.y_m - t.y_m); };
    std::stable_sort(spots.begin(), spots.end(),
                     [&](const ObjectXY& a, const ObjectXY& b) { return far(a) > far(b); });
    for (double b : bases) {
      if (!o.query->canGrasp(objects, id, b)) continue;
      int tried = 0;
      for (const ObjectXY& spot : spots) {
        if (tried >= static_cast<int>(spots_per_obstacle_)) break;
        // Not between the target and the robot within the gripper's reach.
        if (spot.x_m < t.x_m + 0.05 && std::abs(spot.y_m - t.y_m) < 0.14) continue;
        if (!o.query->spotIsFree(objects, id, spot)) continue;
        ++tried;
        if (o.query->canPlace(objects, id, spot, b)) {
          *step = {id, spot, b};
          return true;
        }
      }
    }
    return false;
  }

  double& max_queries_;
  double& max_branch_;
  double& spots_per_obstacle_;
  std::vector<Step> plan_;
  bool planned_ = false;
  size_t next_ = 0;
};

}  // namespace

ORTAMP_REGISTER_AGENT(
    OracleAgent, "oracle",
    "breadth-first search over removal orders with the real checks (upper bound)");

}  // namespace ortamp
