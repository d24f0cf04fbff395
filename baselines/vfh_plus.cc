// `vfh_plus`: the paper's baseline (Lee et al., ICRA 2019, as Lee, Kang and Kim describe it).
// A polar histogram around the target decides which obstacles block it; a breadth-first search
// over removal sets finds the smallest set whose removal opens a sector; the one of them nearest
// the robot is relocated to a randomly sampled spot that is free, does not block the target and
// passes the environment's feasibility check. The base stays at its nominal pose, as the paper
// assumed for the baseline.
#include <cmath>
#include <deque>
#include <random>
#include <set>

#include "agents/agent.h"
#include "agents/observation_view.h"
#include "baselines/vfh_histogram.h"
#include "sim/random.h"

namespace ortamp {
namespace {

class VfhPlusAgent : public Agent {
 public:
  VfhPlusAgent()
      : eta_deg_(declareParam("eta_deg", 30, "half-width of the approach window (deg)")),
        r_gripper_(declareParam("r_gripper_m", 0.06, "half-width of the open gripper (m)")),
        r_safety_(declareParam("r_safety_m", 0.01, "safety margin added to every radius (m)")),
        a_(declareParam("a", 1.0, "magnitude at distance 0")),
        c_(declareParam("c", 1.0, "certainty of an obstacle")),
        d_max_(declareParam("d_max_m", 0.35, "obstacles farther than this are ignored (m)")),
        max_depth_(declareParam("max_removals", 4, "deepest removal set searched")),
        spot_samples_(declareParam("spot_samples", 1000, "random spots drawn per obstacle")),
        max_checks_(declareParam("max_feasibility_checks", 20,
                                 "spots verified with the feasibility query per obstacle")) {}

  std::string name() const override { return "vfh_plus"; }
  void reset(uint64_t seed) override { rng_.seed(seed); }

  Action act(const Observation& o) override {
    if (!o.query) throw UserError("vfh_plus needs the environment's feasibility query");
    const VfhParams p = params(o);
    const std::vector<ObjectXY> objects = objectsById(o);
    const double base = o.base_nominal_x_m;
    const std::vector<bool> none(objects.size(), false);
    int sector = 0;
    if (vfhBestFreeSector(vfhHistogram(objects, o.robot_reference, none, p), p, &sector) &&
        o.query->canGrasp(objects, 0, base))
      return graspTargetAction(o, base);

    std::vector<int> removal = removalSet(objects, o.robot_reference, p);
    if (removal.empty()) removal = nearestToTarget(objects);
    // Relocate the one nearest the robot first: it is the one the gripper can reach.
    std::sort(removal.begin(), removal.end(), [&](int x, int y) {
      return distance(objects[x], o.robot_reference) < distance(objects[y], o.robot_reference);
    });
    std::vector<bool> removed(objects.size(), false);
    for (int id : removal) removed[id] = true;
    // The blockers beyond the removal set come after it, in case none of the set can be grasped.
    for (int id :
         vfhBlockers(objects, o.robot_reference, std::vector<bool>(objects.size(), false), p))
      if (std::find(removal.begin(), removal.end(), id) == removal.end()) removal.push_back(id);
    bool have_fallback = false;
    Action fallback;
    for (int id : removal) {
      if (!o.query->canGrasp(objects, id, base)) continue;
      int checks = 0;
      for (int k = 0; k < static_cast<int>(spot_samples_) && checks < max_checks_; ++k) {
        const ObjectXY spot = spotOf(o, unit(), unit());
        if (!o.query->spotIsFree(objects, id, spot)) continue;
        if (blocksTarget(objects, id, spot, removed, o.robot_reference, p)) continue;
        if (!have_fallback) {
          fallback = relocationAction(o, id, spot, base);
          have_fallback = true;
        }
        ++checks;
        if (o.query->canPlace(objects, id, spot, base)) return relocationAction(o, id, spot, base);
      }
    }
    // Nothing verified: the best unverified guess (the step will tell).
    if (have_fallback) return fallback;
    return relocationAction(o, removal.front(), spotOf(o, unit(), unit()), base);
  }

 private:
  VfhParams params(const Observation& o) const {
    VfhParams p;
    p.eta_deg = eta_deg_;
    p.r_gripper_m = r_gripper_;
    p.r_safety_m = r_safety_;
    p.r_object_m = o.object_radius_m;
    p.a = a_;
    p.c = c_;
    p.d_max_m = d_max_;
    return p;
  }

  // Breadth-first over removal sets, smallest first: the first set that opens a sector.
  std::vector<int> removalSet(const std::vector<ObjectXY>& objects, const ObjectXY& robot,
                              const VfhParams& p) const {
    std::deque<std::vector<int>> queue{{}};
    std::set<std::vector<int>> seen;
    int expanded = 0;
    while (!queue.empty() && expanded < 5000) {
      const std::vector<int> set = queue.front();
      queue.pop_front();
      ++expanded;
      std::vector<bool> ignore(objects.size(), false);
      for (int id : set) ignore[id] = true;
      int sector = 0;
      if (!set.empty() && vfhBestFreeSector(vfhHistogram(objects, robot, ignore, p), p, &sector))
        return set;
      if (static_cast<int>(set.size()) >= static_cast<int>(max_depth_)) continue;
      for (int b : vfhBlockers(objects, robot, ignore, p)) {
        std::vector<int> next = set;
        next.push_back(b);
        std::sort(next.begin(), next.end());
        if (seen.insert(next).second) queue.push_back(next);
      }
    }
    return {};
  }

  static std::vector<int> nearestToTarget(const std::vector<ObjectXY>& objects) {
    std::vector<int> ids;
    for (size_t j = 1; j < objects.size(); ++j) ids.push_back(static_cast<int>(j));
    std::sort(ids.begin(), ids.end(), [&](int x, int y) {
      return distance(objects[x], objects[0]) < distance(objects[y], objects[0]);
    });
    if (ids.size() > 1) ids.resize(1);
    return ids;
  }

  // Would the obstacle at `spot` block the target's approach window (with `removed` gone)?
  static bool blocksTarget(std::vector<ObjectXY> objects, int id, const ObjectXY& spot,
                           std::vector<bool> removed, const ObjectXY& robot, const VfhParams& p) {
    objects[id] = spot;
    removed[id] = false;
    for (int b : vfhBlockers(objects, robot, removed, p))
      if (b == id) return true;
    return false;
  }

  double unit() { return unitSymmetric(rng_); }

  double& eta_deg_;
  double& r_gripper_;
  double& r_safety_;
  double& a_;
  double& c_;
  double& d_max_;
  double& max_depth_;
  double& spot_samples_;
  double& max_checks_;
  std::mt19937_64 rng_;
};

}  // namespace

ORTAMP_REGISTER_AGENT(VfhPlusAgent, "vfh_plus",
                      "modified VFH+ with sampled relocation (the paper's baseline)");

}  // namespace ortamp
