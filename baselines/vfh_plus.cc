// `vfh_plus`: the paper's baseline, the modified VFH+ of Lee et al. (ICRA 2019), following the
// authors' code (repository Osseri/Group3-Socialrobot, socialrobot_reasoner/rearrange_node/
// script/: VFHplus_mobile.py, envClass.py, rearrange_task_planner.py), reimplemented from what it
// does:
//
//  1. The target is accessible when its VFH+ histogram (baselines/vfh_histogram.h, vfhPlus) has
//     a free sector: then grasp it.
//  2. Otherwise the removal order is a greedy chain: the obstacle in the target's way (the one
//     whose angle is nearest the least blocked direction) becomes the object tested; if it is
//     itself inaccessible, the one in its way is next, and so on; the first accessible one is
//     moved first. Counting it as removed, the chain starts again from the target, until the
//     target is accessible (envClass.update_env's loop).
//  3. Relocation spots: candidates drawn at random in the free space, each at least the
//     obstacle's radius plus 2 cm (padding) clear of every object, the workspace edge and every
//     earlier candidate (get_max_can, 1000 draws). A candidate is kept when it is accessible (A:
//     its own histogram is free with the moved obstacle gone and the target present), does not
//     block the target once the whole removal order is gone (BT), and does not block an obstacle
//     still to be moved (BO). Each kept candidate scores b, the number of other kept candidates
//     it would block; the lowest b is taken (get_cf_b).
//  4. The base stays at its nominal pose, as the paper assumed for the baseline.
//
// Where this deviates from the authors' code, and why:
//  - Approach window: the authors centre sector 0 on the direction from the target to the robot
//    body; here it is centred on world -x, the direction the environment's grasps come from
//    (approach yaws -30..30 deg about -x). Centred on the robot, the window would test
//    directions the gripper never uses.
//  - The candidate obstacle "in the way" is chosen by the signed angle between its direction and
//    the least blocked one; the authors compare an index-space centre with an angle in 0..360,
//    which penalises obstacles on one side (a wrap-around slip, not a design choice).
//  - Feasibility: the authors' motion-planning checks of candidates are commented out in their
//    code (an "MP version"); the paper's baseline checks spots for feasibility. Here the kept
//    candidates, lowest b first, are verified with the environment's canPlace query (its time is
//    planning time) and the first that passes is used; if none does, the lowest-b one is tried
//    and the environment's step reports the failure. Blockers are chosen by VFH+ alone.
//  - Too few spots: when no candidate survives A, BT and BO, the authors relocate extra
//    obstacles first (the N(CF) < N(ORE) branch); here BO, then BT, are dropped in turn so that
//    a spot is still chosen, and the environment judges it.
//  - Walls: envClass.get_obs_wall returns no wall points (its lines are commented out), so walls
//    are not obstacles here either; the environment's checks see them.
//  - One step at a time: the plan is recomputed from each observation (the authors plan the
//    order once and execute it); with the same state both give the same next action.
#include <algorithm>
#include <cmath>
#include <random>

#include "agents/agent.h"
#include "baselines/vfh_histogram.h"
#include "sim/common/random.h"
#include "sim/task/observation_view.h"

namespace ortamp {
namespace {

class VfhPlusAgent : public Agent {
 public:
  VfhPlusAgent()
      : eta_deg_(declareParam("eta_deg", 30, "half-width of the approach window (deg)")),
        sectors_(declareParam("sectors", 60, "sectors over the window (the authors' 60)")),
        r_robot_(declareParam("r_robot_m", 0.035, "the gripper as a disc, radius (m)")),
        r_safety_(declareParam("r_safety_m", 0.002, "safety margin of the enlargement (m)")),
        margin_(declareParam("margin_m", 0.01, "added to every enlarged radius (m)")),
        d_max_(declareParam("d_max_m", 2.0, "obstacles farther than this are ignored (m)")),
        b_(declareParam("b", 0.5, "magnitude slope: round(c^2 (a - b d^2))")),
        c_(declareParam("c", 1.0, "certainty of an obstacle")),
        padding_(declareParam("padding_m", 0.02, "free ring around a candidate spot (m)")),
        trials_(declareParam("spot_trials", 1000, "random draws for candidate spots")),
        max_checks_(declareParam("max_feasibility_checks", 20,
                                 "candidate spots verified with the feasibility query")) {}

  std::string name() const override { return "vfh_plus"; }
  void reset(uint64_t seed) override { rng_.seed(seed); }

