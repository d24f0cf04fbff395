// `hybrid_sac_oc`: hybrid Soft Actor-Critic (Delalleau et al. 2019; the paper's Sec. 3.1) with
// object-centric networks, one model for every N. Read it beside Fig. 2 and Eq. (1) of
// ../shared/paper/hybrid-sac-or-tamp.md, with networks.h (the actor and critics) and losses.h
// (Eq. (1) and the losses built from it).
//
// What differs from the paper's drawing, and why: Fig. 2's continuous head does not see the
// discrete choice, but Eq. (1) writes pi(a^c | s, a^d); here the spot and the base positions are
// computed for the chosen object, so each object can be sent where it belongs. The networks
// share their weights over objects, so no weight depends on N and one model acts at any N up to
// max_objects; training draws N per episode from `ortamp train --objects LIST`.
//
// Acting is the learned policy alone: eval_mode 1 takes the argmax object and tanh(mean) of its
// Gaussian, 0 samples the policy. The spot snap (snap_spot; clear_spot.h) is the one
// transformation between the actor and the environment, the same in training and at act time;
// the replay keeps the actor's own a_c, so to the critics the snap is part of the environment.
//
// The defaults live in agents/hybrid_sac_oc.json; each setting is declared once, with its range,
// and `--param` values outside it are refused before any episode runs.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "agents/agent.h"
#include "agents/learning/hyperparameters.h"
#include "agents/learning/learning_agent.h"
#include "agents/learning/replay_buffer.h"
#include "agents/learning/torch_support.h"
#include "agents/object_sac/losses.h"
#include "agents/object_sac/networks.h"
#include "agents/object_sac/object_features.h"
#include "sim/common/random.h"
#include "sim/task/clear_spot.h"
#include "sim/task/observation_view.h"

namespace ortamp {
namespace {

using object_sac::kContinuous;
using object_sac::kFeatures;
using torch::Tensor;
using FileHeader = learning::FileHeader;

constexpr const char* kAgentName = "hybrid_sac_oc";
// The settings that describe the networks: a model's own values are the ones it is built with.
const std::set<std::string> kArchitecture = {"max_objects", "width",       "blocks",     "heads",
                                             "head_hidden", "log_std_min", "log_std_max"};

ParamRange closed(double lo, double hi) { return {lo, hi, false}; }
ParamRange integers(double lo, double hi) { return {lo, hi, true}; }

class ObjectSac : public LearningAgent {
 public:
  ObjectSac() {
    const std::string path = std::string(ORTAMP_AGENTS_DIR) + "/hybrid_sac_oc.json";
    const nlohmann::json file = learning::readHyperparameterFile(path);
    const auto declare = [&](const char* key, const ParamRange& range, const char* doc) {
      return &declareParam(key, learning::hyperparameter(file, path, key), doc, range);
    };
    // The networks (networks.h).
    max_objects_ = declare("max_objects", integers(2, 64), "object rows a model reads (N at most)");
    width_ = declare("width", integers(4, 512), "width W of every object's embedding");
    blocks_ = declare("blocks", integers(0, 8), "self-attention blocks of each encoder");
    heads_ = declare("heads", integers(1, 16), "attention heads (W must be a multiple)");
    head_hidden_ = declare("head_hidden", integers(4, 1024), "hidden width of the output heads");
    log_std_min_ = declare("log_std_min", closed(-20, 2), "lower bound of the continuous log-std");
    log_std_max_ = declare("log_std_max", closed(-20, 2), "upper bound of the continuous log-std");
    // Learning.
    gamma_ = declare("gamma", closed(0, 0.9999), "discount factor");
    tau_ = declare("tau", closed(1e-6, 1), "Polyak factor of the target critics per update");
    lr_actor_ = declare("lr_actor", closed(1e-7, 1), "Adam learning rate of the actor");
    lr_critic_ = declare("lr_critic", closed(1e-7, 1), "Adam learning rate of the critics");
    lr_alpha_ = declare("lr_alpha", closed(1e-7, 1), "Adam learning rate of the log-temperatures");
    batch_size_ = declare("batch_size", integers(1, 4096), "transitions per gradient step");
    replay_capacity_ =
        declare("replay_capacity", integers(1, 1e7), "transitions the replay buffer keeps");
    learning_starts_ = declare("learning_starts", integers(0, 1e9),
                               "uniform random steps before the first update");
    updates_per_step_ = declare("updates_per_step", closed(0.01, 16),
                                "gradient steps per environment step (fractions accumulate)");
    alpha_d_init_ = declare("alpha_d_init", closed(1e-6, 100), "initial discrete temperature");
    alpha_c_init_ = declare("alpha_c_init", closed(1e-6, 100), "initial continuous temperature");
    autotune_alpha_d_ = declare("autotune_alpha_d", integers(0, 1),
                                "1: tune alpha_d toward its target entropy; 0: fixed");
    autotune_alpha_c_ = declare("autotune_alpha_c", integers(0, 1),
                                "1: tune alpha_c toward its target entropy; 0: fixed");
    target_entropy_d_ratio_ = declare("target_entropy_d_ratio", closed(0, 1),
                                      "discrete target entropy, times log N of each state");
    target_entropy_c_ =
        declare("target_entropy_c", closed(-100, 100), "continuous target entropy (a scalar)");
    // Acting, and the transformation training shares with it.
    eval_mode_ = declare("eval_mode", integers(0, 1),
                         "act: 0 sample the policy, 1 the argmax object and tanh(mean)");
    snap_spot_ = declare("snap_spot", integers(0, 1),
                         "1: move the place spot to the nearest one clear of all objects "
                         "(training and act alike)");
    snap_gap_m_ = declare("snap_gap_m", closed(0, 0.5), "gap a snapped spot keeps to others, m");
    snap_approach_m_ = declare("snap_approach_m", closed(0, 0.5),
                               "no object in front of a snapped spot within this distance of "
                               "its line, m (0: any)");
    snap_wall_m_ = declare("snap_wall_m", closed(0, 0.39),
                           "a snapped spot stays this far from the side walls, m");
    learning::refuseUnknownKeys(*this, file, path);
    learning::useOneTorchThread();
  }

