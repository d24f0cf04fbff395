// `nearest_first`: the worked example of adding an agent (see the README). Grasp the target if
// the environment's check says it can be grasped; otherwise move the obstacle nearest the robot
// to the first spot of a fixed list (the back corners first) that the check accepts.
#include "agents/agent.h"
#include "sim/task/observation_view.h"

namespace ortamp {
namespace {

class NearestFirstAgent : public Agent {
 public:
  std::string name() const override { return "nearest_first"; }
  void reset(uint64_t /*seed*/) override {}  // no state: deterministic by construction

  Action act(const Observation& o) override {
    if (!o.query) throw UserError("nearest_first needs the environment's feasibility query");
    const std::vector<ObjectXY> objects = objectsById(o);
    const double base = o.base_nominal_x_m;
    if (o.query->canGrasp(objects, 0, base)) return graspTargetAction(o, base);
    const int nearest = o.ids.size() > 1 ? o.ids[1] : 0;  // numbering: 1 is nearest the robot
    // Spots in unit coordinates: back corners, back middle, then the sides further forward.
    static const double kSpots[][2] = {{1, -1},  {1, 1},     {1, 0},   {0.3, -1},
                                       {0.3, 1}, {-0.3, -1}, {-0.3, 1}};
    for (const auto& u : kSpots) {
      const ObjectXY spot = spotOf(o, u[0], u[1]);
      if (o.query->spotIsFree(objects, nearest, spot) &&
          o.query->canRelocate(objects, nearest, spot, base))
        return relocationAction(o, nearest, spot, base);
    }
    return relocationAction(o, nearest, spotOf(o, 1, -1), base);
  }
};

}  // namespace

ORTAMP_REGISTER_AGENT(NearestFirstAgent, "nearest_first",
                      "example: move the nearest obstacle to a back corner, then grasp");

}  // namespace ortamp
