// The learned agents' shared pieces and hybrid SAC: the distributions against hand-computed
// values, the replay buffer, model and checkpoint files (round trips and every refusal), and the
// training loop's repeatability and resume.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "agents/hybrid_sac_losses.h"
#include "agents/learning/hyperparameters.h"
#include "agents/learning/learning_agent.h"
#include "agents/learning/replay_buffer.h"
#include "agents/learning/torch_support.h"
#include "agents/learning/trainer.h"
#include "agents/obstacle_order.h"
#include "sim/model/instance.h"
#include "sim/task/env.h"
#include "sim/task/grasp_sweep.h"
#include "sim/task/observation_view.h"
#include "tests/learned_agent_support.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::expectUserError;

using testing_support::makeLearned;
using testing_support::readAll;

// ---- distributions ----

// The link order of CMakeLists.txt: LibTorch's matrix products go to OpenBLAS, not to the ATLAS
// library Ceres brings in (which made training about 1.7 times slower).
TEST(Blas, LibTorchsMatrixProductIsOpenBlas) {
  void* sgemm = dlsym(RTLD_DEFAULT, "sgemm_");
  ASSERT_NE(sgemm, nullptr) << "no sgemm_ in the process";
  Dl_info where{};
  ASSERT_NE(dladdr(sgemm, &where), 0);
  ASSERT_NE(where.dli_fname, nullptr);
  EXPECT_NE(std::string(where.dli_fname).find("openblas"), std::string::npos)
      << "sgemm_ comes from " << where.dli_fname;
}

TEST(Distributions, NormalLogDensityMatchesHandValues) {
  // log N(0.5; 0, 1) = -0.125 - log sqrt(2 pi)
  const double log_sqrt_2pi = 0.9189385332046727;
  auto lp =
      learning::normalLogProb(torch::tensor({0.5}), torch::tensor({0.0}), torch::tensor({0.0}));
  EXPECT_NEAR(lp.item<double>(), -0.125 - log_sqrt_2pi, 1e-6);
  // x = 1, mean = -1, std = 2: z = 1, so -0.5 - log 2 - log sqrt(2 pi)
  lp = learning::normalLogProb(torch::tensor({1.0}), torch::tensor({-1.0}),
                               torch::tensor({std::log(2.0)}));
  EXPECT_NEAR(lp.item<double>(), -0.5 - std::log(2.0) - log_sqrt_2pi, 1e-6);
}

TEST(Distributions, TanhCorrectionIsLogOneMinusTanhSquaredAndStaysFinite) {
  for (double u : {0.0, 0.5, -1.3, 3.0}) {
    const double expect = std::log(1.0 - std::tanh(u) * std::tanh(u));
    EXPECT_NEAR(learning::tanhLogDetJacobian(torch::tensor({u})).item<double>(), expect, 1e-5) << u;
  }
  // Where tanh rounds to 1 in float, the closed form still gives 2 (log 2 - |u|).
  const double far = learning::tanhLogDetJacobian(torch::tensor({20.0})).item<double>();
  EXPECT_NEAR(far, 2.0 * (std::log(2.0) - 20.0), 1e-4);
}

TEST(Distributions, SquashedGaussianSumsOverTheActionAxis) {
  // eps = 0, mean = 0, std = 1: a = 0, log pi = 4 log N(0; 0, 1), no squashing correction.
  const auto s =
      learning::squashedGaussian(torch::zeros({1, 4}), torch::zeros({1, 4}), torch::zeros({1, 4}));
  EXPECT_EQ(s.log_prob.sizes().vec(), std::vector<int64_t>({1}));
  EXPECT_NEAR(s.log_prob.item<double>(), -4 * 0.9189385332046727, 1e-5);
  // mean = 0.5, eps = 1, std = e^-1: u = 0.5 + e^-1.
  const double u = 0.5 + std::exp(-1.0);
  const auto t = learning::squashedGaussian(torch::full({1, 1}, 0.5), torch::full({1, 1}, -1.0),
                                            torch::ones({1, 1}));
  EXPECT_NEAR(t.action.item<double>(), std::tanh(u), 1e-6);
  const double expect =
      -0.5 + 1.0 - 0.9189385332046727 - std::log(1.0 - std::tanh(u) * std::tanh(u));
  EXPECT_NEAR(t.log_prob.item<double>(), expect, 1e-5);
}

TEST(Distributions, CategoricalDrawsFollowTheProbabilitiesAndRepeatUnderASeed) {
  const float probs[4] = {0.2f, 0.5f, 0.0f, 0.3f};
  std::mt19937_64 rng(5);
  int count[4] = {0, 0, 0, 0};
  const int n = 100000;
  for (int i = 0; i < n; ++i) ++count[learning::sampleCategorical(probs, 4, rng)];
  EXPECT_NEAR(count[0] / double(n), 0.2, 0.01);
  EXPECT_NEAR(count[1] / double(n), 0.5, 0.01);
  EXPECT_EQ(count[2], 0) << "a zero-probability choice was drawn";
  EXPECT_NEAR(count[3] / double(n), 0.3, 0.01);
  std::mt19937_64 a(9), b(9);
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ(learning::sampleCategorical(probs, 4, a), learning::sampleCategorical(probs, 4, b));
  // log_softmax, as the agent uses it for log pi_d: log(e^1 / (e^1 + e^2 + e^3)).
  const auto lp = torch::log_softmax(torch::tensor({1.0, 2.0, 3.0}), 0);
  EXPECT_NEAR(lp[0].item<double>(), 1.0 - std::log(std::exp(1.0) + std::exp(2.0) + std::exp(3.0)),
              1e-6);
}

TEST(Distributions, StandardNormalHasUnitMomentsAndRepeats) {
  std::mt19937_64 rng(3);
  const torch::Tensor x = learning::standardNormal(2000, 5, rng);
  EXPECT_NEAR(x.mean().item<double>(), 0.0, 0.03);
  EXPECT_NEAR(x.std().item<double>(), 1.0, 0.03);
  std::mt19937_64 a(1), b(1);
  EXPECT_TRUE(torch::equal(learning::standardNormal(3, 3, a), learning::standardNormal(3, 3, b)));
}

// ---- replay ----

TEST(ReplayBuffer, KeepsTheNewestTransitionsInARingAndRestoresExactly) {
  ReplayBuffer buffer(3, 2, 1);
  for (int i = 0; i < 5; ++i) {
    const float c = static_cast<float>(i);
    buffer.add({c, c}, i, &c, 10.f * c, {c + 1, c + 1}, i == 4);
  }
  EXPECT_EQ(buffer.size(), 3);
  std::mt19937_64 rng(1);
  ReplayBatch batch;
  buffer.sample(200, rng, &batch);
  std::set<int> seen;
  for (int k = 0; k < batch.size; ++k) {
    const int i = static_cast<int>(batch.discrete[k]);
    seen.insert(i);
    EXPECT_EQ(batch.state[2 * k], static_cast<float>(i));
    EXPECT_EQ(batch.next_state[2 * k + 1], static_cast<float>(i + 1));
    EXPECT_EQ(batch.reward[k], 10.f * i);
    EXPECT_EQ(batch.terminal[k], i == 4 ? 1.f : 0.f);
  }
  EXPECT_EQ(seen, (std::set<int>{2, 3, 4})) << "the two oldest were not overwritten";
  ReplayBuffer copy;
  copy.restore(buffer.storage());
  std::mt19937_64 r1(7), r2(7);
  ReplayBatch b1, b2;
  buffer.sample(10, r1, &b1);
  copy.sample(10, r2, &b2);
  EXPECT_EQ(b1.state, b2.state);
  ReplayBuffer::Storage bad = buffer.storage();
  bad.reward.pop_back();
  expectUserError([&] { copy.restore(bad); }, "do not match");
  expectUserError([&] { buffer.add({1.f}, 0, nullptr, 0.f, {1.f}, false); }, "state of 1");
}

// ---- hybrid SAC: acting and files ----

// The observation with its objects reordered (view index -> observation index), as a world in
// which the environment had numbered them so.
Observation permuted(const Observation& o, const std::vector<int>& order) {
  Observation p = o;
  for (size_t v = 0; v < order.size(); ++v) {
    const size_t i = static_cast<size_t>(order[v]);
    p.state[2 * v] = o.state[2 * i];
    p.state[2 * v + 1] = o.state[2 * i + 1];
    p.ids[v] = o.ids[i];
    p.positions[v] = o.positions[i];
  }
  return p;
}