  std::string name() const override { return kAgentName; }
  bool anyNumberOfObjects() const override { return true; }
  int numObjects() const override { return actor_ ? rows_ : 0; }

  void reset(uint64_t seed) override { act_rng_.seed(splitmix64(seed)); }

  // ---- acting: the learned policy alone ----

  Action act(const Observation& obs) override {
    requireNetworks("act");
    const int n = static_cast<int>(obs.state.size() / 2);
    const object_sac::ActorOut out = actOn(obs);
    const float* logits = out.logits.data_ptr<float>();
    Action a;
    if (*eval_mode_ == 1) {
      a.object = static_cast<int>(std::max_element(logits, logits + n) - logits);
    } else {
      std::vector<float> probs(static_cast<size_t>(n));
      const float top = *std::max_element(logits, logits + n);
      for (int k = 0; k < n; ++k) probs[static_cast<size_t>(k)] = std::exp(logits[k] - top);
      a.object = learning::sampleCategorical(probs.data(), n, act_rng_);
    }
    const float* mean = out.mean.data_ptr<float>() + a.object * kContinuous;
    double c[kContinuous];
    if (*eval_mode_ == 1) {
      for (int i = 0; i < kContinuous; ++i) c[i] = std::tanh(static_cast<double>(mean[i]));
    } else {
      const float* log_std = out.log_std.data_ptr<float>() + a.object * kContinuous;
      float eps[kContinuous];
      learning::standardNormals(act_rng_, kContinuous, eps);
      for (int i = 0; i < kContinuous; ++i)
        c[i] = std::tanh(static_cast<double>(mean[i]) +
                         std::exp(static_cast<double>(log_std[i])) * static_cast<double>(eps[i]));
    }
    a.base = {c[0], c[1]};
    a.place = {c[2], c[3]};
    return snapped(obs, a);
  }

  // ---- training (the LearningAgent hooks the trainer drives) ----

  void initialize(int num_objects, uint64_t seed) override {
    // Fresh weights drawn by LibTorch's initialisers from its generator, seeded here.
    build(splitmix64(seed));
    if (num_objects > rows_)
      throw UserError(std::string(kAgentName) + ": --objects " + std::to_string(num_objects) +
                      " is more than max_objects " + std::to_string(rows_));
    train_rng_.seed(splitmix64(seed ^ 0x6f626a656374ULL));
    replay_ =
        ReplayBuffer(static_cast<int>(*replay_capacity_), object_sac::stateDim(rows_), kContinuous);
    env_steps_ = updates_ = 0;
    pending_updates_ = 0;
  }

