// The object-centric hybrid SAC (agents/object_sac/): its networks' equivariance, the continuous
// head conditioned on the chosen object, Eq. (1)'s losses against hand values, one model acting
// at every N, a mixed-N training run that resumes bit for bit, and bad settings refused up front.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "agents/learning/learning_agent.h"
#include "agents/learning/trainer.h"
#include "agents/object_sac/losses.h"
#include "agents/object_sac/networks.h"
#include "agents/object_sac/object_features.h"
#include "sim/model/instance.h"
#include "sim/task/env.h"
#include "tests/learned_agent_support.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::expectUserError;
using testing_support::makeLearned;
using testing_support::readAll;
using torch::Tensor;

constexpr const char* kAgent = "hybrid_sac_oc";

object_sac::NetworkShape smallShape() {
  object_sac::NetworkShape s;
  s.width = 16;
  s.blocks = 2;
  s.heads = 4;
  s.head_hidden = 32;
  return s;
}

// Rows of n objects padded to m, random features, and its absent mask.
std::pair<Tensor, Tensor> randomBoard(int n, int m, uint64_t seed) {
  torch::manual_seed(seed);
  Tensor rows = torch::zeros({1, m, object_sac::kFeatures});
  rows.narrow(1, 0, n).copy_(torch::rand({1, n, object_sac::kFeatures}) * 2 - 1);
  Tensor absent = torch::arange(m).unsqueeze(0) >= n;
  return {rows, absent};
}

