// The agent contract, for every registered agent (one parameterised suite over the registry, as
// OMPL tests every planner through one factory), and the VFH+ histogram's geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "agents/agent.h"
#include "agents/learning/learning_agent.h"
#include "baselines/vfh_histogram.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

std::vector<std::string> registeredNames() {
  std::vector<std::string> names;
  for (const AgentInfo& info : AgentRegistry::instance().all()) names.push_back(info.name);
  return names;
}

struct Trace {
  std::vector<std::string> actions;
  bool success = false;
  bool operator==(const Trace& o) const { return actions == o.actions && success == o.success; }
};

std::string describe(const Action& a) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%d %.17g %.17g %.17g %.17g", a.object, a.base[0], a.base[1],
                a.place[0], a.place[1]);
  return buf;
}

// Runs one episode, checking every action against the contract on the way.
Trace play(Env& env, Agent& agent, const Instance& inst, uint64_t seed) {
  Trace t;
  Observation o = env.reset(inst, seed);
  agent.reset(seed);
  while (!env.done()) {
    const Action a = agent.act(o);
    EXPECT_GE(a.object, 0);
    EXPECT_LT(a.object, static_cast<int>(o.ids.size()));
    for (double v : {a.base[0], a.base[1], a.place[0], a.place[1]}) {
      EXPECT_TRUE(std::isfinite(v));
      EXPECT_GE(v, -1.0);
      EXPECT_LE(v, 1.0);
    }
    t.actions.push_back(describe(a));
    const StepResult r = env.step(a);
    t.success = r.terminated;
    o = r.observation;
  }
  return t;
}

// An agent ready to act on N = 5: a learned one gets fresh, seeded networks (the contract holds
// for any weights; trained models are checked by the bench).
std::unique_ptr<Agent> makeReady(const std::string& name) {
  std::unique_ptr<Agent> agent = AgentRegistry::instance().make(name);
  if (auto* learned = dynamic_cast<LearningAgent*>(agent.get())) learned->initialize(5, 3);
  return agent;
}