  void setTrainingObjects(const std::vector<int>& objects) override { trained_on_ = objects; }

  Action explore(const Observation& obs) override {
    requireNetworks("explore");
    const int n = static_cast<int>(obs.state.size() / 2);
    Action a;
    if (env_steps_ < static_cast<int64_t>(*learning_starts_)) {
      // Before learning starts: uniform over the objects and the continuous box.
      a.object = static_cast<int>(unitInterval(train_rng_) * n);
      a.object = std::min(a.object, n - 1);
      double c[kContinuous];
      for (double& v : c) v = 2 * unitInterval(train_rng_) - 1;
      a.base = {c[0], c[1]};
      a.place = {c[2], c[3]};
    } else {
      const object_sac::ActorOut out = actOn(obs);
      std::vector<float> probs(static_cast<size_t>(n));
      const float* logits = out.logits.data_ptr<float>();
      const float top = *std::max_element(logits, logits + n);
      for (int k = 0; k < n; ++k) probs[static_cast<size_t>(k)] = std::exp(logits[k] - top);
      a.object = learning::sampleCategorical(probs.data(), n, train_rng_);
      const float* mean = out.mean.data_ptr<float>() + a.object * kContinuous;
      const float* log_std = out.log_std.data_ptr<float>() + a.object * kContinuous;
      float eps[kContinuous];
      learning::standardNormals(train_rng_, kContinuous, eps);
      double c[kContinuous];
      for (int i = 0; i < kContinuous; ++i)
        c[i] = std::tanh(static_cast<double>(mean[i]) +
                         std::exp(static_cast<double>(log_std[i])) * static_cast<double>(eps[i]));
      a.base = {c[0], c[1]};
      a.place = {c[2], c[3]};
    }
    explored_ = a;  // the actor's own action, which the replay keeps
    const Action sent = snapped(obs, a);
    sent_ = sent;
    return sent;
  }

  void remember(const Observation& obs, const Action& action, double reward,
                const Observation& next, bool terminal) override {
    requireNetworks("remember");
    // The action the environment got was snapped from the actor's: keep the actor's.
    const Action own = sent_ && sameAction(*sent_, action) ? *explored_ : action;
    const float c[kContinuous] = {static_cast<float>(own.base[0]), static_cast<float>(own.base[1]),
                                  static_cast<float>(own.place[0]),
                                  static_cast<float>(own.place[1])};
    replay_.add(object_sac::objectFeatures(obs, rows_), own.object, c, static_cast<float>(reward),
                object_sac::objectFeatures(next, rows_), terminal);
    ++env_steps_;
    pending_updates_ += *updates_per_step_;
  }

  LearnStats learn() override {
    const int batch = static_cast<int>(*batch_size_);
    if (env_steps_ < static_cast<int64_t>(*learning_starts_) || replay_.size() < batch) {
      pending_updates_ = 0;
      return current();
    }
    while (pending_updates_ >= 1) {
      update(batch);
      pending_updates_ -= 1;
    }
    return last_;
  }

  LearnStats current() const override {
    LearnStats s = last_;
    s.updated = false;
    if (actor_) {
      s.alpha_d = std::exp(log_alpha_d_.item<double>());
      s.alpha_c = std::exp(log_alpha_c_.item<double>());
    }
    return s;
  }

  // ---- files ----

  void save(const std::string& path) const override {
    requireNetworks("save");
    torch::serialize::OutputArchive a;
    learning::writeHeader(a, {"model", kAgentName, rows_});
    learning::writeString(a, "params", learning::paramsToJson(*this));
    learning::writeString(a, "trained_on", trainedOnText());
    learning::saveModule(*actor_, a, "actor");
    learning::saveArchiveAtomically(a, path);
  }

  void load(const std::string& path) override {
    actor_ = nullptr;  // until the whole model is in, there is none to act with
    torch::serialize::InputArchive a;
    learning::openArchive(a, path, {"model", kAgentName, 0});
    std::string params, trained_on;
    learning::readOrFail(path, [&] {
      params = learning::readString(a, "params");
      trained_on = learning::readString(a, "trained_on");
    });
    restoreParams(params, path, true);
    build();
    try {
      learning::loadModule(*actor_, a, "actor", path);
      requireFinite(*actor_, path);
      trained_on_ = parseTrainedOn(trained_on, path);
    } catch (...) {
      actor_ = nullptr;
      throw;
    }
  }

