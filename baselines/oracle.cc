// `oracle`: a sampling search over removal orders with the environment's real feasibility
// checks. At every act it searches afresh from the state it is shown (so a step that went
// otherwise than the checks said is planned around) and plays the first step of the best plan.
// The search runs randomised greedy rollouts: the obstacles that block the target's approach
// first, relocated to sampled spots that are free, do not block the target, and pass the
// checks, with the base at its nominal pose or further forward; the rollout with the fewest
// relocations is kept, until the query budget is spent. It reports whether the instance is
// solvable within M_a and the budget, and the fewest relocations it found: the upper bound the
// learned agents are measured against (within the budget: a larger one can only find more).
// When the search finds no plan, it plays on as `vfh_plus` would from there (a portfolio: the
// search, then the baseline's own strategy), so it never does worse than the baseline for
// want of a plan.
#include <algorithm>
#include <cmath>
#include <random>

#include "agents/agent.h"
#include "agents/observation_view.h"
#include "baselines/vfh_histogram.h"
#include "sim/random.h"

namespace ortamp {
namespace {

class OracleAgent : public Agent {
 public:
  OracleAgent()
      : max_queries_(declareParam("max_queries", 300, "feasibility checks per episode")),
        max_branch_(
            declareParam("max_branch", 6, "obstacles tried per search node (blockers first)")),
        spots_per_obstacle_(declareParam("spots_per_obstacle", 12,
                                         "relocation spots checked per obstacle and base pose")) {}

  std::string name() const override { return "oracle"; }
  void reset(uint64_t seed) override {
    rng_.seed(seed);
    seed_ = seed;
    fallback_.reset();
  }

  Action act(const Observation& o) override {
    if (!o.query) throw UserError("oracle needs the environment's feasibility query");
    if (fallback_) return fallback_->act(o);
    search(o);
    if (!plan_.empty()) {
      const Step& s = plan_.front();
      return s.object == 0 ? graspTargetAction(o, s.base)
                           : relocationAction(o, s.object, s.spot, s.base);
    }
    // No plan: the baseline's strategy from here on, seeded as the episode.
    fallback_ = AgentRegistry::instance().make("vfh_plus");
    fallback_->reset(seed_);
    return fallback_->act(o);
  }

 private:
  struct Step {
    int object;  // instance id; 0 = grasp the target
    ObjectXY spot;
    double base;
  };

  // Randomised greedy rollouts through the real checks, keeping the one with the fewest
  // relocations, until the query budget is spent: a sampling search over which obstacle to move
  // and where. The first rollout is the plain greedy order; later ones shuffle the candidates.
  void search(const Observation& o) {
    plan_.clear();
    const int max_relocations = o.max_actions - o.actions_taken - 1;
    const int start_queries = o.query->queries();
    const auto budget_left = [&] { return o.query->queries() - start_queries < max_queries_; };
    // Base poses tried: nominal, and further forward for the back of the board.
    const std::vector<double> bases = {o.base_nominal_x_m, o.base_nominal_x_m + 0.15};
    geometry_.r_object_m = o.object_radius_m;
    const std::vector<ObjectXY> start = objectsById(o);
    bool found = false;
    for (int rollout = 0; budget_left(); ++rollout) {
      std::vector<ObjectXY> objects = start;
      std::vector<Step> steps;
      bool solved = false;
      while (budget_left()) {
        for (double b : bases)
          if (!solved && budget_left() && o.query->canGrasp(objects, 0, b)) {
            steps.push_back({0, {}, b});
            solved = true;
          }
        if (solved) break;
        // A plan no shorter than the best one so far is not worth finishing.
        if (static_cast<int>(steps.size()) >= max_relocations ||
            (found && steps.size() + 1 >= plan_.size()))
          break;
        std::vector<int> ids =
            candidates(objects,
                       vfhBlockers(objects, o.robot_reference,
                                   std::vector<bool>(objects.size(), false), geometry_),
                       o.robot_reference);
        if (rollout > 0)  // the first rollout keeps the plain greedy order
          for (size_t k = ids.size(); k > 1; --k) std::swap(ids[k - 1], ids[rng_() % k]);
        Step step{};
        bool moved = false;
        for (int id : ids) {
          if (!budget_left()) break;
          if (relocate(o, objects, id, bases, &step)) {
            moved = true;
            break;
          }
        }
        if (!moved) break;
        objects[step.object] = step.spot;
        steps.push_back(step);
      }
      if (solved && (!found || steps.size() < plan_.size())) {
        plan_ = steps;
        found = true;
        if (plan_.size() == 1) return;  // nothing beats grasping the target at once
      }
      if (!found && rollout >= 64) break;  // 65 rollouts without a plan: give up
    }
  }