class HybridSacFiles : public ::testing::Test {
 protected:
  HybridSacFiles()
      : scene_(testing_support::defaultScene()),
        env5_(std::make_shared<const World>(scene_, 5)),
        dir_(testing_support::tempDir("hybrid_sac_files")) {}
  Observation observe5(uint64_t seed) { return env5_.reset(seed); }
  // What `agent` sends for an obstacle at the start of episodes 1..seeds on N = 5 boards (episodes
  // that grasp the target are left out): the board, the object and the spot its action names.
  struct Relocation {
    Observation board;
    int object;
    ObjectXY spot;
  };
  std::vector<Relocation> relocations(LearningAgent& agent, int seeds) {
    std::vector<Relocation> out;
    for (uint64_t seed = 1; seed <= static_cast<uint64_t>(seeds); ++seed) {
      const Observation o = observe5(seed);
      agent.reset(seed);
      const Action a = agent.act(o);
      if (a.object != 0) out.push_back({o, a.object, spotOf(o, a.place[0], a.place[1])});
    }
    return out;
  }
  // relocations() of a fresh agent that samples its actions (eval_mode 0: many spots), with
  // `settings` applied before it is initialised.
  std::vector<Relocation> sampledRelocations(const std::map<std::string, double>& settings,
                                             int seeds) {
    auto agent = makeLearned("hybrid_sac");
    agent->setParam("eval_mode", 0);
    for (const auto& [name, value] : settings) agent->setParam(name, value);
    agent->initialize(5, 8);
    return relocations(*agent, seeds);
  }
  // How many of the spots lie nearer a side wall than wall_m.
  static int nearerTheWalls(const std::vector<Relocation>& moves, double wall_m) {
    int near = 0;
    for (const auto& [o, object, spot] : moves)
      near +=
          std::min(spot.y_m - o.workspace_y_min_m, o.workspace_y_max_m - spot.y_m) < wall_m - 1e-9;
    return near;
  }
  // Two acts in the same state, over 40 boards: of the pairs where both relocate, how many send
  // the second object into the +-half_m square round the first's spot ({near, pairs}).
  std::pair<int, int> secondSpotsNearTheFirst(LearningAgent& agent, double half_m) {
    int near = 0, pairs = 0;
    for (uint64_t seed = 1; seed <= 40; ++seed) {
      const Observation o = observe5(seed);
      agent.reset(seed);
      const Action first = agent.act(o), second = agent.act(o);
      if (first.object == 0 || second.object == 0) continue;
      ++pairs;
      const ObjectXY a = spotOf(o, first.place[0], first.place[1]),
                     b = spotOf(o, second.place[0], second.place[1]);
      near += std::abs(a.x_m - b.x_m) < half_m - 1e-9 && std::abs(a.y_m - b.y_m) < half_m - 1e-9;
    }
    return {near, pairs};
  }
  // A setting out of its range: act refuses it with one line that names it.
  void expectActRefuses(const std::string& name, double value, const std::string& message) {
    auto agent = makeLearned("hybrid_sac");
    agent->initialize(5, 8);
    agent->setParam(name, value);
    agent->reset(1);
    expectUserError([&] { agent->act(observe5(1)); }, message);
  }
  SceneConfig scene_;
  Env env5_;
  std::string dir_;
};

TEST_F(HybridSacFiles, ActWithoutAModelOrForAnotherNIsRefused) {
  auto agent = makeLearned("hybrid_sac");
  agent->reset(1);
  const Observation o = observe5(3);
  expectUserError([&] { agent->act(o); }, "has no model");
  agent->initialize(10, 1);
  expectUserError([&] { agent->act(o); }, "the model is for N = 10");
}

// Both settings of snap_spot: the saved model acts as the agent that saved it, and the model's
// setting wins over the loading agent's.
TEST_F(HybridSacFiles, ASavedModelActsExactlyAsTheAgentThatSavedIt) {
  for (double snap : {0, 1}) {
    auto agent = makeLearned("hybrid_sac");
    agent->setParam("snap_spot", snap);
    agent->initialize(5, 42);
    agent->save(dir_ + "/model.pt");
    auto loaded = makeLearned("hybrid_sac");
    loaded->setParam("snap_spot", 1 - snap);  // the file's setting wins
    loaded->load(dir_ + "/model.pt");
    EXPECT_EQ(loaded->numObjects(), 5);
    EXPECT_EQ(loaded->param("snap_spot"), snap);
    for (uint64_t s : {1, 2, 3}) {
      const Observation o = observe5(s);
      for (double mode : {0, 1, 2, 3}) {
        agent->setParam("eval_mode", mode);
        loaded->setParam("eval_mode", mode);
        agent->reset(s);
        loaded->reset(s);
        const Action a = agent->act(o), b = loaded->act(o);
        EXPECT_EQ(a.object, b.object);
        EXPECT_EQ(a.base, b.base);
        EXPECT_EQ(a.place, b.place);
        for (double v : {a.base[0], a.base[1], a.place[0], a.place[1]}) {
          EXPECT_GE(v, -1.0);
          EXPECT_LE(v, 1.0);
        }
      }
    }
  }
}

// snap_spot = 1: every spot act sends for an obstacle keeps snap_gap_m to every other object (the
// environment's place check would pass it); with snap_spot = 0 the same policy's spots do not.
TEST_F(HybridSacFiles, SnappedSpotsKeepTheirGapToEveryOtherObject) {
  Env env10(std::make_shared<const World>(scene_, 10));
  const double gap = 0.03;
  for (double snap : {1, 0}) {
    auto agent = makeLearned("hybrid_sac");
    agent->setParam("eval_mode", 0);  // sampled: many objects and spots
    agent->setParam("snap_spot", snap);
    agent->setParam("snap_gap_m", gap);
    agent->initialize(10, 8);
    int checked = 0, too_close = 0;
    for (uint64_t seed = 1; seed <= 40; ++seed) {
      const Observation o = env10.reset(seed);
      agent->reset(seed);
      const Action a = agent->act(o);
      if (a.object == 0) continue;
      ++checked;
      const ObjectXY spot = spotOf(o, a.place[0], a.place[1]);
      for (size_t j = 0; j < o.positions.size(); ++j) {
        if (static_cast<int>(j) == a.object) continue;
        const double d = std::hypot(spot.x_m - o.positions[j].x_m, spot.y_m - o.positions[j].y_m);
        too_close += d < 2 * o.object_radius_m + gap;
      }
    }
    ASSERT_GT(checked, 20);
    if (snap == 1)
      EXPECT_EQ(too_close, 0);
    else
      EXPECT_GT(too_close, 0) << "the unsnapped policy never hit an object: the check is idle";
  }
  // Bad settings are refused at the first act, whichever object the policy picks.
  const Observation o = env10.reset(1);
  for (const auto& [key, value, message] :
       {std::tuple{"snap_gap_m", -0.01, "snap_gap_m must be in [0, 1) m"},
        std::tuple{"snap_approach_m", -0.1, "snap_approach_m must be in [0, 1) m"},
        std::tuple{"snap_spot", 2.0, "snap_spot must be 0 or 1"}}) {
    auto agent = makeLearned("hybrid_sac");
    agent->initialize(10, 8);
    agent->setParam(key, value);
    agent->reset(1);
    expectUserError([&] { agent->act(o); }, message);
  }
}

// snap_approach_m > 0: no other object stands in front of a snapped spot within snap_approach_m of
// its line along x (the carried object's way in is clear); without it the same policy's spots do
// have one there, so the check is not idle.
TEST_F(HybridSacFiles, SnappedSpotsHaveAClearWayIn) {
  const double width = 0.095;
  for (double approach : {width, 0.0}) {
    auto agent = makeLearned("hybrid_sac");
    agent->setParam("eval_mode", 0);  // sampled: many objects and spots
    agent->setParam("snap_approach_m", approach);
    agent->initialize(5, 8);
    const std::vector<Relocation> moves = relocations(*agent, 60);
    int blocked = 0;
    for (const auto& [o, object, spot] : moves)
      for (size_t j = 0; j < o.positions.size(); ++j)
        blocked += static_cast<int>(j) != object && o.positions[j].x_m < spot.x_m - 1e-6 &&
                   std::abs(o.positions[j].y_m - spot.y_m) < width - 1e-6;
    ASSERT_GT(moves.size(), 30u);
    if (approach > 0)
      EXPECT_EQ(blocked, 0);
    else
      EXPECT_GT(blocked, 0)
          << "no spot had an object in its way without the rule: the check is idle";
  }
}

// The replay keeps the actor's own spot, not the snapped one the environment saw (to the critics
// the snap is part of the environment). Warm-up actions are uniform draws and snapping draws
// nothing, so the same agent without snapping, from the same seed, shows the actor's spots.
TEST_F(HybridSacFiles, TheReplayKeepsTheActorsSpotNotTheSnappedOne) {
  Env env10(std::make_shared<const World>(scene_, 10));
  auto raw = makeLearned("hybrid_sac"), snapping = makeLearned("hybrid_sac");
  raw->setParam("snap_spot", 0);
  snapping->setParam("snap_spot", 1);
  raw->initialize(10, 5);
  snapping->initialize(10, 5);
  std::vector<Action> actor_actions;
  int snapped = 0;
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    const Observation o = env10.reset(seed);
    const Action mine = raw->explore(o), sent = snapping->explore(o);
    ASSERT_EQ(mine.object, sent.object);
    snapped += sent.place != mine.place;
    snapping->remember(o, sent, -1.0, o, false);
    actor_actions.push_back(mine);
  }
  ASSERT_GT(snapped, 5) << "too few spots were snapped for the check to mean anything";
  const std::string path = dir_ + "/snap_checkpoint.pt";
  snapping->saveCheckpoint(path, "{}");
  torch::serialize::InputArchive archive;
  learning::openArchive(archive, path, {"checkpoint", "hybrid_sac", 10});
  ReplayBuffer replay;
  learning::readReplay(archive, path, &replay);
  const std::vector<float>& c = replay.storage().continuous;  // 4 per transition
  ASSERT_EQ(static_cast<size_t>(replay.size()), actor_actions.size());
  for (size_t i = 0; i < actor_actions.size(); ++i) {
    EXPECT_EQ(c[4 * i + 2], static_cast<float>(actor_actions[i].place[0])) << "transition " << i;
    EXPECT_EQ(c[4 * i + 3], static_cast<float>(actor_actions[i].place[1])) << "transition " << i;
  }
}