  void saveCheckpoint(const std::string& path, const std::string& loop_state) const override {
    requireNetworks("checkpoint");
    torch::serialize::OutputArchive a;
    learning::writeHeader(a, {"checkpoint", kAgentName, rows_});
    learning::writeString(a, "params", learning::paramsToJson(*this));
    learning::writeString(a, "trained_on", trainedOnText());
    learning::writeString(a, "loop", loop_state);
    learning::saveModule(*actor_, a, "actor");
    learning::writeSacParts(a, sacParts());
    a.write("pending_updates", torch::tensor({pending_updates_}, torch::kFloat64));
    learning::writeTrainingState(a, train_rng_, env_steps_, updates_, replay_);
    learning::saveArchiveAtomically(a, path);
  }

  std::string loadCheckpoint(const std::string& path) override {
    actor_ = nullptr;
    torch::serialize::InputArchive a;
    learning::openArchive(a, path, {"checkpoint", kAgentName, 0});
    std::string params, loop, trained_on;
    learning::readOrFail(path, [&] {
      params = learning::readString(a, "params");
      loop = learning::readString(a, "loop");
      trained_on = learning::readString(a, "trained_on");
    });
    restoreParams(params, path, false);
    build();
    learning::loadModule(*actor_, a, "actor", path);
    learning::readSacParts(a, path, sacParts());
    learning::readOrFail(path, [&] {
      Tensor t;
      a.read("pending_updates", t);
      pending_updates_ = t.item<double>();
    });
    learning::readTrainingState(a, path, &train_rng_, &env_steps_, &updates_, &replay_);
    trained_on_ = parseTrainedOn(trained_on, path);
    return loop;
  }

 private:
  // The checkpoint's critics, temperatures and optimizers (torch_support.h).
  learning::SacParts sacParts() const {
    return {q1_.ptr().get(),    q2_.ptr().get(),   q1_target_.ptr().get(), q2_target_.ptr().get(),
            &log_alpha_d_,      &log_alpha_c_,     actor_opt_.get(),       critic_opt_.get(),
            alpha_d_opt_.get(), alpha_c_opt_.get()};
  }

  // ---- one gradient step of each loss (CleanRL's order: critics, actor, temperatures) ----

