// `random`: uniform actions over the whole action space. The floor every agent must beat.
#include <random>

#include "agents/agent.h"
#include "sim/common/random.h"

namespace ortamp {
namespace {

class RandomAgent : public Agent {
 public:
  std::string name() const override { return "random"; }
  void reset(uint64_t seed) override { rng_.seed(seed); }
  Action act(const Observation& obs) override {
    Action a;
    a.object = static_cast<int>(rng_() % obs.ids.size());
    a.base = {unit(), unit()};
    a.place = {unit(), unit()};
    return a;
  }

 private:
  double unit() { return unitSymmetric(rng_); }
  std::mt19937_64 rng_;
};

}  // namespace

ORTAMP_REGISTER_AGENT(RandomAgent, "random", "uniform random actions (the floor)");

}  // namespace ortamp