TEST_F(HybridSacFiles, ArgmaxModeResamplesOnlyAfterAnUnchangedState) {
  auto agent = makeLearned("hybrid_sac");
  agent->initialize(5, 4);
  agent->setParam("eval_mode", 1);
  agent->setParam("failed_spot_m", 0);  // else the second act moves off the first's spot
  agent->reset(1);
  const Observation o = observe5(5);
  const Action first = agent->act(o);
  const Action again = agent->act(o);
  EXPECT_EQ(first.place, again.place) << "argmax is not deterministic";
  agent->setParam("eval_mode", 2);
  agent->reset(1);
  const Action a1 = agent->act(o);
  const Action a2 = agent->act(o);  // the same state again: the last action failed
  EXPECT_EQ(a1.place, first.place) << "mode 2 starts with the argmax";
  EXPECT_NE(a2.place, a1.place) << "mode 2 did not resample after an unchanged state";
}

// The way-in order on hand-placed objects: the target at (1.0, 0.0), the gripper coming along +x.
TEST(ObstacleOrder, ObstaclesComeByTheirDistanceToTheTargetsWayIn) {
  const ObjectXY t{1.0, 0.0};
  EXPECT_DOUBLE_EQ(wayInDistance(t, {0.90, 0.02}), 0.02);  // in front: beside the ray
  EXPECT_DOUBLE_EQ(wayInDistance(t, {0.85, -0.30}), 0.30);
  EXPECT_DOUBLE_EQ(wayInDistance(t, {1.00, -0.05}), 0.05);  // level with it: still the ray
  EXPECT_DOUBLE_EQ(wayInDistance(t, {1.06, 0.08}), 0.10);   // behind: from the target itself
  Observation o;
  o.positions = {
      t, {0.85, -0.30}, {1.12, 0.00}, {0.90, 0.02}, {1.00, -0.05}, {0.80, 0.10}, {0.95, -0.10}};
  // 1: 0.30, 2: 0.12, 3: 0.02, 4: 0.05, 5: 0.10, 6: 0.10 (a tie with 5: the lower number first).
  EXPECT_EQ(wayInOrder(o), (std::vector<int>{0, 3, 4, 5, 6, 2, 1}));
  o.positions.resize(2);
  EXPECT_EQ(wayInOrder(o), (std::vector<int>{0, 1}));
}

// obstacle_order = 1: the networks see the way-in order. Acting, the agent chooses as the same
// networks would on the reordered observation, named back in the observation's numbering;
// learning, it stores the reordered states and the chosen object's place in them, so two agents,
// one reordering and one shown the reordered observations, stay the same network step by step.
TEST_F(HybridSacFiles, TheWayInOrderIsWhatTheNetworksSeeAndChooseFrom) {
  Env env10(std::make_shared<const World>(scene_, 10));
  auto ordering = makeLearned("hybrid_sac"), plain = makeLearned("hybrid_sac");
  for (auto* agent : {ordering.get(), plain.get()}) {
    agent->setParam("snap_spot", 0);
    agent->setParam("eval_mode", 0);
    agent->setParam("learning_starts", 4);
    agent->setParam("batch_size", 4);
    agent->setParam("hidden_units", 32);
  }
  ordering->setParam("obstacle_order", 1);
  plain->setParam("obstacle_order", 0);
  ordering->initialize(10, 3);
  plain->initialize(10, 3);
  int reordered = 0, moved_back = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    const Observation o = env10.reset(seed), next = env10.reset(seed + 100);
    const std::vector<int> order = wayInOrder(o);
    reordered += !std::is_sorted(order.begin(), order.end());
    const Observation po = permuted(o, order), pnext = permuted(next, wayInOrder(next));
    ordering->reset(seed);
    plain->reset(seed);
    const Action a = ordering->act(o), b = plain->act(po);
    EXPECT_EQ(a.object, order[static_cast<size_t>(b.object)]) << seed;
    moved_back += a.object != b.object;
    EXPECT_EQ(a.place, b.place) << seed;
    EXPECT_EQ(a.base, b.base) << seed;
    // The same transition, told to each in its own terms; then a gradient step each.
    Action pb = b;
    ordering->remember(o, a, -1.0, next, false);
    plain->remember(po, pb, -1.0, pnext, false);
    ordering->learn();
    plain->learn();
  }
  EXPECT_GT(reordered, 6) << "the way-in order was the numbering: the test is idle";
  EXPECT_GT(moved_back, 0) << "no chosen object needed its number mapped back: the test is idle";
  // After the updates the two still act alike.
  const Observation o = env10.reset(77);
  ordering->reset(5);
  plain->reset(5);
  const Action a = ordering->act(o), b = plain->act(permuted(o, wayInOrder(o)));
  EXPECT_EQ(a.object, wayInOrder(o)[static_cast<size_t>(b.object)]);
  EXPECT_EQ(a.place, b.place);

  ordering->setParam("obstacle_order", 2);
  expectUserError([&] { ordering->act(o); }, "obstacle_order must be 0 or 1");
  // A model of one order cannot start a run of the other; a file without the setting is one of 0.
  plain->save(dir_ + "/numbering.pt");
  auto other = makeLearned("hybrid_sac");
  other->setParam("hidden_units", 32);
  other->setParam("obstacle_order", 1);
  other->initialize(10, 1);
  expectUserError([&] { other->startFrom(dir_ + "/numbering.pt"); },
                  "learned with obstacle_order = 0.0, this run has 1.0");
}

// snap_wall_m: no snapped spot lies nearer a side wall than snap_wall_m (the open gripper's
// fingers stand beside the object); with 0 the same policy's spots do, so the check is not idle.
// (act_snap_wall_m = 0: act keeps snap_wall_m, as explore does.)
TEST_F(HybridSacFiles, SnappedSpotsKeepTheirDistanceToTheSideWalls) {
  const double wall = 0.07;
  for (double w : {wall, 0.0}) {
    // Wide draws: tanh puts many at the place bounds.
    const std::vector<Relocation> moves = sampledRelocations(
        {{"snap_wall_m", w}, {"act_snap_wall_m", 0}, {"log_std_min", 1}, {"log_std_max", 2}}, 80);
    const int near_wall = nearerTheWalls(moves, wall);
    ASSERT_GT(moves.size(), 40u);
    if (w > 0)
      EXPECT_EQ(near_wall, 0);
    else
      EXPECT_GT(near_wall, 0) << "no spot came near a wall without the rule: the check is idle";
  }
  expectActRefuses("snap_wall_m", 0.5, "snap_wall_m must be at least 0 m");
}

// act_snap_wall_m: in act the walls are kept that far instead (the linkage is 72 mm either side of
// the object), so no spot lies between snap_wall_m and it; with 0 many do (at the place bounds).
TEST_F(HybridSacFiles, ActKeepsItsOwnDistanceToTheSideWalls) {
  const double trained = 0.07, acting = 0.075;
  for (double w : {acting, 0.0}) {
    const std::vector<Relocation> moves = sampledRelocations(
        {{"snap_wall_m", trained}, {"act_snap_wall_m", w}, {"log_std_min", 1}, {"log_std_max", 2}},
        80);
    EXPECT_EQ(nearerTheWalls(moves, trained), 0);
    const int inside = nearerTheWalls(moves, acting);
    ASSERT_GT(moves.size(), 40u);
    if (w > 0)
      EXPECT_EQ(inside, 0);
    else
      EXPECT_GT(inside, 0) << "no spot came within act_snap_wall_m of a wall: the check is idle";
  }
  expectActRefuses("act_snap_wall_m", 0.5, "act_snap_wall_m must be at least 0 m");
}

// base_on_rail: act's base commands stay on the base's rail (the command range runs past its end
// at the shelf); with 0 wide draws send some past it, and the environment fails their base move.
TEST_F(HybridSacFiles, BaseCommandsStayOnTheRail) {
  for (double on : {1.0, 0.0}) {
    auto agent = makeLearned("hybrid_sac");
    agent->setParam("eval_mode", 0);
    agent->setParam("base_on_rail", on);
    agent->setParam("log_std_min", 1);  // wide draws: tanh puts many at the command bounds
    agent->setParam("log_std_max", 2);
    agent->initialize(5, 8);
    int off_rail = 0, commands = 0;
    for (uint64_t seed = 1; seed <= 40; ++seed) {
      const Observation o = observe5(seed);
      EXPECT_EQ(o.base_x_max_m, scene_.base.x_max_m);
      EXPECT_EQ(o.base_x_min_m, scene_.base.x_min_m);
      agent->reset(seed);
      const Action a = agent->act(o);
      for (double u : a.base) {
        const double x_m = baseOf(o, u);
        off_rail += x_m > o.base_x_max_m || x_m < o.base_x_min_m;
        ++commands;
      }
      const StepResult r = env5_.step(a);
      if (on == 1) {
        EXPECT_EQ(r.info.cause.find("would bring the chassis"), std::string::npos);
      }
    }
    if (on == 1)
      EXPECT_EQ(off_rail, 0);
    else
      EXPECT_GT(off_rail, commands / 10) << "no command left the rail without the rule: idle";
  }
  expectActRefuses("base_on_rail", 2, "base_on_rail must be 0 or 1");
}