  void update(int batch_size) {
    replay_.sample(batch_size, train_rng_, &batch_);
    const int64_t b = batch_size, d = object_sac::stateDim(rows_);
    const auto floats = [](std::vector<float>& v, std::vector<int64_t> shape) {
      return torch::from_blob(v.data(), shape, torch::kFloat32).clone();
    };
    // Only as many rows as the batch's largest board: the padded ones change nothing.
    const object_sac::Board s =
        object_sac::trimmed(object_sac::boardOf(floats(batch_.state, {b, d}), rows_, kFeatures));
    const object_sac::Board s2 = object_sac::trimmed(
        object_sac::boardOf(floats(batch_.next_state, {b, d}), rows_, kFeatures));
    const Tensor a_d = torch::from_blob(batch_.discrete.data(), {b, 1}, torch::kInt64).clone();
    const Tensor a_c = floats(batch_.continuous, {b, kContinuous});
    const Tensor reward = floats(batch_.reward, {b});
    const Tensor done = floats(batch_.terminal, {b});
    const double alpha_d = std::exp(log_alpha_d_.item<double>());
    const double alpha_c = std::exp(log_alpha_c_.item<double>());

    const int64_t m = s.rows.size(1), m2 = s2.rows.size(1);
    // Critics: y = r + gamma (1 - done) V(s'), V of Eq. (1) with the target critics.
    Tensor y;
    {
      torch::NoGradGuard no_grad;
      const object_sac::ActorOut next = actor_->forward(s2.rows, s2.absent);
      const Tensor log_pi_d = torch::log_softmax(next.logits, -1);
      const learning::SquashedSample a2 = learning::squashedGaussian(
          next.mean, next.log_std, noise(b, m2));  // one a_k per object k
      const Tensor q2 = torch::min(q1_target_->forward(s2.rows, s2.absent, a2.action),
                                   q2_target_->forward(s2.rows, s2.absent, a2.action));
      y = object_sac::softTarget(
          reward, done, *gamma_,
          object_sac::softValue(log_pi_d, q2, a2.log_prob, alpha_d, alpha_c));
    }
    // Q_j(s, a_d, a_c) of the transition's own choice.
    const Tensor q1 = q1_->chosen(s.rows, s.absent, a_d, a_c);
    const Tensor q2 = q2_->chosen(s.rows, s.absent, a_d, a_c);
    const Tensor critic_loss = torch::mse_loss(q1, y) + torch::mse_loss(q2, y);
    critic_opt_->zero_grad();
    critic_loss.backward();
    critic_opt_->step();

    // Actor: -V(s) of Eq. (1) with the critics, through one reparameterised a_k per object.
    const object_sac::ActorOut pi = actor_->forward(s.rows, s.absent);
    const Tensor log_pi_d = torch::log_softmax(pi.logits, -1);
    const learning::SquashedSample a_new =
        learning::squashedGaussian(pi.mean, pi.log_std, noise(b, m));
    Tensor context1, context2;  // the critics' view of s: no gradient needed there
    {
      torch::NoGradGuard no_grad;
      context1 = q1_->encode(s.rows, s.absent);
      context2 = q2_->encode(s.rows, s.absent);
    }
    const Tensor q_new =
        torch::min(q1_->head(context1, a_new.action), q2_->head(context2, a_new.action));
    const Tensor actor_loss =
        object_sac::actorLoss(log_pi_d, q_new, a_new.log_prob, alpha_d, alpha_c);
    actor_opt_->zero_grad();
    actor_loss.backward();
    actor_opt_->step();

    // Temperatures, each toward its own target entropy (the discrete one per state's N).
    if (*autotune_alpha_d_ == 1) {
      const Tensor target = *target_entropy_d_ratio_ * torch::log(s.count);
      const Tensor loss =
          object_sac::temperatureLoss(log_alpha_d_, object_sac::discreteEntropy(log_pi_d), target);
      alpha_d_opt_->zero_grad();
      loss.backward();
      alpha_d_opt_->step();
    }
    if (*autotune_alpha_c_ == 1) {
      const Tensor target = torch::full({b}, *target_entropy_c_);
      const Tensor loss = object_sac::temperatureLoss(
          log_alpha_c_, object_sac::continuousEntropy(log_pi_d, a_new.log_prob), target);
      alpha_c_opt_->zero_grad();
      loss.backward();
      alpha_c_opt_->step();
    }
    learning::polyakUpdate(*q1_target_, *q1_, *tau_);
    learning::polyakUpdate(*q2_target_, *q2_, *tau_);
    ++updates_;
    last_.updated = true;
    last_.critic_loss = critic_loss.item<double>();
    last_.actor_loss = actor_loss.item<double>();
    last_.alpha_d = std::exp(log_alpha_d_.item<double>());
    last_.alpha_c = std::exp(log_alpha_c_.item<double>());
  }

  Tensor noise(int64_t b, int64_t m) {
    return learning::standardNormal(b * m, kContinuous, train_rng_).view({b, m, kContinuous});
  }

  // ---- networks ----