// Permuting the obstacles (every row but the target's) permutes the logits and the Gaussians the
// same way; the padding changes nothing.
TEST(ObjectSacNetworks, PermutingTheObjectsPermutesTheOutputs) {
  torch::manual_seed(1);
  object_sac::Actor actor(smallShape(), -5, 1);
  object_sac::Critic critic(smallShape());
  const int n = 7, m = 10;
  auto [rows, absent] = randomBoard(n, m, 2);
  const std::vector<int64_t> perm = {0, 4, 2, 6, 1, 3, 5, 7, 8, 9};  // target and padding kept
  const Tensor index = torch::tensor(perm);
  const Tensor rows_p = rows.index_select(1, index);
  const Tensor absent_p = absent.index_select(1, index);
  torch::NoGradGuard no_grad;
  const object_sac::ActorOut a = actor->forward(rows, absent);
  const object_sac::ActorOut b = actor->forward(rows_p, absent_p);
  EXPECT_TRUE(torch::allclose(b.logits, a.logits.index_select(1, index), 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(b.mean, a.mean.index_select(1, index), 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(b.log_std, a.log_std.index_select(1, index), 1e-5, 1e-5));
  const Tensor action = torch::rand({1, m, object_sac::kContinuous});
  const Tensor q = critic->forward(rows, absent, action);
  const Tensor q_p = critic->forward(rows_p, absent_p, action.index_select(1, index));
  EXPECT_TRUE(torch::allclose(q_p, q.index_select(1, index), 1e-5, 1e-5));
  // Q of one chosen object per state is forward's value at that row.
  const Tensor pick = torch::tensor({{3}}, torch::kInt64);
  const Tensor one = critic->chosen(rows, absent, pick, action.select(1, 3));
  EXPECT_NEAR(one.item<float>(), q[0][3].item<float>(), 1e-5);
  // The padding: the same board with no padded rows gives the same outputs for its objects.
  const object_sac::ActorOut c =
      actor->forward(rows.narrow(1, 0, n), torch::zeros({1, n}, torch::kBool));
  EXPECT_TRUE(torch::allclose(c.logits, a.logits.narrow(1, 0, n), 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(c.mean, a.mean.narrow(1, 0, n), 1e-5, 1e-5));
  // Absent objects have probability 0.
  const Tensor p = torch::softmax(a.logits, -1);
  EXPECT_EQ(p.narrow(1, n, m - n).sum().item<float>(), 0.0f);
}

// pi_c(a_c | s, a_d): each object has its own Gaussian, and it depends on the object's row.
TEST(ObjectSacNetworks, TheContinuousHeadIsConditionedOnTheChosenObject) {
  torch::manual_seed(3);
  object_sac::Actor actor(smallShape(), -5, 1);
  auto [rows, absent] = randomBoard(5, 5, 4);
  torch::NoGradGuard no_grad;
  const object_sac::ActorOut a = actor->forward(rows, absent);
  ASSERT_EQ(a.mean.sizes(), (std::vector<int64_t>{1, 5, object_sac::kContinuous}));
  for (int k = 1; k < 5; ++k)
    EXPECT_GT((a.mean[0][k] - a.mean[0][0]).abs().max().item<float>(), 1e-4)
        << "object " << k << " gets the target's spot";
  // Moving object 3 alone changes object 3's Gaussian more than any other's.
  Tensor moved = rows.clone();
  moved[0][3][0] += 0.5;
  moved[0][3][2] += 0.5;
  const object_sac::ActorOut b = actor->forward(moved, absent);
  const Tensor change = (b.mean - a.mean).abs().sum(-1)[0];
  EXPECT_EQ(change.argmax().item<int64_t>(), 3);
  // The log-std stays within its bounds.
  EXPECT_GE(a.log_std.min().item<float>(), -5.0f);
  EXPECT_LE(a.log_std.max().item<float>(), 1.0f);
}

// Eq. (1) with two objects: pi_d = (0.25, 0.75), Q = (1, 2), log pi_c = (-1, 0.5).
TEST(ObjectSacLosses, SoftValueTargetAndActorLossMatchHandValues) {
  const Tensor log_pi_d = torch::log(torch::tensor({{0.25f, 0.75f}}));
  const Tensor q = torch::tensor({{1.0f, 2.0f}});
  const Tensor log_pi_c = torch::tensor({{-1.0f, 0.5f}});
  const double ad = 0.1, ac = 0.2;
  // sum_k p_k (Q_k - ad log p_k - ac log pi_c,k)
  const double v =
      0.25 * (1 - ad * std::log(0.25) - ac * -1.0) + 0.75 * (2 - ad * std::log(0.75) - ac * 0.5);
  const Tensor value = object_sac::softValue(log_pi_d, q, log_pi_c, ad, ac);
  EXPECT_NEAR(value.item<double>(), v, 1e-6);
  EXPECT_NEAR(object_sac::actorLoss(log_pi_d, q, log_pi_c, ad, ac).item<double>(), -v, 1e-6);
  const Tensor y = object_sac::softTarget(
      torch::tensor({-1.0f, 10.0f}), torch::tensor({0.0f, 1.0f}), 0.9, torch::tensor({2.0f, 5.0f}));
  EXPECT_NEAR(y[0].item<double>(), -1 + 0.9 * 2, 1e-6);
  EXPECT_NEAR(y[1].item<double>(), 10, 1e-6) << "no future after the target is grasped";
  // An absent object (log pi_d ~ -1e9) adds nothing, whatever its Q.
  const Tensor with_absent = object_sac::softValue(
      torch::log_softmax(torch::tensor({{std::log(0.25f), std::log(0.75f), -1e9f}}), -1),
      torch::tensor({{1.0f, 2.0f, 1e6f}}), torch::tensor({{-1.0f, 0.5f, 3.0f}}), ad, ac);
  EXPECT_NEAR(with_absent.item<double>(), v, 1e-5);
  // The entropies: -sum p log p, and sum p (-log pi_c).
  EXPECT_NEAR(object_sac::discreteEntropy(log_pi_d).item<double>(),
              -(0.25 * std::log(0.25) + 0.75 * std::log(0.75)), 1e-6);
  EXPECT_NEAR(object_sac::continuousEntropy(log_pi_d, log_pi_c).item<double>(),
              -(0.25 * -1.0 + 0.75 * 0.5), 1e-6);
}

// The actor loss's gradient moves pi_d toward the object of higher Q; a temperature rises when
// the entropy is below its target.
TEST(ObjectSacLosses, GradientsPointTheRightWay) {
  Tensor logits = torch::zeros({1, 2}, torch::requires_grad());
  const Tensor loss =
      object_sac::actorLoss(torch::log_softmax(logits, -1), torch::tensor({{0.0f, 1.0f}}),
                            torch::zeros({1, 2}), 0.01, 0.01);
  loss.backward();
  EXPECT_GT(logits.grad()[0][0].item<float>(), 0) << "descent must lower object 0's logit";
  EXPECT_LT(logits.grad()[0][1].item<float>(), 0) << "and raise object 1's";
  Tensor log_alpha = torch::zeros({1}, torch::requires_grad());
  object_sac::temperatureLoss(log_alpha, torch::tensor({0.5f}), torch::tensor({1.0f})).backward();
  EXPECT_LT(log_alpha.grad().item<float>(), 0) << "entropy below target: descent raises alpha";
}

// One model reads every N up to max_objects: the same file acts at N = 2, 5, 15 and 20, and a
// board larger than its rows is refused with one line.
TEST(ObjectSacAgent, OneModelActsAtEveryN) {
  auto agent = makeLearned(kAgent);
  agent->setParam("width", 16);
  agent->setParam("head_hidden", 32);
  agent->initialize(20, 5);
  EXPECT_TRUE(agent->anyNumberOfObjects());
  EXPECT_EQ(agent->numObjects(), 20);
  const std::string path = testing_support::tempDir("object_sac") + "/model.pt";
  agent->save(path);
  auto loaded = makeLearned(kAgent);
  loaded->load(path);
  const SceneConfig scene = testing_support::defaultScene();
  for (int n : {2, 5, 15, 20}) {
    Env env(std::make_shared<const World>(scene, n));
    const Observation obs = env.reset(generateInstance(scene, n, 40 + static_cast<uint64_t>(n)), 1);
    loaded->reset(1);
    agent->reset(1);
    const Action a = loaded->act(obs);
    EXPECT_GE(a.object, 0);
    EXPECT_LT(a.object, n);
    for (double v : {a.base[0], a.base[1], a.place[0], a.place[1]}) {
      EXPECT_GE(v, -1);
      EXPECT_LE(v, 1);
    }
    const Action b = agent->act(obs);
    EXPECT_EQ(a.object, b.object) << "the saved model acts as the one that saved it, N = " << n;
    EXPECT_EQ(a.place, b.place);
    env.step(a);  // the environment takes it
  }
  // 21 objects do not fit this shelf; a state of 21 does not fit the model either.
  Env env20(std::make_shared<const World>(scene, 20));
  Observation big = env20.reset(generateInstance(scene, 20, 3), 1);
  big.state.insert(big.state.end(), {0.5f, 0.5f});
  expectUserError([&] { loaded->act(big); }, "a board of 21 objects, but the model reads 1 to 20");
}

// The greedy act is the argmax object with tanh of its own mean (the conditioned head).
TEST(ObjectSacAgent, GreedyActTakesTheChosenObjectsOwnMean) {
  auto agent = makeLearned(kAgent);
  agent->setParam("width", 16);
  agent->setParam("head_hidden", 32);
  agent->setParam("blocks", 2);
  agent->setParam("heads", 4);
  agent->setParam("snap_spot", 0);  // the actor's own spot, unsnapped
  agent->initialize(5, 9);
  const SceneConfig scene = testing_support::defaultScene();
  Env env(std::make_shared<const World>(scene, 5));
  const Observation obs = env.reset(generateInstance(scene, 5, 11), 1);
  agent->reset(1);
  const Action a = agent->act(obs);
  // The same actor, read back from the model file, on the same rows.
  const std::string path = testing_support::tempDir("object_sac_greedy") + "/model.pt";
  agent->save(path);
  torch::serialize::InputArchive archive;
  learning::openArchive(archive, path, {"model", kAgent, 0});
  object_sac::Actor actor(smallShape(), -5, 1);
  learning::loadModule(*actor, archive, "actor", path);
  const std::vector<float> f = object_sac::objectFeatures(obs, 20);
  const Tensor rows = torch::from_blob(const_cast<float*>(f.data()) + 1, {1, 5, 6}).clone();
  torch::NoGradGuard no_grad;
  const object_sac::ActorOut out = actor->forward(rows, torch::zeros({1, 5}, torch::kBool));
  EXPECT_EQ(a.object, out.logits.argmax(-1).item<int64_t>());
  const Tensor mean = torch::tanh(out.mean[0][a.object]);
  EXPECT_NEAR(a.base[0], mean[0].item<double>(), 1e-6);
  EXPECT_NEAR(a.base[1], mean[1].item<double>(), 1e-6);
  EXPECT_NEAR(a.place[0], mean[2].item<double>(), 1e-6);
  EXPECT_NEAR(a.place[1], mean[3].item<double>(), 1e-6);
}

class ObjectSacTraining : public ::testing::Test {
 protected:
  TrainOptions small(const std::string& out, int64_t steps) {
    TrainOptions t;
    t.agent = kAgent;
    t.num_objects = 5;
    t.objects = {2, 5};
    t.steps = steps;
    t.seed = 21;
    t.out = out;
    t.progress = false;
    t.plots = false;
    t.params = {{"width", 8},        {"heads", 2},      {"blocks", 1},
                {"head_hidden", 16}, {"batch_size", 8}, {"learning_starts", 30}};
    return t;
  }
  std::string dir_ = testing_support::tempDir("object_sac_training");
};

// A run over N = 2 and 5 stopped halfway and resumed gives the log and model of the unbroken run;
// its log names each episode's N, and both N occur.
TEST_F(ObjectSacTraining, AMixedRunResumesBitForBit) {
  runTraining(small(dir_ + "/full", 120));
  runTraining(small(dir_ + "/half", 60));
  TrainOptions more = small(dir_ + "/half", 120);
  more.resume = true;
  runTraining(more);
  const std::string log = readAll(dir_ + "/full/train_log.csv");
  EXPECT_EQ(readAll(dir_ + "/half/train_log.csv"), log);
  EXPECT_TRUE(readAll(dir_ + "/half/model.pt") == readAll(dir_ + "/full/model.pt"))
      << "the resumed run's model differs from the unbroken run's";
  EXPECT_NE(log.substr(0, log.find('\n')).find(",instance_seed,objects"), std::string::npos)
      << "the log of a mixed run names each episode's N";
  EXPECT_NE(log.find(",2\n"), std::string::npos) << "no episode at N = 2";
  EXPECT_NE(log.find(",5\n"), std::string::npos) << "no episode at N = 5";
  // Resuming with another mix is refused.
  TrainOptions other = small(dir_ + "/half", 200);
  other.resume = true;
  other.objects = {2, 6};
  other.num_objects = 6;
  expectUserError([&] { runTraining(other); }, "a run over --objects 2,5, not 2,6");
}

// A fixed-N agent does not take a mix.
TEST_F(ObjectSacTraining, AFixedNAgentRefusesAMixOfN) {
  TrainOptions t = small(dir_ + "/fixed", 50);
  t.agent = "hybrid_sac";
  t.params.clear();
  expectUserError([&] { runTraining(t); },
                  "agent 'hybrid_sac' trains for one N: --objects takes one value (got 2,5)");
}

// Every setting is ranged: a value outside, or a fraction where it counts, is refused when set.
TEST(ObjectSacAgent, BadSettingsAreRefusedWhenSet) {
  auto agent = makeLearned(kAgent);
  expectUserError([&] { agent->setParam("eval_mode", 7); },
                  "agent 'hybrid_sac_oc': eval_mode must be an integer in [0, 1], got 7");
  expectUserError([&] { agent->setParam("width", 16.5); }, "width must be an integer in [4, 512]");
  expectUserError([&] { agent->setParam("gamma", 1.5); }, "gamma must be in [0, 0.9999]");
  expectUserError([&] { agent->setParam("lr_actor", std::nan("")); }, "lr_actor must be in");
  expectUserError([&] { agent->setParam("batch_size", 1e300); }, "batch_size must be an integer");
  for (const AgentParam& p : agent->params()) EXPECT_TRUE(p.range) << p.name << " has no range";
  // Width and heads must fit together: refused when the networks are built.
  agent->setParam("width", 10);
  agent->setParam("heads", 4);
  expectUserError([&] { agent->initialize(5, 1); }, "width 10 is not a multiple of heads 4");
}

// A model whose weights are not finite is refused with one line naming the weight.
TEST(ObjectSacAgent, AModelWithNonFiniteWeightsIsRefused) {
  auto agent = makeLearned(kAgent);
  agent->setParam("width", 8);
  agent->setParam("heads", 2);
  agent->setParam("blocks", 1);
  agent->setParam("head_hidden", 16);
  agent->initialize(5, 2);
  const std::string dir = testing_support::tempDir("object_sac_nan");
  agent->save(dir + "/good.pt");
  // Rebuild the archive with one weight set to NaN, sealed like a real file.
  torch::serialize::InputArchive in;
  learning::openArchive(in, dir + "/good.pt", {"model", kAgent, 0});
  object_sac::NetworkShape shape;
  shape.width = 8;
  shape.heads = 2;
  shape.blocks = 1;
  shape.head_hidden = 16;
  object_sac::Actor actor(shape, -5, 1);
  learning::loadModule(*actor, in, "actor", dir + "/good.pt");
  {
    torch::NoGradGuard no_grad;
    actor->named_parameters()[0].value().fill_(std::nanf(""));
  }
  torch::serialize::OutputArchive out;
  learning::writeHeader(out, {"model", kAgent, 20});
  learning::writeString(out, "params", learning::readString(in, "params"));
  learning::writeString(out, "trained_on", learning::readString(in, "trained_on"));
  learning::saveModule(*actor, out, "actor");
  learning::saveArchiveAtomically(out, dir + "/nan.pt");
  auto loaded = makeLearned(kAgent);
  expectUserError([&] { loaded->load(dir + "/nan.pt"); }, "holds NaN or infinite values");
  EXPECT_THROW(loaded->act(Observation{}), UserError) << "a refused model must leave none";
}

}  // namespace
}  // namespace ortamp