// snap_target_way_m: no snapped spot lies in front of the target within the setting of its line
// along x (where the relocated obstacle would block the target again); with 0 some do.
TEST_F(HybridSacFiles, SnappedSpotsKeepOutOfTheTargetsWayIn) {
  const double way = 0.115;
  for (double w : {way, 0.0}) {
    // Draws over much of the board, without the strips behind objects (they cover much of the
    // target's way in).
    const std::vector<Relocation> moves = sampledRelocations(
        {{"snap_target_way_m", w}, {"snap_approach_m", 0}, {"log_std_min", -1}, {"log_std_max", 0}},
        120);
    int in_way = 0;
    for (const auto& [o, object, spot] : moves) {
      const ObjectXY& t = o.positions[0];
      in_way +=
          spot.x_m < t.x_m + o.object_radius_m - 1e-9 && std::abs(spot.y_m - t.y_m) < way - 1e-9;
    }
    ASSERT_GT(moves.size(), 60u);
    if (w > 0)
      EXPECT_EQ(in_way, 0);
    else
      EXPECT_GT(in_way, 0)
          << "no spot came into the target's way without the rule: the check is idle";
  }
  expectActRefuses("snap_target_way_m", -1, "snap_target_way_m must be in [0, 1) m");
}

// The act-only rules leave training as it was: explore's actions, snap included, are the same
// with snap_target_way_m, tried_spot_m, act_snap_wall_m, base_on_rail and failed_spot_m at 0 as at
// their defaults (while act's differ).
TEST_F(HybridSacFiles, ExploreSnapsWithoutTheActOnlyRules) {
  auto with = makeLearned("hybrid_sac"), without = makeLearned("hybrid_sac");
  for (auto* agent : {with.get(), without.get()}) {
    agent->setParam("learning_starts", 0);  // the policy's own draws
    agent->setParam("snap_approach_m", 0);  // as in SnappedSpotsKeepOutOfTheTargetsWayIn
    agent->setParam("log_std_min", -1);
    agent->setParam("log_std_max", 0);
    agent->initialize(5, 8);
  }
  without->setParam("snap_target_way_m", 0);
  without->setParam("tried_spot_m", 0);
  without->setParam("act_snap_wall_m", 0);
  without->setParam("base_on_rail", 0);
  without->setParam("failed_spot_m", 0);
  int in_way = 0;
  for (uint64_t seed = 1; seed <= 120; ++seed) {
    const Observation o = observe5(seed);
    const Action a = with->explore(o), b = without->explore(o);
    ASSERT_EQ(a.object, b.object) << seed;
    ASSERT_EQ(a.place, b.place) << seed;
    const ObjectXY spot = spotOf(o, a.place[0], a.place[1]), &t = o.positions[0];
    in_way += a.object != 0 && spot.x_m < t.x_m + o.object_radius_m &&
              std::abs(spot.y_m - t.y_m) < 0.115 - 1e-9;
  }
  EXPECT_GT(in_way, 0) << "no explored spot was in the target's way: the test is idle";
}

// explore_act_rules: in its share of the episodes, drawn from each episode's seed, explore acts
// as act does (the same networks, so the same action); in the others it samples the policy.
TEST_F(HybridSacFiles, ExploreActsByActsRulesInItsShareOfEpisodes) {
  const auto agentWith = [&](double share) {
    auto agent = makeLearned("hybrid_sac");
    agent->setParam("learning_starts", 0);
    agent->setParam("explore_act_rules", share);
    agent->initialize(5, 8);
    return agent;
  };
  auto acting = agentWith(0);
  const auto sameAsAct = [&](LearningAgent& exploring, int seeds) {
    int same = 0;
    for (uint64_t seed = 1; seed <= static_cast<uint64_t>(seeds); ++seed) {
      const Observation o = observe5(seed);
      exploring.reset(seed);
      acting->reset(seed);
      const Action e = exploring.explore(o), a = acting->act(o);
      same += e.object == a.object && e.base == a.base && e.place == a.place;
    }
    return same;
  };
  auto always = agentWith(1), never = agentWith(0), half = agentWith(0.5);
  EXPECT_EQ(sameAsAct(*always, 40), 40);
  EXPECT_EQ(sameAsAct(*never, 40), 0) << "a sampled continuous action equalled the mean";
  const int halves = sameAsAct(*half, 200);
  EXPECT_GT(halves, 70);
  EXPECT_LT(halves, 130);
  EXPECT_EQ(sameAsAct(*half, 200), halves) << "the share's draw is not the episode seed's";
  auto bad = agentWith(0);
  bad->setParam("explore_act_rules", 1.5);
  expectUserError([&] { bad->reset(1); }, "explore_act_rules must be in [0, 1]");
}

// tried_spot_m: in a state met again (eval_mode 3, after a failure), the next object's snapped
// spot keeps out of the square around the spot sent there before; with 0 it is often the same
// spot (the continuous head does not depend on the object).
TEST_F(HybridSacFiles, AStateMetAgainGetsASpotAwayFromTheOnesTriedThere) {
  const double tried = 0.02;
  for (double t : {tried, 0.0}) {
    auto agent = makeLearned("hybrid_sac");
    agent->setParam("eval_mode", 3);
    agent->setParam("tried_spot_m", t);
    agent->setParam("failed_spot_m", 0);  // the rule for any state, which would hide this one
    agent->initialize(5, 8);
    const auto [near, pairs] = secondSpotsNearTheFirst(*agent, tried);
    ASSERT_GT(pairs, 10);
    if (t > 0)
      EXPECT_EQ(near, 0);
    else
      EXPECT_GT(near, pairs / 4) << "without the rule the spots differed anyway: the test is idle";
  }
  expectActRefuses("tried_spot_m", 1, "tried_spot_m must be in [0, 1) m");
}

// failed_spot_m: a relocation whose step left the state as it was failed, and its spot stays out
// of that square for the rest of the episode. eval_mode 1 keeps no memory by state, so with 0 the
// argmax sends the same object to the same spot again; with the rule the spot moves off it.
TEST_F(HybridSacFiles, TheSpotOfAFailedRelocationIsKeptOut) {
  const double failed = 0.04;
  for (double f : {failed, 0.0}) {
    auto agent = makeLearned("hybrid_sac");
    agent->setParam("eval_mode", 1);
    agent->setParam("failed_spot_m", f);
    agent->initialize(5, 8);
    // The same state twice: to the agent, its first action failed.
    const auto [near, pairs] = secondSpotsNearTheFirst(*agent, failed);
    ASSERT_GT(pairs, 10);
    if (f > 0)
      EXPECT_EQ(near, 0);
    else
      EXPECT_EQ(near, pairs) << "without the rule the argmax's spot changed: the test is idle";
  }
  expectActRefuses("failed_spot_m", 1, "failed_spot_m must be in [0, 1) m");
}

// A cycle of successful steps (A, B, A): mode 2 sees a changed state each time and repeats its
// argmax; mode 3 knows A from before and takes the best object not chosen there yet, each object
// once, then samples.
TEST_F(HybridSacFiles, CycleModeTakesTheNextBestObjectInAStateMetBefore) {
  auto agent = makeLearned("hybrid_sac");
  agent->initialize(5, 4);
  const Observation a = observe5(5), b = observe5(6);
  ASSERT_NE(a.state, b.state);
  agent->setParam("eval_mode", 2);
  agent->reset(1);
  const Action argmax_a = agent->act(a);
  agent->act(b);
  EXPECT_EQ(agent->act(a).object, argmax_a.object) << "mode 2 changed its choice in a new state";
  agent->setParam("eval_mode", 3);
  agent->reset(1);
  const Action first = agent->act(a);
  EXPECT_EQ(first.object, argmax_a.object) << "mode 3 starts with the argmax";
  EXPECT_EQ(first.place, argmax_a.place);
  std::set<int> objects{first.object};
  for (int visit = 1; visit < 5; ++visit) {
    agent->act(b);
    objects.insert(agent->act(a).object);
  }
  EXPECT_EQ(objects.size(), 5u) << "mode 3 did not try every object once in the state met again";
  // Every object was chosen in a: now a sample, which must still be a valid action.
  const Action sampled = agent->act(a);
  EXPECT_GE(sampled.object, 0);
  EXPECT_LT(sampled.object, 5);
  for (double v : {sampled.base[0], sampled.base[1], sampled.place[0], sampled.place[1]}) {
    EXPECT_GE(v, -1.0);
    EXPECT_LE(v, 1.0);
  }
  agent->reset(1);  // a new episode forgets the states met
  EXPECT_EQ(agent->act(a).object, argmax_a.object) << "reset did not clear the states met";
  agent->setParam("eval_mode", 4);
  expectUserError([&] { agent->act(a); }, "eval_mode must be 0, 1, 2 or 3");
}