  // The networks for the current settings; with a seed, fresh weights drawn from it.
  void build(std::optional<uint64_t> seed = std::nullopt) {
    if (!(*log_std_min_ < *log_std_max_))
      throw UserError(std::string(kAgentName) + ": log_std_min must be below log_std_max");
    if (static_cast<int>(*width_) % static_cast<int>(*heads_) != 0)
      throw UserError(std::string(kAgentName) + ": width " + std::to_string(int(*width_)) +
                      " is not a multiple of heads " + std::to_string(int(*heads_)));
    if (seed) torch::manual_seed(*seed);
    object_sac::NetworkShape shape;
    shape.features = kFeatures;
    shape.width = static_cast<int>(*width_);
    shape.blocks = static_cast<int>(*blocks_);
    shape.heads = static_cast<int>(*heads_);
    shape.head_hidden = static_cast<int>(*head_hidden_);
    rows_ = static_cast<int>(*max_objects_);
    actor_ = object_sac::Actor(shape, *log_std_min_, *log_std_max_);
    q1_ = object_sac::Critic(shape);
    q2_ = object_sac::Critic(shape);
    q1_target_ = object_sac::Critic(shape);
    q2_target_ = object_sac::Critic(shape);
    learning::hardUpdate(*q1_target_, *q1_);
    learning::hardUpdate(*q2_target_, *q2_);
    log_alpha_d_ = torch::full({1}, std::log(*alpha_d_init_), torch::requires_grad());
    log_alpha_c_ = torch::full({1}, std::log(*alpha_c_init_), torch::requires_grad());
    actor_opt_ = std::make_unique<torch::optim::Adam>(actor_->parameters(),
                                                      torch::optim::AdamOptions(*lr_actor_));
    std::vector<Tensor> critic_params = q1_->parameters();
    for (const Tensor& p : q2_->parameters()) critic_params.push_back(p);
    critic_opt_ =
        std::make_unique<torch::optim::Adam>(critic_params, torch::optim::AdamOptions(*lr_critic_));
    alpha_d_opt_ = std::make_unique<torch::optim::Adam>(std::vector<Tensor>{log_alpha_d_},
                                                        torch::optim::AdamOptions(*lr_alpha_));
    alpha_c_opt_ = std::make_unique<torch::optim::Adam>(std::vector<Tensor>{log_alpha_c_},
                                                        torch::optim::AdamOptions(*lr_alpha_));
  }

  // The actor on one board, its present rows only (equivariance: the padded rows change nothing).
  object_sac::ActorOut actOn(const Observation& obs) {
    const std::vector<float> f = object_sac::objectFeatures(obs, rows_);
    const int64_t n = static_cast<int64_t>(f[0]);
    torch::NoGradGuard no_grad;
    const Tensor rows =
        torch::from_blob(const_cast<float*>(f.data()) + 1, {1, n, kFeatures}, torch::kFloat32);
    const Tensor absent = torch::zeros({1, n}, torch::kBool);
    object_sac::ActorOut out = actor_->forward(rows, absent);
    out.logits = out.logits.contiguous();
    out.mean = out.mean.contiguous();
    out.log_std = out.log_std.contiguous();
    return out;
  }

  void requireNetworks(const char* what) const {
    if (!actor_)
      throw UserError(std::string(kAgentName) + ": nothing to " + what +
                      " with: load a model or initialize a training run first");
  }

  // ---- the spot snap (training and act alike) ----

  Action snapped(const Observation& obs, Action a) const {
    if (*snap_spot_ == 0 || a.object == 0) return a;
    std::vector<ObjectXY> others;
    for (size_t i = 0; i < obs.positions.size(); ++i)
      if (static_cast<int>(i) != a.object) others.push_back(obs.positions[i]);
    // The place check's clearance at least, and a tenth of a millimetre more so the way back
    // through [-1, 1] keeps the spot clear; the open fingers need snap_gap_m beside a neighbour.
    const double keep_out =
        2 * obs.object_radius_m + std::max(*snap_gap_m_, obs.object_clearance_m) + 1e-4;
    const double wall = *snap_wall_m_;
    const SpotBox board{obs.place_x_min_m, obs.place_x_max_m,
                        std::max(obs.place_y_min_m, obs.workspace_y_min_m + wall),
                        std::min(obs.place_y_max_m, obs.workspace_y_max_m - wall)};
    if (!(board.y_min_m < board.y_max_m)) return a;  // the walls leave no board: send as it is
    // The carried object comes in from the front: no other object in front of the spot within
    // snap_approach_m of its line.
    std::vector<SpotBox> way_in;
    if (*snap_approach_m_ > 0)
      for (const ObjectXY& o : others)
        way_in.push_back(
            {o.x_m, board.x_max_m + 1, o.y_m - *snap_approach_m_, o.y_m + *snap_approach_m_});
    const ObjectXY wanted = spotOf(obs, a.place[0], a.place[1]);
    std::optional<ObjectXY> spot = nearestClearSpot(others, wanted, keep_out, board, way_in);
    if (!spot && !way_in.empty()) spot = nearestClearSpot(others, wanted, keep_out, board);
    if (!spot) return a;
    a.place = {toUnit(spot->x_m, obs.place_x_min_m, obs.place_x_max_m),
               toUnit(spot->y_m, obs.place_y_min_m, obs.place_y_max_m)};
    return a;
  }

  static bool sameAction(const Action& x, const Action& y) {
    return x.object == y.object && x.base == y.base && x.place == y.place;
  }