class AgentConformance : public ::testing::TestWithParam<std::string> {
 protected:
  static void SetUpTestSuite() {
    scene_ = new SceneConfig(testing_support::defaultScene());
    world_ = new std::shared_ptr<const World>(std::make_shared<const World>(*scene_, 5));
    set_ = new InstanceSet(
        readInstanceSetFile(*scene_, std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/n05.json"));
  }
  static SceneConfig* scene_;
  static std::shared_ptr<const World>* world_;
  static InstanceSet* set_;
};
SceneConfig* AgentConformance::scene_ = nullptr;
std::shared_ptr<const World>* AgentConformance::world_ = nullptr;
InstanceSet* AgentConformance::set_ = nullptr;

TEST_P(AgentConformance, NameMatchesTheRegistryAndLearnedApiIsHonest) {
  std::unique_ptr<Agent> agent = AgentRegistry::instance().make(GetParam());
  EXPECT_EQ(agent->name(), GetParam());
  if (!agent->learned()) {
    const std::string path = testing_support::tempDir("agent_" + GetParam()) + "/model";
    EXPECT_THROW(agent->save(path), UserError);
    EXPECT_THROW(agent->load(path), UserError);
    EXPECT_NE(::access(path.c_str(), F_OK), 0) << "a failed save wrote " << path;
  } else {
    // A learned agent is a LearningAgent, and what it saves it loads back, acting the same.
    ASSERT_NE(dynamic_cast<LearningAgent*>(agent.get()), nullptr);
    std::unique_ptr<Agent> trained = makeReady(GetParam());
    const std::string path = testing_support::tempDir("agent_" + GetParam()) + "/model.pt";
    trained->save(path);
    agent->load(path);
    Env env(*world_);
    EXPECT_EQ(play(env, *agent, set_->instances[0], 5), play(env, *trained, set_->instances[0], 5));
  }
  EXPECT_THROW(agent->setParam("no_such_parameter", 1), UserError);
  EXPECT_THROW(agent->param("no_such_parameter"), UserError);
  for (const AgentParam& p : agent->params()) {
    EXPECT_FALSE(p.doc.empty()) << p.name;
    EXPECT_EQ(agent->param(p.name), p.value) << p.name;  // the getter reads the table
  }
  if (!agent->params().empty()) {
    const AgentParam first = agent->params().front();
    const double value = first.range ? first.range->hi : 0.25;
    agent->setParam(first.name, value);
    EXPECT_EQ(agent->param(first.name), value) << first.name;
  }
  // A ranged setting refuses a value outside its range, and a fraction where it counts.
  for (const AgentParam& p : agent->params()) {
    if (!p.range) continue;
    if (std::isfinite(p.range->hi)) {
      EXPECT_THROW(agent->setParam(p.name, p.range->hi + 1), UserError) << p.name;
    }
    if (p.range->integer && p.range->lo < p.range->hi) {
      EXPECT_THROW(agent->setParam(p.name, p.range->lo + 0.5), UserError) << p.name;
    }
    EXPECT_EQ(agent->param(p.name), p.value) << "a refused value was kept: " << p.name;
  }
}

TEST_P(AgentConformance, ActionsInRangeAndDeterministicUnderASeed) {
  Env env(*world_);
  std::unique_ptr<Agent> a = makeReady(GetParam());
  std::unique_ptr<Agent> b = makeReady(GetParam());
  for (int i : {0, 1}) {
    const Trace first = play(env, *a, set_->instances[i], 100 + i);
    const Trace again = play(env, *b, set_->instances[i], 100 + i);
    EXPECT_EQ(first, again) << "instance " << i;
  }
}

TEST_P(AgentConformance, ResetIsHonouredAndNoStateLeaksBetweenEpisodes) {
  Env env(*world_);
  std::unique_ptr<Agent> fresh = makeReady(GetParam());
  const Trace clean = play(env, *fresh, set_->instances[2], 7);
  // The same agent object, after another episode in between, must act as a fresh one.
  std::unique_ptr<Agent> used = makeReady(GetParam());
  play(env, *used, set_->instances[3], 8);
  EXPECT_EQ(play(env, *used, set_->instances[2], 7), clean);
}

// Beyond the contract: what the seed and the search are for.
class KeptSetN5 : public ::testing::Test {
 protected:
  KeptSetN5()
      : scene_(testing_support::defaultScene()),
        env_(std::make_shared<const World>(scene_, 5)),
        set_(readInstanceSetFile(scene_,
                                 std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/n05.json")) {}
  // Relocations of a successful episode (the actions before the final grasp), or -1.
  int relocations(const std::string& agent_name, int index, uint64_t seed) {
    std::unique_ptr<Agent> agent = AgentRegistry::instance().make(agent_name);
    const Trace t = play(env_, *agent, set_.instances[index], seed);
    return t.success ? static_cast<int>(t.actions.size()) - 1 : -1;
  }
  SceneConfig scene_;
  Env env_;
  InstanceSet set_;
};

TEST_F(KeptSetN5, TheRandomAgentsSeedChangesItsActions) {
  std::unique_ptr<Agent> agent = AgentRegistry::instance().make("random");
  const Trace a = play(env_, *agent, set_.instances[0], 1);
  const Trace b = play(env_, *agent, set_.instances[0], 2);
  EXPECT_NE(a.actions, b.actions);
}

TEST_F(KeptSetN5, TheOracleNeedsNoMoreRelocationsThanTheBaseline) {
  // On the first twelve kept instances: the oracle solves every certified one, never with more
  // actions than vfh_plus where vfh_plus succeeds, and solves some that vfh_plus (its base held
  // at the nominal pose) does not.
  int only_oracle = 0, certified = 0;
  for (int i = 0; i < 12; ++i) {
    const int oracle = relocations("oracle", i, 0), vfh = relocations("vfh_plus", i, 0);
    if (set_.instances[i].certificate.certified()) {
      ++certified;
      EXPECT_GE(oracle, 0) << "certified instance " << i;
    }
    if (vfh >= 0) {
      EXPECT_LE(oracle, vfh) << "instance " << i;
    }
    only_oracle += vfh < 0 && oracle >= 0;
  }
  EXPECT_GE(certified, 10);
  EXPECT_GE(only_oracle, 3);
}

INSTANTIATE_TEST_SUITE_P(Registry, AgentConformance, ::testing::ValuesIn(registeredNames()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

TEST(AgentRegistry, ListsTheBaselinesAndRejectsUnknownNames) {
  for (const char* name : {"vfh_plus", "random", "oracle", "nearest_first"})
    EXPECT_TRUE(AgentRegistry::instance().contains(name)) << name;
  // The error names the known agents.
  testing_support::expectUserError([] { AgentRegistry::instance().make("alphago"); }, "vfh_plus");
}

class NamedAgent : public Agent {
 public:
  explicit NamedAgent(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  void reset(uint64_t /*seed*/) override {}
  Action act(const Observation& /*o*/) override { return {}; }

 private:
  std::string name_;
};

TEST(AgentRegistry, ANameRegisteredTwiceIsRefusedNamingBothFiles) {
  AgentRegistry registry;  // not the global one: the suite's agents stay as they are
  registry.add({"twin", "first", [] { return std::make_unique<NamedAgent>("twin"); }, "a.cc"});
  EXPECT_NO_THROW(registry.check());
  registry.add({"twin", "second", [] { return std::make_unique<NamedAgent>("twin"); }, "b.cc"});
  try {
    registry.check();
    ADD_FAILURE() << "a duplicate name was accepted";
  } catch (const RegistryError& e) {
    EXPECT_STREQ(e.what(),
                 "agent 'twin' is registered twice: in a.cc and in b.cc (give each "
                 "agent its own name)");
  }
  EXPECT_THROW(registry.all(), RegistryError);
  EXPECT_THROW(registry.make("twin"), RegistryError);
  // The shipped registry has no such problem, and `ortamp` checks it at start-up.
  EXPECT_NO_THROW(AgentRegistry::instance().check());
}

TEST(AgentRegistry, ANameThatDiffersFromTheRegisteredOneIsRefusedAtMake) {
  AgentRegistry registry;
  registry.add({"copied", "", [] { return std::make_unique<NamedAgent>("original"); }, "c.cc"});
  try {
    registry.make("copied");
    ADD_FAILURE() << "a name() mismatch was accepted";
  } catch (const RegistryError& e) {
    EXPECT_NE(std::string(e.what()).find("registered as 'copied' in c.cc says its name() is "
                                         "'original'"),
              std::string::npos)
        << e.what();
  }
}

// The README's "Adding an agent" snippet is the compiled example file, byte for byte (so it
// builds under -Werror, and its class sits in an anonymous namespace).
TEST(AgentRegistry, TheReadmeSnippetIsTheCompiledExampleFile) {
  const auto read = [](const std::string& path) {
    std::ifstream in(std::string(ORTAMP_SOURCE_DIR) + "/" + path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  const std::string readme = read("README.md"), file = read("baselines/nearest_first.cc");
  const size_t section = readme.find("### Adding an agent");
  ASSERT_NE(section, std::string::npos);
  const size_t open = readme.find("```cpp\n", section);
  ASSERT_NE(open, std::string::npos);
  const size_t begin = open + 7, close = readme.find("\n```\n", begin);
  ASSERT_NE(close, std::string::npos);
  ASSERT_FALSE(file.empty());
  EXPECT_EQ(readme.substr(begin, close + 1 - begin), file);
  EXPECT_NE(file.find("namespace {"), std::string::npos) << "the class must be file-local";
}

TEST(VfhHistogram, ObstacleInFrontBlocksSectorZeroWithTheRightHalfAngle) {
  VfhParams p;
  const ObjectXY robot{0.35, 0.0};
  // Target at x = 1.0; obstacle 0.1 m towards the robot: beta = 0, d = 0.1.
  const std::vector<ObjectXY> objects = {{1.0, 0.0}, {0.9, 0.0}};
  const VfhHistogram h = vfhHistogram(objects, robot, {}, p);
  const double r = p.r_gripper_m + p.r_safety_m + 2 * p.r_object_m;  // 0.14 > d: lambda = 90
  EXPECT_GT(r, 0.1);
  const double mag = p.c * p.c * (p.a - p.a / (p.d_max_m * p.d_max_m) * 0.01);
  EXPECT_NEAR(h.at(0), mag, 1e-12);
  EXPECT_NEAR(h.at(89), mag, 1e-12);
  EXPECT_EQ(h.at(180), 0.0) << "behind the target is free";
  int sector = 0;
  EXPECT_FALSE(vfhBestFreeSector(h, p, &sector));
  // Farther away, lambda = asin(r / d): at d = 0.28, 30 degrees.
  const std::vector<ObjectXY> far = {{1.0, 0.0}, {0.72, 0.0}};
  const VfhHistogram hf = vfhHistogram(far, robot, {}, p);
  const double lambda = std::asin(r / 0.28) * 180 / M_PI;
  EXPECT_NEAR(lambda, 30.0, 1e-9);
  EXPECT_GT(hf.at(29), 0.0);
  EXPECT_EQ(hf.at(32), 0.0);
  // Beyond d_max the obstacle is ignored.
  const std::vector<ObjectXY> beyond = {{1.0, 0.0}, {0.6, 0.0}};
  EXPECT_TRUE(vfhBestFreeSector(vfhHistogram(beyond, robot, {}, p), p, &sector));
  EXPECT_EQ(sector, 0);
  EXPECT_EQ(vfhBlockers(objects, robot, {}, p), std::vector<int>{1});
  EXPECT_TRUE(vfhBlockers(objects, robot, {false, true}, p).empty()) << "removed obstacles";
}

// The authors' VFH+ (VFHplus_mobile.py), as vfhPlus reimplements it. Approach from world -x.
TEST(VfhPlus, EnlargedRadiusSectorsAndTheObstacleInTheWay) {
  const VfhPlusParams p;
  const double r = 0.035;
  const ObjectXY target{1.0, 0.0};
  // 0.035 + 0.002 + 0.035 + 0.035 + 0.01 = 0.117 m: an obstacle 0.10 m in front covers 90 deg.
  VfhPlusResult h = vfhPlus(target, r, {{0.9, 0.0}}, {r}, 180, p);
  EXPECT_FALSE(h.accessible);
  EXPECT_EQ(h.in_the_way, 0);
  ASSERT_EQ(h.magnitude.size(), 60u);
  for (int m : h.magnitude) EXPECT_EQ(m, 1) << "round(c^2 (a - b d^2)) = 1 within d_max";
  // At 0.30 m it covers asin(0.117 / 0.3) = 22.95 deg: the free sector nearest the centre is
  // index 53 of linspace(-30, 30, 60), at +23.9 deg (index 6, at -23.9 deg, is one further).
  h = vfhPlus(target, r, {{0.7, 0.0}}, {r}, 180, p);
  EXPECT_TRUE(h.accessible);
  EXPECT_NEAR(h.direction_deg, -30 + 53 * 60.0 / 59, 1e-9);
  EXPECT_EQ(h.magnitude[29], 1);
  EXPECT_EQ(h.magnitude[53], 0);
  EXPECT_EQ(h.magnitude[6], 0);
  EXPECT_EQ(h.magnitude[7], 1);
  // Two obstacles over one sector add up; behind the target nothing counts.
  h = vfhPlus(target, r, {{0.9, 0.0}, {0.88, 0.01}, {1.1, 0.0}}, {r, r, r}, 180, p);
  EXPECT_EQ(h.magnitude[30], 2);
  // Beyond d_max (+ r_robot + r_safety) an obstacle is ignored.
  VfhPlusParams near = p;
  near.d_max_m = 0.05;
  EXPECT_TRUE(vfhPlus(target, r, {{0.9, 0.0}}, {r}, 180, near).accessible);
  // The window follows the approach direction: from +y the same obstacle is off to the side.
  EXPECT_TRUE(vfhPlus(target, r, {{0.7, 0.0}}, {r}, 90, p).accessible);
}

TEST(VfhPlus, TheGreedyChainMovesTheFirstAccessibleBlockerFirst) {
  const VfhPlusParams p;
  const double r = 0.035;
  // Target (id 0) behind obstacle 1, which is itself behind obstacle 2 (nearest the robot);
  // obstacle 3 stands far to the side.
  const std::vector<ObjectXY> objects = {{1.10, 0.0}, {0.98, 0.0}, {0.87, 0.0}, {0.95, 0.30}};
  EXPECT_EQ(vfhChainHead(objects, r, 0, {}, 180, p), 2) << "2 is accessible, 1 is not";
  EXPECT_EQ(vfhChainHead(objects, r, 0, {2}, 180, p), 1);
  EXPECT_EQ(vfhChainHead(objects, r, 0, {1, 2}, 180, p), 0);
  EXPECT_EQ(vfhRemovalOrder(objects, r, 180, 3, p), (std::vector<int>{2, 1}));
  EXPECT_TRUE(vfhRemovalOrder({{1.1, 0.0}, {0.95, 0.3}}, r, 180, 1, p).empty());
}

}  // namespace
}  // namespace ortamp