// reach_first: the argmax skips the objects the corridor rule finds blocked (their grasp would
// fail and change nothing) while another is left, and is the plain argmax otherwise.
TEST_F(HybridSacFiles, ReachFirstSkipsObjectsWhoseEveryCorridorIsBlocked) {
  Env env10(std::make_shared<const World>(scene_, 10));
  auto agent = makeLearned("hybrid_sac");
  agent->setParam("eval_mode", 1);
  agent->setParam("snap_spot", 0);  // a snapped spot depends on the object moved
  agent->initialize(10, 6);
  // reach_first 1 asks the corridor rule, 2 the gripper's swept footprint.
  const auto graspable = [&](int mode, const Observation& o, int k) {
    return mode == 1 ? graspableByCorridor(scene_, o.positions, k)
                     : graspableBySweep(o.approach_corridor, o.grasp_sweep, o.workspace_x_min_m,
                                        o.workspace_y_max_m, o.object_radius_m, o.positions, k);
  };
  int only_the_sweep_skips = 0;
  for (int mode : {1, 2}) {
    int skipped = 0;
    for (uint64_t seed = 1; seed <= 40; ++seed) {
      const Observation o = env10.reset(seed);
      agent->setParam("reach_first", 0);
      agent->reset(seed);
      const Action plain = agent->act(o);
      agent->setParam("reach_first", mode);
      agent->reset(seed);
      const Action reach = agent->act(o);
      // The scene's rule and the one on the observation's geometry are the same; the
      // observation's footprint is the scene's gripper's.
      for (int k = 0; k < 10; ++k)
        ASSERT_EQ(graspableByCorridor(scene_, o.positions, k),
                  graspableByCorridor(o.approach_corridor, o.workspace_x_min_m, o.workspace_y_max_m,
                                      o.object_radius_m, o.positions, k));
      ASSERT_EQ(o.grasp_sweep.wide_half_m, graspSweepOf(scene_.gripper).wide_half_m);
      // Generated boards have reachable objects.
      EXPECT_TRUE(graspable(mode, o, reach.object)) << mode << " " << seed;
      if (graspable(mode, o, plain.object)) {
        EXPECT_EQ(reach.object, plain.object) << mode << " " << seed;
      } else {
        ++skipped;
        only_the_sweep_skips += mode == 2 && graspable(1, o, plain.object);
      }
      EXPECT_EQ(reach.place, plain.place) << seed;  // the continuous part is the argmax's
    }
    EXPECT_GT(skipped, 3) << "the argmax never chose a blocked object: the test is idle";
  }
  EXPECT_GT(only_the_sweep_skips, 0) << "the footprint never differed from the corridor rule";
  // A row of objects 0.08 m apart blocks every one of them (each neighbour stands within the
  // open gripper's half-width plus a radius, 0.095 m): nothing to skip to, the plain argmax.
  Observation row = env10.reset(3);
  for (int k = 0; k < 10; ++k) row.positions[static_cast<size_t>(k)] = {1.0, -0.36 + 0.08 * k};
  agent->setParam("reach_first", 0);
  agent->reset(1);
  const int plain = agent->act(row).object;
  for (int mode : {1, 2}) {
    for (int k = 0; k < 10; ++k) ASSERT_FALSE(graspable(mode, row, k)) << mode << " " << k;
    agent->setParam("reach_first", mode);
    agent->reset(1);
    EXPECT_EQ(agent->act(row).object, plain) << mode;
  }
  agent->setParam("reach_first", 3);
  expectUserError([&] { agent->act(row); }, "reach_first must be 0, 1 or 2");
}

// min_move_m: a relocation that would set its object down where it stands is passed over for the
// next best object. The board is the agent's own choice with the chosen object put at the spot
// its action names (the positions only): the networks see the same state, the snap finds the same
// spot, and the move is 0 m long.
TEST_F(HybridSacFiles, MinMoveSkipsARelocationThatLeavesItsObjectInPlace) {
  auto agent = makeLearned("hybrid_sac");
  agent->setParam("eval_mode", 1);
  agent->setParam("reach_first", 0);
  agent->setParam("min_move_m", 0);
  agent->setParam("obstacle_order", 0);  // the way-in order reads the positions moved below
  agent->initialize(5, 4);
  int tried = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Observation o = observe5(seed);
    agent->reset(seed);
    const Action first = agent->act(o);
    if (first.object == 0) continue;
    o.positions[static_cast<size_t>(first.object)] = spotOf(o, first.place[0], first.place[1]);
    agent->setParam("min_move_m", 0);
    agent->reset(seed);
    const Action again = agent->act(o);
    ASSERT_EQ(again.object, first.object) << seed;
    ASSERT_EQ(again.place, first.place) << seed << ": the in-place board changed the spot";
    agent->setParam("min_move_m", 0.03);
    agent->reset(seed);
    const Action next = agent->act(o);
    EXPECT_NE(next.object, first.object) << seed;
    if (next.object != 0) {
      const ObjectXY to = spotOf(o, next.place[0], next.place[1]);
      const ObjectXY& from = o.positions[static_cast<size_t>(next.object)];
      EXPECT_GE(std::hypot(to.x_m - from.x_m, to.y_m - from.y_m), 0.03) << seed;
    }
    ++tried;
  }
  EXPECT_GT(tried, 5) << "the argmax took the target on most boards: the test is idle";
  agent->setParam("min_move_m", -0.01);
  expectUserError([&] { agent->act(observe5(1)); }, "min_move_m must be in [0, 1) m");
}

TEST_F(HybridSacFiles, DamagedMissingAndForeignFilesAreRefusedWithOneLine) {
  auto agent = makeLearned("hybrid_sac");
  agent->initialize(5, 1);
  const std::string model = dir_ + "/m.pt", ckpt = dir_ + "/c.pt";
  agent->save(model);
  agent->saveCheckpoint(ckpt, "{}");
  auto fresh = makeLearned("hybrid_sac");
  expectUserError([&] { fresh->load(dir_ + "/none.pt"); }, "no such file");
  expectUserError([&] { fresh->load(ckpt); }, "a checkpoint file where a model is expected");
  expectUserError([&] { fresh->loadCheckpoint(model); }, "a model file where a checkpoint");
  // Cut short, and with bytes flipped in the middle.
  const std::string bytes = readAll(model);
  {
    std::ofstream(dir_ + "/cut.pt", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    expectUserError([&] { fresh->load(dir_ + "/cut.pt"); }, "cut.pt");
    std::string flipped = bytes;
    for (size_t i = bytes.size() / 3; i < bytes.size() / 3 + 64; ++i) flipped[i] ^= 0x5a;
    std::ofstream(dir_ + "/flip.pt", std::ios::binary) << flipped;
    expectUserError([&] { fresh->load(dir_ + "/flip.pt"); }, "flip.pt");
    std::ofstream(dir_ + "/text.pt") << "not a model\n";
    expectUserError([&] { fresh->load(dir_ + "/text.pt"); }, "truncated or corrupt");
  }
  // Another agent's file (a header naming another agent).
  {
    torch::serialize::OutputArchive a;
    learning::writeHeader(a, {"model", "dore", 5});
    learning::saveArchiveAtomically(a, dir_ + "/dore.pt");
    expectUserError([&] { fresh->load(dir_ + "/dore.pt"); },
                    "of agent 'dore', not of 'hybrid_sac'");
  }
  // A failed load leaves no model behind to act with.
  EXPECT_EQ(fresh->numObjects(), 0);
}

// A curriculum over N: a model for N = 3 starts a run for N = 5 acting as it did on the target and
// the two nearest obstacles (the farther two are neither seen nor chosen). A model for a larger
// N, other layer sizes, another agent's file and a missing one are refused with one line.
// In either obstacle order: the embedded model sees the target and the first N_s - 1 obstacles of
// its view (the nearest to the robot, or to the target's way in) as the source saw a world of
// those objects alone.
TEST_F(HybridSacFiles, AModelOfASmallerNStartsARunActingAsItDid) {
  // Deterministic agents (argmax, no snap) in one obstacle order: N = 3 saved, N = 5 from it.
  const auto deterministic = [](double order) {
    auto agent = makeLearned("hybrid_sac");
    agent->setParam("snap_spot", 0);
    agent->setParam("eval_mode", 1);
    agent->setParam("obstacle_order", order);
    return agent;
  };
  const auto sourceAndStarted = [&](double order) {
    auto source = deterministic(order), started = deterministic(order);
    source->initialize(3, 7);
    source->save(dir_ + "/n03.pt");
    started->initialize(5, 1);
    started->startFrom(dir_ + "/n03.pt");
    return std::pair{std::move(source), std::move(started)};
  };
  for (double order : {0, 1}) {
    auto [source, started] = sourceAndStarted(order);
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      const Observation o5 = observe5(seed);
      std::vector<int> view = {0, 1, 2, 3, 4};
      if (order == 1) view = wayInOrder(o5);
      const Observation o3 = [&] {  // the target and the view's first two obstacles
        Observation o = permuted(o5, view);
        o.state.resize(6);
        o.ids.resize(3);
        o.positions.resize(3);
        return o;
      }();
      source->reset(seed);
      started->reset(seed);
      const Action a = source->act(o3), b = started->act(o5);
      EXPECT_EQ(view[static_cast<size_t>(a.object)], b.object) << order << " " << seed;
      for (size_t i = 0; i < 2; ++i) {
        EXPECT_NEAR(a.base[i], b.base[i], 1e-6) << order << " " << seed;
        EXPECT_NEAR(a.place[i], b.place[i], 1e-6) << order << " " << seed;
      }
    }
  }
  auto [source, started] = sourceAndStarted(1);
  // Without it the run's own seed decides: another first action somewhere.
  auto fresh = deterministic(1);
  fresh->initialize(5, 1);
  fresh->reset(1);
  started->reset(1);
  EXPECT_NE(fresh->act(observe5(1)).place, started->act(observe5(1)).place);

  auto small = makeLearned("hybrid_sac");
  small->initialize(3, 1);
  started->save(dir_ + "/n05.pt");
  expectUserError([&] { small->startFrom(dir_ + "/n05.pt"); },
                  "a model for N = 5 cannot start a run for N = 3");
  auto wide = makeLearned("hybrid_sac");
  wide->setParam("hidden_units", 32);
  wide->initialize(5, 1);
  expectUserError([&] { wide->startFrom(dir_ + "/n03.pt"); }, "learned with hidden_units = 128");
  expectUserError([&] { fresh->startFrom(dir_ + "/none.pt"); }, "no such file");
  {
    torch::serialize::OutputArchive a;
    learning::writeHeader(a, {"model", "dore", 3});
    learning::saveArchiveAtomically(a, dir_ + "/dore.pt");
  }
  expectUserError([&] { fresh->startFrom(dir_ + "/dore.pt"); },
                  "of agent 'dore', not of 'hybrid_sac'");
}

