// `oracle`: the certificate search run as an agent. At every act it searches afresh from the
// state it is shown (RelocationSearch: iterative deepening over removal orders through the
// environment's own checks, then a best-first search, the base swept along the rail, a spot grid
// over the whole placeable board, the relaxed test as a proof of unsolvability) and plays the
// first step of the plan found. A step that fails although the search said it would pass
// (RRT-Connect ran out with that step's seed) is searched and played again: the next step has
// another seed. With no plan it plays the target's grasp from the front of the rail, which fails
// honestly, and searches again at the next act; there is no fallback to another agent. What its
// numbers mean: every success is a plan the environment executed, so its success rate is a floor on
// what is solvable (the search is complete only within its candidate rules,
// sim/task/relocation_search.h); its relocation counts are those of the plans it found (the fewest
// iterative deepening found, else the best-first search's), not a proven minimum.
#include <cmath>
#include <memory>

#include "agents/agent.h"
#include "sim/task/observation_view.h"
#include "sim/task/relocation_search.h"

namespace ortamp {
namespace {

class OracleAgent : public Agent {
 public:
  OracleAgent()
      : max_queries_(declareParam("max_queries", 3000, "feasibility queries per search (per act)")),
        base_step_(declareParam("base_step_m", 0.04, "base sweep step along the rail (m)")),
        spots_per_obstacle_(
            declareParam("spots_per_obstacle", 2, "placements kept as branches per obstacle")),
        max_branch_(declareParam("max_branch", 6, "obstacles tried per search node")) {}

  std::string name() const override { return "oracle"; }
  void reset(uint64_t /*seed*/) override { search_.reset(); }

  Action act(const Observation& o) override {
    if (!o.query) throw UserError("oracle needs the environment's feasibility query");
    if (!search_) {
      RelocationSearchOptions opt;
      opt.max_queries = static_cast<int>(max_queries_);
      opt.base_step_m = base_step_;
      opt.spots_per_obstacle = static_cast<int>(spots_per_obstacle_);
      opt.max_branch = static_cast<int>(max_branch_);
      search_ = std::make_unique<RelocationSearch>(o.query->scene(), opt);
    }
    // The front of the rail, where a grasp of the target is likeliest: the action played
    // without a plan (it fails, honestly).
    const Action no_plan = graspTargetAction(o, search_->bases().front());
    // Searched again after every step, a failed one too: the queries take the next step's
    // seed, and a plan RRT-Connect missed with one seed may be found with another (so boards
    // already found unsolved are not skipped; docs/experiments.md).
    const RelocationPlan plan =
        search_->solve(*o.query, objectsById(o), o.max_actions - o.actions_taken - 1);
    if (plan.status != SearchStatus::kFound || plan.steps.empty()) return no_plan;
    const RelocationStep& s = plan.steps.front();
    if (s.object == 0) return graspTargetAction(o, s.grasp_base_x_m);
    return relocationAction(o, s.object, s.spot, s.grasp_base_x_m, s.place_base_x_m);
  }

 private:
  double& max_queries_;
  double& base_step_;
  double& spots_per_obstacle_;
  double& max_branch_;
  std::unique_ptr<RelocationSearch> search_;
};

}  // namespace

ORTAMP_REGISTER_AGENT(OracleAgent, "oracle",
                      "iterative-deepening search over removal orders with the real checks");

}  // namespace ortamp