  Action act(const Observation& o) override {
    if (!o.query) throw UserError("vfh_plus needs the environment's feasibility query");
    const VfhPlusParams p = params();
    const std::vector<ObjectXY> objects = objectsById(o);
    const double r = o.object_radius_m, base = o.base_nominal_x_m;
    const double approach = 180;  // world -x, seen from the target
    const int n = static_cast<int>(objects.size());
    std::vector<int> order = vfhRemovalOrder(objects, r, approach, n - 1, p);
    if (order.empty()) {
      const std::vector<ObjectXY> others = othersThan(objects, 0, {});
      const VfhPlusResult t =
          vfhPlus(objects[0], r, others, std::vector<double>(others.size(), r), approach, p);
      if (t.accessible || n == 1) return graspTargetAction(o, base);
      order = {t.in_the_way + 1};  // the chain closed a loop: the target's own blocker
    }
    const int moving = order.front();
    const std::vector<Candidate> spots = candidates(o, objects, moving, order, approach, p);
    std::vector<const Candidate*> ranked;
    for (const Candidate& c : spots) ranked.push_back(&c);
    std::stable_sort(ranked.begin(), ranked.end(),
                     [](const Candidate* x, const Candidate* y) { return x->rank() < y->rank(); });
    int checks = 0;
    for (const Candidate* c : ranked) {
      if (checks >= max_checks_) break;
      ++checks;
      if (o.query->canPlace(objects, moving, c->spot, base))
        return relocationAction(o, moving, c->spot, base);
    }
    if (!ranked.empty()) return relocationAction(o, moving, ranked.front()->spot, base);
    return relocationAction(o, moving, spotOf(o, unitSymmetric(rng_), unitSymmetric(rng_)), base);
  }

 private:
  struct Candidate {
    ObjectXY spot;
    bool accessible = false, blocks_target = true, blocks_obstacle = true;
    int b = 0;
    // Kept candidates (A, not BT, not BO) by b first; then without BO, then without BT.
    std::pair<int, int> rank() const {
      const int tier = !accessible ? 4 : blocks_target ? 3 : blocks_obstacle ? 2 : 1;
      return {tier, b};
    }
  };

  VfhPlusParams params() const {
    VfhPlusParams p;
    p.eta_deg = eta_deg_;
    p.n_sectors = std::max(2, static_cast<int>(sectors_));
    p.r_robot_m = r_robot_;
    p.r_safety_m = r_safety_;
    p.margin_m = margin_;
    p.d_max_m = d_max_;
    p.b = b_;
    p.c = c_;
    return p;
  }

  bool accessibleAmong(const ObjectXY& at, double r, const std::vector<ObjectXY>& others,
                       double approach, const VfhPlusParams& p) const {
    return vfhPlus(at, r, others, std::vector<double>(others.size(), r), approach, p).accessible;
  }

  std::vector<Candidate> candidates(const Observation& o, const std::vector<ObjectXY>& objects,
                                    int moving, const std::vector<int>& order, double approach,
                                    const VfhPlusParams& p) {
    const double r = o.object_radius_m, clear = r + padding_;
    const double x0 = std::max(o.workspace_x_min_m, o.place_x_min_m) + clear;
    const double x1 = std::min(o.workspace_x_max_m, o.place_x_max_m) - clear;
    const double y0 = std::max(o.workspace_y_min_m, o.place_y_min_m) + clear;
    const double y1 = std::min(o.workspace_y_max_m, o.place_y_max_m) - clear;
    std::vector<Candidate> out;
    if (x1 <= x0 || y1 <= y0) return out;
    // get_max_can: random free points, clear of the objects and of each other.
    for (int k = 0; k < static_cast<int>(trials_); ++k) {
      const ObjectXY s{x0 + unitInterval(rng_) * (x1 - x0), y0 + unitInterval(rng_) * (y1 - y0)};
      bool ok = true;
      for (const ObjectXY& q : objects) ok = ok && distance(q, s) > r + clear;
      for (const Candidate& c : out) ok = ok && distance(c.spot, s) > 2 * clear;
      if (ok) out.push_back({s});
    }
    const std::vector<int> later(order.begin() + 1, order.end());
    for (Candidate& c : out) {
      // A: accessible with the moved obstacle gone and the target present.
      c.accessible = accessibleAmong(c.spot, r, othersThan(objects, moving, {}), approach, p);
      // BT: blocks the target once the whole removal order is gone (the target's own view).
      std::vector<ObjectXY> rest = othersThan(objects, 0, order, {c.spot});
      c.blocks_target = !accessibleAmong(objects[0], r, rest, approach, p);
      // BO: blocks an obstacle still to be moved (the non-moved obstacles and this spot).
      c.blocks_obstacle = false;
      for (int j : later) {
        std::vector<int> gone = order;
        gone.push_back(0);
        const std::vector<ObjectXY> around = othersThan(objects, j, gone, {c.spot});
        c.blocks_obstacle =
            c.blocks_obstacle || !accessibleAmong(objects[j], r, around, approach, p);
      }
    }
    // b: how many other kept candidates this one would block (moved obstacle gone, no target).
    for (Candidate& cb : out) {
      if (cb.rank().first != 1) continue;
      for (const Candidate& ci : out) {
        if (&ci == &cb || ci.rank().first != 1) continue;
        const std::vector<ObjectXY> around = othersThan(objects, moving, {0}, {cb.spot});
        cb.b += !accessibleAmong(ci.spot, r, around, approach, p);
      }
    }
    return out;
  }

  double& eta_deg_;
  double& sectors_;
  double& r_robot_;
  double& r_safety_;
  double& margin_;
  double& d_max_;
  double& b_;
  double& c_;
  double& padding_;
  double& trials_;
  double& max_checks_;
  std::mt19937_64 rng_;
};

}  // namespace

ORTAMP_REGISTER_AGENT(
    VfhPlusAgent, "vfh_plus",
    "modified VFH+ after the authors' code: greedy chain, scored spots (baseline)");

}  // namespace ortamp