// From a checkpoint the critics come too: on a state whose farther obstacles are anywhere, the
// embedded critic gives the source's values for the objects the source saw (its a_c inputs
// after all 2N states), and for the others the farthest seen one's value less one relocation.
TEST_F(HybridSacFiles, ACheckpointOfASmallerNBringsItsCritics) {
  auto source = makeLearned("hybrid_sac");
  source->setParam("obstacle_order", 0);  // the numbering, so o3 below is the source's world
  source->initialize(3, 7);
  source->saveCheckpoint(dir_ + "/c03.pt", "{}");
  auto started = makeLearned("hybrid_sac");
  started->setParam("obstacle_order", 0);
  started->initialize(5, 1);
  started->startFrom(dir_ + "/c03.pt");
  started->saveCheckpoint(dir_ + "/c05.pt", "{}");
  const auto critic = [&](const std::string& path, int n, const std::string& key) {
    torch::serialize::InputArchive a;
    learning::openArchive(a, path, {"checkpoint", "hybrid_sac", n});
    learning::Mlp q(2 * n + 4, 128, 2, n);
    learning::loadModule(*q, a, key, path);
    return q;
  };
  torch::manual_seed(3);
  const torch::Tensor s5 = torch::rand({8, 10}), a_c = torch::rand({8, 4}) * 2 - 1;
  const torch::Tensor s3 = s5.narrow(1, 0, 6);
  for (const std::string key : {"q1", "q2", "q1_target", "q2_target"}) {
    torch::NoGradGuard no_grad;
    const torch::Tensor q3 =
        critic(dir_ + "/c03.pt", 3, key.substr(0, 2))->forward(torch::cat({s3, a_c}, 1));
    const torch::Tensor q5 = critic(dir_ + "/c05.pt", 5, key)->forward(torch::cat({s5, a_c}, 1));
    EXPECT_TRUE(torch::allclose(q5.narrow(1, 0, 3), q3, 1e-5, 1e-5)) << key;
    for (int k : {3, 4})
      EXPECT_TRUE(torch::allclose(q5.select(1, k), q3.select(1, 2) - 1.0, 1e-5, 1e-5)) << key;
  }
  // Its actor acts as the source's did, as from a model file.
  started->setParam("snap_spot", 0);
  source->setParam("snap_spot", 0);
  Observation o3 = observe5(4);
  const Observation o5 = o3;
  o3.state.resize(6);
  o3.ids.resize(3);
  o3.positions.resize(3);
  EXPECT_EQ(source->act(o3).place, started->act(o5).place);
}

// actor_delay: for its first updates only the critics learn (the actor's weights, so the model
// file, do not change); after them the actor does. Not a whole number of updates is refused.
TEST_F(HybridSacFiles, ActorDelayHoldsTheActorWhileTheCriticsLearn) {
  const auto modelAfter = [&](double delay, int updates) {
    auto agent = makeLearned("hybrid_sac");
    agent->setParam("learning_starts", 0);
    agent->setParam("batch_size", 8);
    agent->setParam("actor_delay", delay);
    agent->initialize(5, 3);
    const Observation o = observe5(2);
    for (int i = 0; i < 50; ++i) agent->remember(o, agent->explore(o), -1.0, o, false);
    for (int u = 0; u < updates; ++u) {
      const LearnStats stats = agent->learn();
      EXPECT_TRUE(stats.updated);
      if (u < delay) {
        EXPECT_EQ(stats.actor_loss, 0.0);
      }
    }
    agent->save(dir_ + "/delay.pt");
    return readAll(dir_ + "/delay.pt");
  };
  const std::string before = modelAfter(5, 0);
  EXPECT_EQ(modelAfter(5, 5), before);
  EXPECT_NE(modelAfter(5, 6), before);
  for (double bad : {-1.0, 2.5}) {
    auto agent = makeLearned("hybrid_sac");
    agent->setParam("actor_delay", bad);
    agent->initialize(5, 3);
    expectUserError([&] { agent->learn(); }, "actor_delay must be a whole number");
  }
}

// anchor_kl: a run started from a smaller N's checkpoint keeps its actor near the embedded one.
// The reference travels in the checkpoint (a resumed run updates exactly as the unbroken one),
// the term changes what is learned, and without --init-from or below 0 it is refused.
TEST_F(HybridSacFiles, AnAnchoredRunResumesExactlyAndNeedsAModelToAnchorTo) {
  auto source = makeLearned("hybrid_sac");
  source->initialize(3, 7);
  source->saveCheckpoint(dir_ + "/a03.pt", "{}");
  const Observation o = observe5(2);
  const auto started = [&](double anchor) {
    auto agent = makeLearned("hybrid_sac");
    agent->setParam("learning_starts", 0);
    agent->setParam("batch_size", 8);
    agent->setParam("anchor_kl", anchor);
    agent->initialize(5, 1);
    agent->startFrom(dir_ + "/a03.pt");
    for (int i = 0; i < 40; ++i) agent->remember(o, agent->explore(o), -1.0, o, false);
    for (int u = 0; u < 5; ++u) EXPECT_TRUE(agent->learn().updated);
    return agent;
  };
  auto unbroken = started(2.0);
  unbroken->saveCheckpoint(dir_ + "/anchored.pt", "{}");
  auto resumed = makeLearned("hybrid_sac");
  resumed->loadCheckpoint(dir_ + "/anchored.pt");
  for (int u = 0; u < 5; ++u) {
    const LearnStats a = unbroken->learn(), b = resumed->learn();
    EXPECT_DOUBLE_EQ(a.actor_loss, b.actor_loss) << u;
    EXPECT_DOUBLE_EQ(a.critic_loss, b.critic_loss) << u;
  }
  unbroken->save(dir_ + "/unbroken.pt");
  resumed->save(dir_ + "/resumed.pt");
  EXPECT_EQ(readAll(dir_ + "/unbroken.pt"), readAll(dir_ + "/resumed.pt"));
  // Off, the same run learns another actor.
  auto free_run = started(0.0);
  for (int u = 0; u < 5; ++u) free_run->learn();
  free_run->save(dir_ + "/free.pt");
  EXPECT_NE(readAll(dir_ + "/free.pt"), readAll(dir_ + "/unbroken.pt"));
  // Nothing to anchor to, or a negative weight.
  auto fresh = makeLearned("hybrid_sac");
  fresh->setParam("anchor_kl", 1.0);
  fresh->initialize(5, 1);
  expectUserError([&] { fresh->learn(); }, "anchor_kl > 0 needs a model to anchor to");
  fresh->setParam("anchor_kl", -1.0);
  expectUserError([&] { fresh->learn(); }, "anchor_kl must be a finite number, at least 0");
}

// The same through each agent's loadCheckpoint: a checkpoint file whose stored parameters lack
// one of the agent's (as one written before that parameter existed) is refused naming it, and
// no model is left to act with.
TEST_F(HybridSacFiles, ACheckpointWrittenBeforeAParameterExistedIsRefused) {
  for (const auto& [name, lacking] :
       {std::pair<std::string, std::string>{"hybrid_sac", "actor_delay"}, {"dore", "corridor_m"}}) {
    auto agent = makeLearned(name);
    agent->initialize(3, 1);
    nlohmann::json params = nlohmann::json::parse(learning::paramsToJson(*agent));
    ASSERT_TRUE(params.contains(lacking)) << name;
    params.erase(lacking);
    torch::serialize::OutputArchive a;
    learning::writeHeader(a, {"checkpoint", name, 3});
    learning::writeString(a, "params", params.dump());
    learning::writeString(a, "loop", "{}");
    const std::string path = dir_ + "/old_" + name + ".pt";
    learning::saveArchiveAtomically(a, path);
    auto fresh = makeLearned(name);
    expectUserError([&] { fresh->loadCheckpoint(path); },
                    "it has no parameter '" + lacking + "': written by an older version");
    EXPECT_EQ(fresh->numObjects(), 0) << name;
  }
  // A parameter whose absence has a known meaning is no reason to refuse: stored parameters
  // without anchor_kl, read as a checkpoint's are (kRefuse) with hybrid_sac's known absence, give
  // anchor_kl 0 (unanchored) whatever the current value.
  auto before = makeLearned("hybrid_sac");
  before->setParam("anchor_kl", 3.0);
  nlohmann::json params = nlohmann::json::parse(learning::paramsToJson(*before));
  params.erase("anchor_kl");
  learning::paramsFromJson(*before, params.dump(), "old.pt", {}, learning::MissingParams::kRefuse,
                           {{"anchor_kl", 0}});
  EXPECT_EQ(before->param("anchor_kl"), 0.0);
}

// ---- the training loop ----

class Training : public ::testing::Test {
 protected:
  TrainOptions small(const std::string& out, int64_t steps) {
    TrainOptions t;
    t.agent = "hybrid_sac";
    t.num_objects = 3;
    t.steps = steps;
    t.seed = 17;
    t.out = out;
    t.progress = false;
    t.plots = false;
    t.params = {{"hidden_units", 16}, {"batch_size", 8}, {"learning_starts", 40}};
    return t;
  }
  // A run with `changed` stopped halfway and resumed continues as the unbroken run did, and the
  // setting is not idle (a run with the defaults differs).
  void expectResumesExactlyAndChangesTraining(const std::map<std::string, double>& changed) {
    const auto with = [&](const std::string& out, int64_t steps) {
      TrainOptions t = small(out, steps);
      for (const auto& [name, value] : changed) t.params[name] = value;
      return t;
    };
    runTraining(with(dir_ + "/full", 160));
    runTraining(with(dir_ + "/half", 80));
    TrainOptions more = with(dir_ + "/half", 160);
    more.resume = true;
    runTraining(more);
    EXPECT_EQ(readAll(dir_ + "/half/train_log.csv"), readAll(dir_ + "/full/train_log.csv"));
    EXPECT_TRUE(readAll(dir_ + "/half/model.pt") == readAll(dir_ + "/full/model.pt"))
        << "the resumed run's model differs from the uninterrupted run's";
    runTraining(small(dir_ + "/default", 160));
    EXPECT_NE(readAll(dir_ + "/default/train_log.csv"), readAll(dir_ + "/full/train_log.csv"))
        << "the setting changed nothing in training";
  }
  std::string dir_ = testing_support::tempDir("training");
};

