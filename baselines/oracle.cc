// `oracle`: a breadth-first search over removal orders with the environment's real feasibility
// checks, run once at the first act of an episode; the actions of the plan it found follow.
// Each removal puts the obstacle on the first spot of a fixed candidate list (away from the
// target's approach) that the checks accept, with the base at the spot where the checks pass
// (nominal first, then forward). It reports whether the instance is solvable within M_a and its
// query budget, and the fewest relocations it found: the upper bound for the learned agents
// (an upper bound within the budget; a larger budget can only find more).
#include <cmath>
#include <deque>

#include "agents/agent.h"
#include "agents/observation_view.h"

namespace ortamp {
namespace {

class OracleAgent : public Agent {
 public:
  OracleAgent()
      : max_queries_(declareParam("max_queries", 400, "feasibility checks per episode")),
        max_branch_(declareParam("max_branch", 4,
                                 "obstacles tried per search node (nearest the "
                                 "target first)")) {}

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
    const std::vector<double> bases = {o.base_nominal_x_m,
                                       0.5 * (o.base_nominal_x_m + o.base_command_max_m)};
    std::deque<Node> queue{{objectsById(o), {}}};
    while (!queue.empty() && budget_left()) {
      Node node = std::move(queue.front());
      queue.pop_front();
      for (double b : bases) {
        if (budget_left() && o.query->canGrasp(node.objects, 0, b)) {
          plan_ = node.steps;
          plan_.push_back({0, {}, b});
          return;
        }
      }
      if (static_cast<int>(node.steps.size()) >= max_relocations) continue;
      for (int id : candidates(node.objects)) {
        if (!budget_left()) break;
        Step step{};
        if (!relocate(o, node.objects, id, bases, &step)) continue;
        Node child{node.objects, node.steps};
        child.objects[id] = step.spot;
        child.steps.push_back(step);
        queue.push_back(std::move(child));
      }
    }
  }

  // Obstacles nearest the target, the likeliest blockers.
  std::vector<int> candidates(const std::vector<ObjectXY>& objects) const {
    std::vector<int> ids;
    for (size_t j = 1; j < objects.size(); ++j) ids.push_back(static_cast<int>(j));
    const auto d = [&](int j) {
      return std::hypot(objects[j].x_m - objects[0].x_m, objects[j].y_m - objects[0].y_m);
    };
    std::sort(ids.begin(), ids.end(), [&](int x, int y) { return d(x) < d(y); });
    if (ids.size() > static_cast<size_t>(max_branch_)) ids.resize(static_cast<size_t>(max_branch_));
    return ids;
  }

  bool relocate(const Observation& o, const std::vector<ObjectXY>& objects, int id,
                const std::vector<double>& bases, Step* step) const {
    // Spots in unit coordinates: far from the target's approach, back and sides first.
    static const double kSpots[][2] = {{1, -1},    {1, 1},    {0.2, -1}, {0.2, 1},
                                       {-0.6, -1}, {-0.6, 1}, {1, -0.4}, {1, 0.4}};
    const ObjectXY& t = objects[0];
    for (const auto& u : kSpots) {
      const ObjectXY spot = spotOf(o, u[0], u[1]);
      // Not in front of the target (between it and the robot) within the gripper's width.
      if (spot.x_m < t.x_m && std::abs(spot.y_m - t.y_m) < 0.12) continue;
      if (!o.query->spotIsFree(objects, id, spot)) continue;
      for (double b : bases)
        if (o.query->canRelocate(objects, id, spot, b)) {
          *step = {id, spot, b};
          return true;
        }
      return false;  // one spot tried with real checks per obstacle keeps the search affordable
    }
    return false;
  }

  double& max_queries_;
  double& max_branch_;
  std::vector<Step> plan_;
  bool planned_ = false;
  size_t next_ = 0;
};

}  // namespace

ORTAMP_REGISTER_AGENT(
    OracleAgent, "oracle",
    "breadth-first search over removal orders with the real checks (upper bound)");

}  // namespace ortamp