  // ---- settings in files ----

  // A model's architecture is its own; other stored settings keep the current values (the JSON's
  // or --param's) and a difference in an architecture setting is said once per file, so a reader
  // of the run's output knows which values the model brought. A checkpoint's settings are the
  // run's, all of them.
  void restoreParams(const std::string& text, const std::string& path, bool model) {
    std::map<std::string, double> before;
    for (const AgentParam& p : params()) before[p.name] = p.value;
    if (model) {
      std::set<std::string> keep;
      for (const AgentParam& p : params())
        if (!kArchitecture.count(p.name)) keep.insert(p.name);
      withPath(path, [&] {
        learning::paramsFromJson(*this, text, path, keep, learning::MissingParams::kKeepCurrent);
      });
      static std::mutex mutex;
      static std::set<std::string> told;
      const std::lock_guard<std::mutex> lock(mutex);
      for (const AgentParam& p : params())
        if (p.value != before[p.name] && told.insert(path + "/" + p.name).second)
          std::fprintf(stderr, "%s: %s = %g from the model (the JSON or --param had %g)\n",
                       path.c_str(), p.name.c_str(), p.value, before[p.name]);
    } else {
      withPath(path, [&] {
        learning::paramsFromJson(*this, text, path, {}, learning::MissingParams::kRefuse);
      });
    }
  }

  // A stored setting outside its range names the file it came from.
  template <typename F>
  static void withPath(const std::string& path, F&& f) {
    try {
      f();
    } catch (const UserError& e) {
      const std::string what = e.what();
      if (what.rfind(path, 0) == 0) throw;
      throw UserError(path + ": " + what);
    }
  }

  // A model whose weights are not all finite (a diverged run, a damaged file that was re-sealed)
  // would act on garbage: refused.
  static void requireFinite(const torch::nn::Module& m, const std::string& path) {
    for (const auto& p : m.named_parameters())
      if (!torch::isfinite(p.value()).all().item<bool>())
        throw UserError(path + ": weight '" + p.key() + "' holds NaN or infinite values");
  }

  std::string trainedOnText() const {
    std::string s;
    for (int n : trained_on_) s += (s.empty() ? "" : ",") + std::to_string(n);
    return s;
  }
  static std::vector<int> parseTrainedOn(const std::string& text, const std::string& path) {
    std::vector<int> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
      char* end = nullptr;
      const long v = std::strtol(item.c_str(), &end, 10);
      if (item.empty() || *end != '\0' || v < 1 || v > 64)
        throw UserError(path + ": its record of the N it was trained on is damaged ('" + text +
                        "')");
      out.push_back(static_cast<int>(v));
    }
    return out;
  }

  // Settings (pointers into params(), declared once in the constructor).
  double *max_objects_, *width_, *blocks_, *heads_, *head_hidden_, *log_std_min_, *log_std_max_;
  double *gamma_, *tau_, *lr_actor_, *lr_critic_, *lr_alpha_, *batch_size_, *replay_capacity_,
      *learning_starts_, *updates_per_step_, *alpha_d_init_, *alpha_c_init_, *autotune_alpha_d_,
      *autotune_alpha_c_, *target_entropy_d_ratio_, *target_entropy_c_;
  double *eval_mode_, *snap_spot_, *snap_gap_m_, *snap_approach_m_, *snap_wall_m_;

  int rows_ = 0;
  object_sac::Actor actor_{nullptr};
  object_sac::Critic q1_{nullptr}, q2_{nullptr}, q1_target_{nullptr}, q2_target_{nullptr};
  Tensor log_alpha_d_, log_alpha_c_;
  std::unique_ptr<torch::optim::Adam> actor_opt_, critic_opt_, alpha_d_opt_, alpha_c_opt_;
  ReplayBuffer replay_;
  ReplayBatch batch_;
  std::mt19937_64 train_rng_, act_rng_;
  int64_t env_steps_ = 0, updates_ = 0;
  double pending_updates_ = 0;
  std::vector<int> trained_on_;
  std::optional<Action> explored_, sent_;
  LearnStats last_;
};

}  // namespace

ORTAMP_REGISTER_AGENT(ObjectSac, "hybrid_sac_oc",
                      "hybrid SAC, object-centric: one model for every N, the learned policy "
                      "alone (transformation shared with training: the spot snap)");

}  // namespace ortamp