// A file written before a parameter existed: a model keeps the current value of the one it lacks
// (a setting for how to act or snap), a checkpoint is refused with one line naming it, since
// resuming under a rule the run did not start with is not the same run.
TEST(Hyperparameters, AFileWithoutOneOfTheParametersIsAModelOrNothing) {
  auto agent = makeLearned("hybrid_sac");
  agent->setParam("snap_approach_m", 0.05);
  nlohmann::json stored = nlohmann::json::parse(learning::paramsToJson(*agent));
  stored["snap_gap_m"] = 0.02;
  stored.erase("snap_approach_m");
  learning::paramsFromJson(*agent, stored.dump(), "old_model.pt");
  EXPECT_EQ(agent->param("snap_gap_m"), 0.02);
  EXPECT_EQ(agent->param("snap_approach_m"), 0.05);
  expectUserError(
      [&] {
        learning::paramsFromJson(*agent, stored.dump(), "old_checkpoint.pt", {},
                                 learning::MissingParams::kRefuse);
      },
      "old_checkpoint.pt: not a usable file of this agent (it has no parameter "
      "'snap_approach_m'");
  // A setting the networks were learned under takes the meaning it had before it existed.
  agent->setParam("obstacle_order", 1);
  stored.erase("obstacle_order");
  learning::paramsFromJson(*agent, stored.dump(), "old_model.pt", {},
                           learning::MissingParams::kKeepCurrent, {{"obstacle_order", 0}});
  EXPECT_EQ(agent->param("obstacle_order"), 0);
  stored["obstacle_order"] = 1;
  learning::paramsFromJson(*agent, stored.dump(), "new_model.pt", {},
                           learning::MissingParams::kKeepCurrent, {{"obstacle_order", 0}});
  EXPECT_EQ(agent->param("obstacle_order"), 1);
  stored["no_such_parameter"] = 1;
  expectUserError([&] { learning::paramsFromJson(*agent, stored.dump(), "odd.pt"); },
                  "unknown parameter 'no_such_parameter'");
}

TEST_F(Training, TwoRunsWithTheSameSeedGiveIdenticalLogsAndAResumedRunContinuesExactly) {
  const TrainSummary a = runTraining(small(dir_ + "/a", 160));
  runTraining(small(dir_ + "/b", 160));
  EXPECT_GE(a.steps, 160);
  EXPECT_GT(a.episodes, 10);
  const std::string log_a = readAll(dir_ + "/a/train_log.csv");
  EXPECT_EQ(log_a, readAll(dir_ + "/b/train_log.csv"));
  // Losses were logged after learning started, and they are not constant.
  std::istringstream rows(log_a);
  std::string line;
  std::set<std::string> losses;
  std::getline(rows, line);
  while (std::getline(rows, line)) {
    std::vector<std::string> cols;
    std::stringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) cols.push_back(f);
    ASSERT_EQ(cols.size(), 10u) << line;
    if (cols[7] != "0") losses.insert(cols[7] + "," + cols[8]);  // critic_loss, actor_loss
  }
  EXPECT_GT(losses.size(), 5u) << "no learning logged";

  // Stop at 80, then resume to 160: the same log as the uninterrupted run.
  runTraining(small(dir_ + "/c", 80));
  TrainOptions more = small(dir_ + "/c", 160);
  more.resume = true;
  runTraining(more);
  EXPECT_EQ(readAll(dir_ + "/c/train_log.csv"), log_a);
  EXPECT_EQ(readAll(dir_ + "/c/model.pt"), readAll(dir_ + "/a/model.pt"))
      << "the resumed run's model differs from the uninterrupted run's";
  EXPECT_EQ(readAll(dir_ + "/a/model.pt"), readAll(dir_ + "/b/model.pt"));
  // The final models act the same.
  auto ma = makeLearned("hybrid_sac"), mc = makeLearned("hybrid_sac");
  ma->load(dir_ + "/a/model.pt");
  mc->load(dir_ + "/c/model.pt");
  Env env(std::make_shared<const World>(testing_support::defaultScene(), 3));
  const Observation o = env.reset(5);
  ma->reset(1);
  mc->reset(1);
  EXPECT_EQ(ma->act(o).place, mc->act(o).place);
}

// The same with spot snapping switched from its default: a resumed run still continues bit for
// bit, and the setting is not idle (the two runs differ).
TEST_F(Training, TheOtherSnapSettingAlsoResumesExactly) {
  auto defaults = makeLearned("hybrid_sac");
  expectResumesExactlyAndChangesTraining({{"snap_spot", 1 - defaults->param("snap_spot")}});
}

// Episodes explored by act's rules: act's memory of the episode is cleared at each episode's
// start and its random stream drawn from the episode's seed, so a resumed run still continues bit
// for bit.
TEST_F(Training, ExploringByActsRulesAlsoResumesExactly) {
  expectResumesExactlyAndChangesTraining({{"explore_act_rules", 0.5}});
}

TEST_F(Training, BadInputIsRefusedAndNothingIsOverwritten) {
  runTraining(small(dir_ + "/run", 60));
  const std::string log = readAll(dir_ + "/run/train_log.csv");
  const std::string ckpt = readAll(dir_ + "/run/checkpoint.pt");
  expectUserError([&] { runTraining(small(dir_ + "/run", 60)); }, "already holds a training run");
  TrainOptions other_n = small(dir_ + "/run", 120);
  other_n.resume = true;
  other_n.num_objects = 4;
  expectUserError([&] { runTraining(other_n); }, "a checkpoint for N = 3, not for --objects 4");
  TrainOptions other_seed = small(dir_ + "/run", 120);
  other_seed.resume = true;
  other_seed.seed = 18;
  expectUserError([&] { runTraining(other_seed); }, "trained with --seed 17");
  TrainOptions other_param = small(dir_ + "/run", 120);
  other_param.resume = true;
  other_param.params["batch_size"] = 16;
  expectUserError([&] { runTraining(other_param); }, "trained with batch_size = 8");
  TrainOptions unknown = small(dir_ + "/x", 60);
  unknown.params["no_such"] = 1;
  expectUserError([&] { runTraining(unknown); }, "has no parameter 'no_such'");
  for (const auto& [name, value, message] :
       {std::tuple{"explore_act_rules", 1.5, "explore_act_rules must be in [0, 1]"},
        {"anchor_kl", -1.0, "anchor_kl must be a finite number, at least 0"}}) {
    TrainOptions out_of_range = small(dir_ + "/x", 60);
    out_of_range.params[name] = value;
    expectUserError([&] { runTraining(out_of_range); }, message);
  }
  TrainOptions not_learned = small(dir_ + "/y", 60);
  not_learned.agent = "vfh_plus";
  not_learned.params.clear();
  expectUserError([&] { runTraining(not_learned); }, "not a learned agent (learned agents: ");
  TrainOptions no_ckpt = small(dir_ + "/empty", 60);
  no_ckpt.resume = true;
  expectUserError([&] { runTraining(no_ckpt); }, "no checkpoint to resume from");
  // A truncated checkpoint: refused on resume, the log untouched.
  {
    std::ofstream(dir_ + "/run/checkpoint.pt", std::ios::binary) << ckpt.substr(0, 1000);
    TrainOptions r = small(dir_ + "/run", 120);
    r.resume = true;
    expectUserError([&] { runTraining(r); }, "checkpoint.pt");
  }
  EXPECT_EQ(readAll(dir_ + "/run/train_log.csv"), log);
  EXPECT_EQ(::access((dir_ + "/x").c_str(), F_OK), -1) << "a refused run made its folder";
}

TEST(TrainingSeeds, TrainingInstancesAreNotTheBenchSets) {
  // The first training draws, for the shipped models' seed and for the kept sets' own seed, hold
  // none of the kept N = 5 instances nor of the held-out ones that results/README.md measures
  // generalisation on (compared by their objects' positions), and those two sets share none.
  const SceneConfig scene = testing_support::defaultScene();
  std::set<std::vector<double>> kept_positions;
  for (const char* file :
       {"/bench/instances/n05.json", "/results/generalisation/instances/n05.json"})
    for (const Instance& inst :
         readInstanceSetFile(scene, std::string(ORTAMP_SOURCE_DIR) + file).instances) {
      std::vector<double> xy;
      for (const ObjectXY& o : inst.objects) xy.insert(xy.end(), {o.x_m, o.y_m});
      kept_positions.insert(xy);
    }
  ASSERT_EQ(kept_positions.size(), 50u + 150u);
  std::set<uint64_t> seeds;
  for (uint64_t seed : {1ULL, 2023ULL})
    for (int64_t episode = 0; episode < 300; ++episode) {
      seeds.insert(trainingInstanceSeed(seed, 5, episode));
      const Instance inst = generateInstance(scene, 5, trainingInstanceSeed(seed, 5, episode));
      std::vector<double> xy;
      for (const ObjectXY& o : inst.objects) xy.insert(xy.end(), {o.x_m, o.y_m});
      ASSERT_EQ(kept_positions.count(xy), 0u)
          << "training draw " << episode << " of seed " << seed << " is a bench instance";
    }
  EXPECT_EQ(seeds.size(), 600u) << "training draws repeat an instance seed";
}

}  // namespace
}  // namespace ortamp