  // The geometric blockers first, then the others (they may stand in the blockers' way), each
  // group nearest the robot first: those are the ones the gripper reaches.
  std::vector<int> candidates(const std::vector<ObjectXY>& objects, std::vector<int> ids,
                              const ObjectXY& robot) const {
    const auto nearer = [&](int x, int y) {
      return distance(objects[x], robot) < distance(objects[y], robot);
    };
    std::sort(ids.begin(), ids.end(), nearer);
    std::vector<int> rest;
    for (size_t j = 1; j < objects.size(); ++j)
      if (std::find(ids.begin(), ids.end(), static_cast<int>(j)) == ids.end())
        rest.push_back(static_cast<int>(j));
    std::sort(rest.begin(), rest.end(), nearer);
    ids.insert(ids.end(), rest.begin(), rest.end());
    if (ids.size() > static_cast<size_t>(max_branch_)) ids.resize(static_cast<size_t>(max_branch_));
    return ids;
  }

  bool relocate(const Observation& o, const std::vector<ObjectXY>& objects, int id,
                const std::vector<double>& bases, Step* step) {
    // Candidate spots: a 4 x 4 grid over the board, kept off the side walls (where the palm
    // meets the wall at an angled approach), farthest from the target first.
    const ObjectXY& t = objects[0];
    std::vector<ObjectXY> spots;
    for (double ux : {-0.7, -0.2, 0.3, 0.8})
      for (double uy : {-0.6, -0.2, 0.2, 0.6}) spots.push_back(spotOf(o, ux, uy));
    const auto far = [&](const ObjectXY& p) { return distance(p, t); };
    std::stable_sort(spots.begin(), spots.end(),
                     [&](const ObjectXY& a, const ObjectXY& b) { return far(a) > far(b); });
    // Then random spots, as sampled placements (seeded per episode).
    for (int k = 0; k < 32; ++k) spots.push_back(spotOf(o, unit(), 0.8 * unit()));
    for (double b : bases) {
      if (!o.query->canGrasp(objects, id, b)) continue;
      int tried = 0;
      for (const ObjectXY& spot : spots) {
        if (tried >= static_cast<int>(spots_per_obstacle_)) break;
        if (!o.query->spotIsFree(objects, id, spot)) continue;
        // Not where it would block the target's approach window again.
        std::vector<ObjectXY> moved = objects;
        moved[id] = spot;
        const std::vector<int> now = vfhBlockers(moved, o.robot_reference,
                                                 std::vector<bool>(moved.size(), false), geometry_);
        if (std::find(now.begin(), now.end(), id) != now.end()) continue;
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
  double unit() { return unitSymmetric(rng_); }

  std::mt19937_64 rng_;
  uint64_t seed_ = 0;
  std::unique_ptr<Agent> fallback_;
  VfhParams geometry_;
  std::vector<Step> plan_;  // the best plan of the last search, the step to play first
};

}  // namespace

ORTAMP_REGISTER_AGENT(
    OracleAgent, "oracle",
    "randomised greedy rollouts over removal orders with the real checks (upper bound)");

}  // namespace ortamp