namespace ortamp {
namespace {

// ---- hybrid SAC's losses, against hand-computed values and their gradients ----

// One transition, N = 2: pi_d = (0.25, 0.75), min Q = (1, 2), log pi_c = -1.
struct HandCase {
  torch::Tensor log_pi_d = torch::log(torch::tensor({{0.25, 0.75}}, torch::kFloat64));
  torch::Tensor q = torch::tensor({{1.0, 2.0}}, torch::kFloat64);
  torch::Tensor log_pi_c = torch::tensor({-1.0}, torch::kFloat64);
  double alpha_d = 0.5, alpha_c = 0.1;
};

TEST(HybridSacLosses, TheSoftTargetIsEquationOneInsideTheBellmanBackup) {
  HandCase h;
  // V(s') = 0.25 (1 - 0.5 log 0.25) + 0.75 (2 - 0.5 log 0.75) - 0.1 (-1)
  const double v = 0.25 * (1 - 0.5 * std::log(0.25)) + 0.75 * (2 - 0.5 * std::log(0.75)) + 0.1;
  const auto y = hybrid_sac::softTarget(torch::tensor({1.0}, torch::kFloat64),
                                        torch::tensor({0.0}, torch::kFloat64), 0.9, h.log_pi_d, h.q,
                                        h.log_pi_c, h.alpha_d, h.alpha_c);
  EXPECT_NEAR(y.item<double>(), 1.0 + 0.9 * v, 1e-12);
  EXPECT_NEAR(v, 2.131168, 1e-6);
  // A terminal transition has no future.
  const auto y_done = hybrid_sac::softTarget(torch::tensor({1.0}, torch::kFloat64),
                                             torch::tensor({1.0}, torch::kFloat64), 0.9, h.log_pi_d,
                                             h.q, h.log_pi_c, h.alpha_d, h.alpha_c);
  EXPECT_DOUBLE_EQ(y_done.item<double>(), 1.0);
}

TEST(HybridSacLosses, TheActorCountsQOnceAndTheContinuousLogProbOnceUnweighted) {
  HandCase h;
  torch::Tensor q = h.q.clone().requires_grad_(true);
  torch::Tensor log_pi_c = h.log_pi_c.clone().requires_grad_(true);
  torch::Tensor log_pi_d = h.log_pi_d.clone().requires_grad_(true);
  const auto loss = hybrid_sac::actorLoss(log_pi_d, q, log_pi_c, h.alpha_d, h.alpha_c);
  // 0.25 (0.5 log 0.25 - 1) + 0.75 (0.5 log 0.75 - 2) + 0.1 (-1)
  const double expect = 0.25 * (0.5 * std::log(0.25) - 1) + 0.75 * (0.5 * std::log(0.75) - 2) - 0.1;
  EXPECT_NEAR(loss.item<double>(), expect, 1e-12);
  loss.backward();
  // dL/dQ_k = -pi_d(k): Q enters once (counting it in a continuous term too would double it).
  EXPECT_NEAR(q.grad()[0][0].item<double>(), -0.25, 1e-12);
  EXPECT_NEAR(q.grad()[0][1].item<double>(), -0.75, 1e-12);
  // dL/d log pi_c = alpha_c: not weighted by pi_d (that would give alpha_c * sum pi_d^2).
  EXPECT_NEAR(log_pi_c.grad()[0].item<double>(), h.alpha_c, 1e-12);
  // dL/d logit-direction: the discrete part is the exact expectation; its gradient w.r.t.
  // log pi_d(k) is pi_d(k) (alpha_d log pi_d(k) + alpha_d - Q_k).
  for (int k = 0; k < 2; ++k) {
    const double p = k == 0 ? 0.25 : 0.75, qk = k == 0 ? 1.0 : 2.0;
    EXPECT_NEAR(log_pi_d.grad()[0][k].item<double>(),
                p * (h.alpha_d * std::log(p) + h.alpha_d - qk), 1e-12);
  }
}

// anchor_kl's term: KL(pi || pi_0), the discrete part exact, the continuous one between the
// Gaussians before the tanh.
TEST(HybridSacLosses, TheAnchorIsTheKlToTheReferencePolicy) {
  const auto f64 = torch::TensorOptions().dtype(torch::kFloat64);
  // pi_d = (0.25, 0.75) against (0.5, 0.5): 0.25 log 0.5 + 0.75 log 1.5.
  torch::Tensor log_pi_d = torch::tensor({{std::log(0.25), std::log(0.75)}}, f64);
  const torch::Tensor log_pi0_d = torch::tensor({{std::log(0.5), std::log(0.5)}}, f64);
  // One dimension differs: mu = 1, sigma = 1 against mu_0 = 0, sigma_0 = 2:
  // log 2 + (1 + 1) / 8 - 1/2.
  torch::Tensor mean = torch::tensor({{1.0, 0.3, -0.2, 0.0}}, f64).requires_grad_(true);
  torch::Tensor log_std = torch::tensor({{0.0, -1.0, -2.0, 0.5}}, f64).requires_grad_(true);
  const torch::Tensor mean0 = torch::tensor({{0.0, 0.3, -0.2, 0.0}}, f64);
  const torch::Tensor log_std0 = torch::tensor({{std::log(2.0), -1.0, -2.0, 0.5}}, f64);
  log_pi_d.requires_grad_(true);
  const torch::Tensor kl =
      hybrid_sac::anchorKl(log_pi_d, log_pi0_d, mean, log_std, mean0, log_std0);
  ASSERT_EQ(kl.sizes(), torch::IntArrayRef({1}));
  const double discrete = 0.25 * std::log(0.5) + 0.75 * std::log(1.5);
  const double continuous = std::log(2.0) + 2.0 / 8.0 - 0.5;
  EXPECT_NEAR(kl.item<double>(), discrete + continuous, 1e-12);
  EXPECT_NEAR(discrete + continuous, 0.573959, 1e-6);
  kl.sum().backward();
  // Descent moves the mean toward mu_0 (dKL/dmu = (mu - mu_0) / sigma_0^2 = 1/4) and the std
  // toward sigma_0 (dKL/dlog sigma = sigma^2 / sigma_0^2 - 1 = -3/4); equal dimensions pull not.
  EXPECT_NEAR(mean.grad()[0][0].item<double>(), 0.25, 1e-12);
  EXPECT_NEAR(log_std.grad()[0][0].item<double>(), -0.75, 1e-12);
  for (int i = 1; i < 4; ++i) {
    EXPECT_NEAR(mean.grad()[0][i].item<double>(), 0.0, 1e-12) << i;
    EXPECT_NEAR(log_std.grad()[0][i].item<double>(), 0.0, 1e-12) << i;
  }
  // The same policy: no divergence.
  EXPECT_NEAR(
      hybrid_sac::anchorKl(log_pi0_d, log_pi0_d, mean0, log_std0, mean0, log_std0).item<double>(),
      0.0, 1e-12);
}

TEST(HybridSacLosses, TemperatureLossIsScalarAndRaisesAlphaBelowItsTarget) {
  // B = 3 entropies against a scalar target: one value, not B x dim terms.
  torch::Tensor log_alpha = torch::zeros({1}, torch::kFloat64).requires_grad_(true);
  const auto entropy = torch::tensor({0.5, 1.0, 1.5}, torch::kFloat64);
  const auto loss = hybrid_sac::temperatureLoss(log_alpha, entropy, 2.0);
  EXPECT_EQ(loss.dim(), 0);
  loss.backward();
  // d/d log_alpha = mean(H - target) = -1: gradient descent raises alpha.
  EXPECT_NEAR(log_alpha.grad().item<double>(), -1.0, 1e-12);
  EXPECT_NEAR(hybrid_sac::discreteTargetEntropy(0.5, 5), 0.5 * std::log(5.0), 1e-12);
}

TEST(HybridSacLosses, ResumedTemperaturesAreTheCheckpointsNotTheInitialOnes) {
  // With both temperatures tuned, a checkpoint taken after updates restores their values.
  const std::string dir = testing_support::tempDir("hsac_alpha");
  auto agent = makeLearned("hybrid_sac");
  agent->setParam("autotune_alpha_d", 1);
  agent->setParam("learning_starts", 0);
  agent->setParam("batch_size", 8);
  agent->setParam("hidden_units", 16);
  agent->initialize(3, 1);
  Env env(std::make_shared<const World>(testing_support::defaultScene(), 3));
  const Observation o = env.reset(2);
  for (int i = 0; i < 40; ++i) agent->remember(o, agent->explore(o), -1.0, o, false);
  for (int i = 0; i < 30; ++i) agent->learn();
  const LearnStats before = agent->current();
  EXPECT_NE(before.alpha_d, 0.05) << "alpha_d was not tuned";
  agent->saveCheckpoint(dir + "/c.pt", "{}");
  auto resumed = makeLearned("hybrid_sac");
  resumed->loadCheckpoint(dir + "/c.pt");
  EXPECT_DOUBLE_EQ(resumed->current().alpha_d, before.alpha_d);
  EXPECT_DOUBLE_EQ(resumed->current().alpha_c, before.alpha_c);
  // And the next update is the same in both.
  EXPECT_DOUBLE_EQ(resumed->learn().critic_loss, agent->learn().critic_loss);
}

}  // namespace
}  // namespace ortamp
