// `hybrid_sac`: the paper's method (Sec. 3.1, Fig. 2), hybrid Soft Actor-Critic after Delalleau
// et al. 2019. Read it beside Fig. 2 and Eq. (1) of ../shared/paper/hybrid-sac-or-tamp.md.
//
// Actor (Fig. 2): the state s (2N floats) through a shared trunk h, then three heads: logits of
// the discrete policy pi_d(a_d | s) over the N objects, and the mean and log-std of the four
// continuous values a_c = (a_c1: base for grasping, base for relocating; a_c2: place x, y),
// drawn as a_c = tanh(mean + std * eps). The continuous part does not depend on a_d (Fig. 2).
// Critics: twin Q_j(s, a_c) -> R^N, one value per discrete action (a_d selects the output), with
// Polyak-averaged target copies Q̄_j.
// Losses (one gradient step of each per update, in learn()):
//   target   y = r + gamma (1 - done) [ sum_k pi_d(k|s') (min_j Q̄_j(s', a'_c)_k
//                                        - alpha_d log pi_d(k|s')) - alpha_c log pi_c(a'_c|s') ]
//   critic   sum_j (Q_j(s, a_c)[a_d] - y)^2
//   actor    E[ sum_k pi_d(k|s) (alpha_d log pi_d(k|s) - min_j Q_j(s, ã_c)_k)
//              + alpha_c log pi_c(ã_c|s) ]
// The entropy terms are Eq. (1): alpha_d H(pi_d) + alpha_c sum_{a_d} pi_d(a_d) H(pi_c(.|s, a_d)),
// and since pi_c does not depend on a_d, the weighted sum is just H(pi_c): Q appears once, inside
// the exact expectation over a_d, and log pi_c once, unweighted.
// Temperatures: alpha_d, alpha_c, each tuned toward its own target entropy (or fixed):
//   H̄_d = target_entropy_d_ratio * log N (0.98 log N would make alpha_d grow without bound for
//   small N), H̄_c = target_entropy_c (a scalar, -4 by default: minus the action dimension).
//
// What the networks see and where a spot goes, in training and in act:
//   obstacle_order 1: the obstacles by distance to the target's way in (agents/obstacle_order.h),
//     so its blockers sit in the first columns whatever the scene (a permutation of s).
//   snap_spot 1: a_c2's spot goes to the nearest clear one (sim/task/clear_spot.h), as DORE masks
//     occupied cells: the Gaussian head rarely lands in free room. The replay keeps the actor's
//     own a_c2, so to the critics the snap is part of the environment, a function of (s, a_c).
//   snap_gap_m: the gap a spot keeps to every other object, room for the open fingers.
//   snap_approach_m: no object in front of the spot within this of its line, so the carried
//     object's way in is clear (the open gripper's half-width plus a radius); let go if none is.
//   snap_wall_m: the distance a spot keeps from the side walls, where the fingers stand.
// How act chooses (act only: explore samples the policy; a model file's values are not read):
//   eval_mode 3: the argmax and tanh(mean); in a state met before (a failure, a cycle) the best
//     object not yet chosen there, then a sample (0 samples, 1 argmax, 2 samples after an
//     unchanged state): a failed step leaves the state as it was.
//   reach_first 2: skip objects the gripper's swept footprint finds blocked on every approach
//     (sim/task/grasp_sweep.h; 1: the corridor rule), since such a grasp fails.
//   min_move_m: skip a relocation whose snapped spot leaves its object where it stands.
//   base_on_rail 1: bring a base command past the rail's end back to it (it would fail there).
//   act_snap_wall_m: keep spots this far from the walls; the linkage stands 72 mm either side.
//   snap_target_way_m: keep spots out of the target's way in, where a moved blocker blocks again.
//   tried_spot_m: in a state met again, keep off the spots sent there (a_c2 ignores the object).
//   failed_spot_m: keep off the spots of the episode's failed relocations in every later state.
//   With no spot clear of every box, the act-only boxes are let go first, then the way-in strips.
//
// Curriculum over N (startFrom, `ortamp train --init-from`): a smaller N's networks are embedded
// so that they act on the target and the first obstacles of their view as they did, the others
// neither seen nor chosen (a checkpoint brings its critics too). actor_delay holds the actor
// while fresh critics learn; anchor_kl adds beta KL(pi || pi_0) to the actor's loss, pi_0 the
// embedded actor, frozen (anchorKl, agents/hybrid_sac_losses.h), so a fine-tuning leaves its
// start only where the critics find it worth the divergence. explore_act_rules: the share of
// training episodes explored by act instead of by sampling (off: it did not help).
//
// The defaults live in agents/hybrid_sac.json, the same for every N as in the paper; `--param`
// overrides any of them. docs/experiments.md has how each value was chosen.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>

#include "agents/hybrid_sac_losses.h"
#include "agents/learning/hyperparameters.h"
#include "agents/learning/learning_agent.h"
#include "agents/learning/plain_forward.h"
#include "agents/learning/replay_buffer.h"
#include "agents/learning/torch_support.h"
#include "agents/obstacle_order.h"
#include "sim/common/errors.h"
#include "sim/common/random.h"
#include "sim/task/clear_spot.h"
#include "sim/task/grasp_sweep.h"
#include "sim/task/observation_view.h"

namespace ortamp {
namespace {

using learning::FileHeader;
using torch::Tensor;
namespace F = torch::nn::functional;

constexpr int kContinuous = 4;  // a_c1 (2 base positions) and a_c2 (place x, y)
constexpr const char* kAgentName = "hybrid_sac";

// The actor of Fig. 2: shared hidden layers h, a discrete head and the continuous heads.
class ActorImpl : public torch::nn::Module {
 public:
  ActorImpl(int64_t state_dim, int64_t num_objects, int64_t hidden, int layers, double log_std_min,
            double log_std_max)
      : log_std_min_(log_std_min), log_std_max_(log_std_max) {
    int64_t width = state_dim;
    for (int l = 0; l < layers; ++l) {
      trunk_->push_back(torch::nn::Linear(width, hidden));
      trunk_->push_back(torch::nn::ReLU());
      width = hidden;
    }
    register_module("trunk", trunk_);
    logits_ = register_module("logits", torch::nn::Linear(width, num_objects));
    mean_ = register_module("mean", torch::nn::Linear(width, kContinuous));
    log_std_ = register_module("log_std", torch::nn::Linear(width, kContinuous));
  }

  struct Out {
    Tensor logits, mean, log_std;
  };
  Out forward(const Tensor& state) {
    const Tensor h = trunk_->forward(state);
    // log std squashed smoothly into [min, max] (a hard clamp would stop its gradient).
    const Tensor raw = torch::tanh(log_std_->forward(h));
    return {logits_->forward(h), mean_->forward(h),
            log_std_min_ + 0.5 * (log_std_max_ - log_std_min_) * (raw + 1.0)};
  }

 private:
  double log_std_min_, log_std_max_;
  torch::nn::Sequential trunk_;
  torch::nn::Linear logits_{nullptr}, mean_{nullptr}, log_std_{nullptr};
};
TORCH_MODULE(Actor);

// The actor's weights as plain floats, for act: a batch-1 forward in loops costs a few
// microseconds where LibTorch's per-operator dispatch costs tens (act's budget is 50 us at N = 15).
struct PlainActor {
  struct Layer {
    int inputs = 0, outputs = 0;
    // inputs x outputs, row-major: LibTorch's Linear weight transposed (plain_forward.h). Each
    // output sums w[o][i] x[i] over i in ascending order from 0 and adds its bias last, as the
    // dot-product loop did: the same floats, bit for bit.
    std::vector<float> weight_t;
    std::vector<float> bias;
    void apply(const std::vector<float>& x, std::vector<float>* y) const {
      y->assign(static_cast<size_t>(outputs), 0.0f);
      float* sum = y->data();
      learning::addInputColumns(weight_t.data(), x.data(), inputs, outputs, sum);
      for (int o = 0; o < outputs; ++o) sum[o] = bias[static_cast<size_t>(o)] + sum[o];
    }
  };
  std::vector<Layer> trunk;
  Layer logits, mean, log_std;
  double log_std_min = 0, log_std_max = 0;

  // From the actor's parameters in registration order: (weight, bias) per trunk layer, then the
  // logits, mean and log-std heads.
  static PlainActor from(const torch::nn::Module& actor, int layers, double lo, double hi) {
    torch::NoGradGuard no_grad;
    const std::vector<Tensor> p = actor.parameters();
    const auto layer = [&](size_t k) {
      Layer l;
      const Tensor& w = p[2 * k];
      l.outputs = static_cast<int>(w.size(0));
      l.inputs = static_cast<int>(w.size(1));
      l.weight_t = learning::floatsOf(w.t());
      l.bias = learning::floatsOf(p[2 * k + 1]);
      return l;
    };
    PlainActor a;
    for (int k = 0; k < layers; ++k) a.trunk.push_back(layer(static_cast<size_t>(k)));
    a.logits = layer(static_cast<size_t>(layers));
    a.mean = layer(static_cast<size_t>(layers) + 1);
    a.log_std = layer(static_cast<size_t>(layers) + 2);
    a.log_std_min = lo;
    a.log_std_max = hi;
    return a;
  }
};

class HybridSac : public LearningAgent {
 public:
  HybridSac() {
    const std::string path = std::string(ORTAMP_AGENTS_DIR) + "/hybrid_sac.json";
    const nlohmann::json file = learning::readHyperparameterFile(path);
    const auto value = [&](const char* key) { return learning::hyperparameter(file, path, key); };
#define ORTAMP_HSAC_PARAM(name, doc) name##_ = &declareParam(#name, value(#name), doc)
    ORTAMP_HSAC_PARAM(hidden_units, "width of every hidden layer (actor trunk and critics)");
    ORTAMP_HSAC_PARAM(hidden_layers, "hidden layers of the actor trunk and of each critic");
    ORTAMP_HSAC_PARAM(gamma, "discount factor");
    ORTAMP_HSAC_PARAM(tau, "Polyak factor of the target critics per update");
    ORTAMP_HSAC_PARAM(lr_actor, "Adam learning rate of the actor");
    ORTAMP_HSAC_PARAM(lr_critic, "Adam learning rate of the critics");
    ORTAMP_HSAC_PARAM(lr_alpha, "Adam learning rate of the log-temperatures");
    ORTAMP_HSAC_PARAM(batch_size, "transitions per gradient step");
    ORTAMP_HSAC_PARAM(replay_capacity, "transitions the replay buffer keeps");
    ORTAMP_HSAC_PARAM(learning_starts, "uniform random steps before the first update");
    ORTAMP_HSAC_PARAM(updates_per_step, "gradient steps per environment step");
    ORTAMP_HSAC_PARAM(actor_delay,
                      "first updates in which only the critics learn (for --init-from: the "
                      "model's actor, fresh critics)");
    ORTAMP_HSAC_PARAM(alpha_d_init, "initial discrete temperature alpha_d");
    ORTAMP_HSAC_PARAM(alpha_c_init, "initial continuous temperature alpha_c");
    ORTAMP_HSAC_PARAM(autotune_alpha_d, "1: tune alpha_d toward its target entropy; 0: fixed");
    ORTAMP_HSAC_PARAM(autotune_alpha_c, "1: tune alpha_c toward its target entropy; 0: fixed");
    ORTAMP_HSAC_PARAM(target_entropy_d_ratio, "discrete target entropy, times log N");
    ORTAMP_HSAC_PARAM(target_entropy_c, "continuous target entropy (a scalar)");
    ORTAMP_HSAC_PARAM(log_std_min, "lower bound of the continuous log-std");
    ORTAMP_HSAC_PARAM(log_std_max, "upper bound of the continuous log-std");
    ORTAMP_HSAC_PARAM(anchor_kl,
                      "a run started with --init-from: weight of KL(pi || the embedded policy) in "
                      "the actor's loss, per transition (0: none)");
    ORTAMP_HSAC_PARAM(explore_act_rules,
                      "training: the share of episodes explored by act's rules (eval_mode and "
                      "every act-only rule) instead of by sampling the policy (0: none)");
    ORTAMP_HSAC_PARAM(eval_mode,
                      "act: 0 sample, 1 argmax, 2 argmax, sample after a failure, 3 argmax, "
                      "next best object in a state met before");
    ORTAMP_HSAC_PARAM(reach_first,
                      "act: the argmax skips objects found blocked while another is left, by 1 "
                      "the corridor rule, 2 the gripper's swept footprint; 0 it does not");
    ORTAMP_HSAC_PARAM(
        min_move_m,
        "act: the argmax skips a relocation whose snapped spot is nearer than this to "
        "the object, m (0: none)");
    ORTAMP_HSAC_PARAM(base_on_rail,
                      "act: 1 a base command past an end of the rail is brought back to it; 0 it "
                      "is not");
    ORTAMP_HSAC_PARAM(snap_spot, "1: move the place spot to the nearest one clear of all objects");
    ORTAMP_HSAC_PARAM(snap_gap_m, "gap a snapped spot keeps to every other object, m");
    ORTAMP_HSAC_PARAM(snap_approach_m,
                      "no object in front of a snapped spot within this distance of its line, m "
                      "(0: any)");
    ORTAMP_HSAC_PARAM(snap_wall_m,
                      "a snapped spot stays this far from the side walls, m (0: the place bounds)");
    ORTAMP_HSAC_PARAM(act_snap_wall_m,
                      "act: a snapped spot stays this far from the side walls instead, m (0: "
                      "snap_wall_m)");
    ORTAMP_HSAC_PARAM(snap_target_way_m,
                      "a snapped spot keeps out of the target's way in, this far either side of "
                      "its line along x, m (0: it may block it)");
    ORTAMP_HSAC_PARAM(tried_spot_m,
                      "eval_mode 3: in a state met before, a snapped spot keeps out of squares "
                      "this far either side of the spots already sent in it, m (0: none)");
    ORTAMP_HSAC_PARAM(failed_spot_m,
                      "act: a snapped spot keeps out of squares this far either side of the spots "
                      "of the episode's failed relocations, m (0: none)");
    ORTAMP_HSAC_PARAM(obstacle_order,
                      "the order the networks see the obstacles in: 0 the environment's numbering "
                      "(by distance to the robot), 1 by distance to the target's way in");
#undef ORTAMP_HSAC_PARAM
    learning::refuseUnknownKeys(*this, file, path);
    learning::useOneTorchThread();
  }

  std::string name() const override { return kAgentName; }
  int numObjects() const override { return num_objects_; }

  void reset(uint64_t seed) override {
    act_rng_.seed(splitmix64(seed));
    // explore_act_rules: drawn from the episode's seed, so the training stream is unchanged.
    std::mt19937_64 episode_rng(splitmix64(seed ^ 0x61637472756c6573ULL));
    requireTrainingRanges();
    explore_by_act_ = *explore_act_rules_ > 0 && unitInterval(episode_rng) < *explore_act_rules_;
    last_state_.clear();
    chosen_in_.clear();
    tried_in_.clear();
    tried_ = nullptr;
    failed_spots_.clear();
    last_spot_.reset();
    last_spot_state_.clear();
  }

  // ---- acting ----

  Action act(const Observation& obs) override {
    requireModelFor(obs);
    const int mode = static_cast<int>(*eval_mode_);
    if (mode < 0 || mode > 3) throw UserError("hybrid_sac: eval_mode must be 0, 1, 2 or 3");
    if (*reach_first_ != 0 && *reach_first_ != 1 && *reach_first_ != 2)
      throw UserError("hybrid_sac: reach_first must be 0, 1 or 2");
    if (!(*min_move_m_ >= 0 && *min_move_m_ < 1))
      throw UserError("hybrid_sac: min_move_m must be in [0, 1) m");
    if (*base_on_rail_ != 0 && *base_on_rail_ != 1)
      throw UserError("hybrid_sac: base_on_rail must be 0 or 1");
    const std::vector<float>& state = viewOf(obs, &view_, &view_state_);
    tried_ = nullptr;
    // A relocation that left the state as it was failed (its grasp or its placement).
    if (last_spot_ && obs.state == last_spot_state_) failed_spots_.push_back(*last_spot_);
    const Action out = onRail(obs, chooseFor(obs, state, mode));
    last_spot_.reset();
    if (out.object != 0) last_spot_ = spotOf(obs, out.place[0], out.place[1]);
    last_spot_state_ = obs.state;
    return out;
  }

  // act's action as eval_mode says, before base_on_rail.
  Action chooseFor(const Observation& obs, const std::vector<float>& state, int mode) {
    if (mode == 3) {
      // In a state met before (after a failure, or a cycle of successes), the best object not yet
      // chosen in it; a sample once every object was. (The view is a function of the state, so
      // its indices can be kept by state.)
      std::vector<int>& chosen = chosen_in_[obs.state];
      tried_ = &tried_in_[obs.state];
      skipped_ = chosen;
      const auto [action, object] =
          choose(obs, state, static_cast<int>(chosen.size()) >= num_objects_);
      chosen.push_back(object);
      if (action.object != 0) tried_->push_back(spotOf(obs, action.place[0], action.place[1]));
      tried_ = nullptr;
      return action;
    }
    // After a failed step the state is the one the failed action was chosen in.
    const bool repeat = mode == 2 && obs.state == last_state_;
    last_state_ = obs.state;
    skipped_.clear();
    return choose(obs, state, mode == 0 || repeat).first;
  }

  // base_on_rail: each base command past an end of the rail, moved to that end (a micrometre
  // inside, so the way back through [-1, 1] keeps it on the rail).
  Action onRail(const Observation& obs, Action a) const {
    if (*base_on_rail_ == 0) return a;
    constexpr double kInside_m = 1e-6;
    for (double& u : a.base) {
      const double x_m = baseOf(obs, u);
      const double on_m =
          std::clamp(x_m, obs.base_x_min_m + kInside_m, obs.base_x_max_m - kInside_m);
      if (on_m != x_m) u = baseUnit(obs, on_m);
    }
    return a;
  }

  // The plain actor's argmax over the objects not in skipped_ (view indices), or a sample, with
  // its spot snapped, in the observation's numbering, and the object's view index. The argmax
  // skips, while another object is left, the objects reach_first finds blocked, then those
  // min_move_m finds not moved by their snapped spot: the candidates are tried in the order of
  // their logits, each tested only when its turn comes (one forward, a corridor test and a snap
  // per candidate tried).
  std::pair<Action, int> choose(const Observation& obs, const std::vector<float>& state,
                                bool sample) {
    if (sample) {
      const Action a = plainAction(state, true);
      return {snapped(obs, toObservationIndex(a), true), a.object};
    }
    const Action argmax = plainAction(state, false, &skipped_);  // fills logits_
    ranked_.clear();
    for (int k = 0; k < num_objects_; ++k)
      if (std::find(skipped_.begin(), skipped_.end(), k) == skipped_.end()) ranked_.push_back(k);
    // By logit, highest first, ties to the lower index (as the argmax).
    std::stable_sort(ranked_.begin(), ranked_.end(), [&](int a, int b) {
      return logits_[static_cast<size_t>(a)] > logits_[static_cast<size_t>(b)];
    });
    assert(!ranked_.empty() && ranked_[0] == argmax.object);
    // Pass 1 tries the objects reach_first leaves in; pass 2, when it leaves none, all of them.
    for (int pass = *reach_first_ != 0 ? 1 : 2; pass <= 2; ++pass) {
      std::optional<std::pair<Action, int>> last;
      for (int k : ranked_) {
        if (pass == 1 && !open(obs, k)) continue;
        Action a = argmax;
        a.object = k;
        const Action out = snapped(obs, toObservationIndex(a), true);
        if (out.object == 0 || moves(obs, out)) return {out, k};
        last = {out, k};
      }
      if (last) return *last;  // none moves its object: the last one left
    }
    assert(false && "pass 2 tries every candidate");
    return {snapped(obs, toObservationIndex(argmax), true), argmax.object};
  }

  // min_move_m: does the relocation take its object at least that far? The snap moves a spot to
  // the nearest clear one, and an object's own place is clear of the others, so a policy can set
  // an object down where it stood, again and again. Each such step changes the state a little,
  // so eval_mode 3 never sees it met.
  bool moves(const Observation& obs, const Action& a) const {
    if (*min_move_m_ == 0) return true;
    const ObjectXY to = spotOf(obs, a.place[0], a.place[1]);
    const ObjectXY& from = obs.positions[static_cast<size_t>(a.object)];
    return std::hypot(to.x_m - from.x_m, to.y_m - from.y_m) >= *min_move_m_;
  }

  Action explore(const Observation& obs) override {
    requireModelFor(obs);
    if (env_steps_ < static_cast<int64_t>(*learning_starts_)) {
      Action a;
      a.object = static_cast<int>(train_rng_() % static_cast<uint64_t>(num_objects_));
      a.base = {unitSymmetric(train_rng_), unitSymmetric(train_rng_)};
      a.place = {unitSymmetric(train_rng_), unitSymmetric(train_rng_)};
      return snapped(obs, a, false);
    }
    // The policy as act deploys it (explore_act_rules): its transitions are as off-policy as the
    // sampled ones, and they are the states the bench's episodes meet.
    if (explore_by_act_) return act(obs);
    const std::vector<float>& state = viewOf(obs, &view_, &view_state_);
    return snapped(obs, toObservationIndex(policyAction(state, true, train_rng_)), false);
  }

  // ---- learning ----

  void initialize(int num_objects, uint64_t seed) override {
    if (num_objects < 1) throw UserError("hybrid_sac: N must be at least 1");
    requireTrainingRanges();   // here too, so `ortamp train` refuses before it writes anything
    torch::manual_seed(seed);  // the initial weights
    build(num_objects);
    anchor_ = nullptr;
    replay_ = ReplayBuffer(positiveInt(*replay_capacity_, "replay_capacity"), 2 * num_objects,
                           kContinuous);
    train_rng_.seed(splitmix64(seed ^ 0x7261696eULL));
    env_steps_ = updates_ = 0;
    last_ = LearnStats{};
  }

  // A curriculum over N (`ortamp train --init-from`): the networks of a model or checkpoint for
  // N_s <= N, embedded so that they act and value on the target and the N_s - 1 nearest
  // obstacles as they did. The first layers' weights for the states of the farther obstacles
  // are 0. Their logits sit 10 below the source's lowest bias (0 weights), so they are chosen
  // last. A checkpoint brings its critics too (a model file holds the actor alone, and the
  // critics then start fresh): a farther obstacle is valued as the farthest one the source saw,
  // less kUnseenObjectCost, so the actor is not drawn to actions the critics never saw taken.
  // The hidden sizes must match; temperatures and optimizers start afresh.
  void startFrom(const std::string& path) override {
    assert(num_objects_ > 0 && "startFrom follows initialize");
    torch::serialize::InputArchive a;
    const FileHeader h = learning::openArchiveOfAnyKind(a, path, {"", kAgentName, 0});
    std::string text;
    learning::readOrFail(path, [&] { text = learning::readString(a, "params"); });
    learning::requireSameParams(
        text, path, {{"hidden_units", *hidden_units_}, {"hidden_layers", *hidden_layers_}},
        "layer sizes");
    // The columns must mean the same obstacles. Files written before obstacle_order existed saw
    // the environment's numbering (0).
    const nlohmann::json params = nlohmann::json::parse(text, nullptr, false);
    const double from_order = params.is_object() && params.contains("obstacle_order") &&
                                      params["obstacle_order"].is_number()
                                  ? params["obstacle_order"].get<double>()
                                  : 0.0;
    if (from_order != *obstacle_order_)
      throw UserError(path +
                      ": learned with obstacle_order = " + nlohmann::json(from_order).dump() +
                      ", this run has " + nlohmann::json(*obstacle_order_).dump() +
                      " (--init-from needs the same obstacle order)");
    const int from_n = h.num_objects;
    if (from_n < 1 || from_n > num_objects_)
      throw UserError(path + ": a " + h.kind + " for N = " + std::to_string(from_n) +
                      " cannot start a run for N = " + std::to_string(num_objects_) +
                      " (--init-from needs N at most the run's)");
    const int hidden = positiveInt(*hidden_units_, "hidden_units");
    const int layers = positiveInt(*hidden_layers_, "hidden_layers");
    Actor actor(2 * from_n, from_n, hidden, layers, *log_std_min_, *log_std_max_);
    learning::loadModule(*actor, a, "actor", path);
    embed(*actor, from_n, actor_.ptr().get(), "trunk.0.weight", "logits.", Unseen::kLast);
    setAnchor(num_objects_);
    if (h.kind == "checkpoint") {
      for (const auto& [key, mine] : {std::pair{"q1", q1_}, {"q2", q2_}}) {
        learning::Mlp q(2 * from_n + kContinuous, hidden, layers, from_n);
        learning::loadModule(*q, a, key, path);
        embed(*q, from_n, mine.ptr().get(), "net.0.weight",
              "net." + std::to_string(2 * layers) + ".", Unseen::kAsTheFarthest);
      }
      learning::hardUpdate(*q1_target_, *q1_);
      learning::hardUpdate(*q2_target_, *q2_);
    }
    plain_stale_ = true;
  }

  void remember(const Observation& obs, const Action& a, double reward, const Observation& next,
                bool terminal) override {
    // The actor's own spot when explore() snapped this one.
    const std::array<double, 2> place = snap_ && snap_->to == a.place ? snap_->from : a.place;
    snap_.reset();
    const float c[kContinuous] = {static_cast<float>(a.base[0]), static_cast<float>(a.base[1]),
                                  static_cast<float>(place[0]), static_cast<float>(place[1])};
    // The networks' view of both states, and the action's object in the first one's.
    const std::vector<float>& state = viewOf(obs, &view_, &view_state_);
    const int object =
        static_cast<int>(std::find(view_.begin(), view_.end(), a.object) - view_.begin());
    assert(object < num_objects_);
    replay_.add(state, object, c, static_cast<float>(reward),
                viewOf(next, &next_view_, &next_state_), terminal);
    ++env_steps_;
  }

  LearnStats learn() override {
    const int batch = positiveInt(*batch_size_, "batch_size");
    if (!(*actor_delay_ >= 0 && *actor_delay_ == std::floor(*actor_delay_)))
      throw UserError("hybrid_sac: actor_delay must be a whole number of updates, at least 0");
    requireTrainingRanges();
    if (*anchor_kl_ > 0 && !anchor_)
      throw UserError(
          "hybrid_sac: anchor_kl > 0 needs a model to anchor to: start the run with --init-from");
    if (env_steps_ < static_cast<int64_t>(*learning_starts_) || replay_.size() < batch) {
      return current();
    }
    for (int u = 0; u < positiveInt(*updates_per_step_, "updates_per_step"); ++u) update(batch);
    return last_;
  }

  LearnStats current() const override {
    LearnStats s = last_;
    s.updated = false;
    if (num_objects_ > 0) {
      s.alpha_d = std::exp(log_alpha_d_.item<double>());
      s.alpha_c = std::exp(log_alpha_c_.item<double>());
    }
    return s;
  }

  // ---- files ----

  void save(const std::string& path) const override {
    requireNetworks("save");
    torch::serialize::OutputArchive a;
    learning::writeHeader(a, {"model", kAgentName, num_objects_});
    learning::writeString(a, "params", paramsJson());
    learning::saveModule(*actor_, a, "actor");
    learning::saveArchiveAtomically(a, path);
  }

  void load(const std::string& path) override {
    num_objects_ = 0;  // until the whole model is in, there is none to act with
    torch::serialize::InputArchive a;
    const FileHeader h = learning::openArchive(a, path, {"model", kAgentName, 0});
    std::string params;
    learning::readOrFail(path, [&] { params = learning::readString(a, "params"); });
    setParamsJson(params, path, true);
    build(h.num_objects);
    try {
      learning::loadModule(*actor_, a, "actor", path);
    } catch (...) {
      num_objects_ = 0;
      throw;
    }
    refreshPlain();
  }

  void saveCheckpoint(const std::string& path, const std::string& loop_state) const override {
    requireNetworks("checkpoint");
    torch::serialize::OutputArchive a;
    learning::writeHeader(a, {"checkpoint", kAgentName, num_objects_});
    learning::writeString(a, "params", paramsJson());
    learning::writeString(a, "loop", loop_state);
    learning::saveModule(*actor_, a, "actor");
    learning::writeSacParts(a, sacParts());
    if (anchor_) learning::saveModule(*anchor_, a, "anchor");
    learning::writeTrainingState(a, train_rng_, env_steps_, updates_, replay_);
    learning::saveArchiveAtomically(a, path);
  }

  std::string loadCheckpoint(const std::string& path) override {
    torch::serialize::InputArchive a;
    const FileHeader h = learning::openArchive(a, path, {"checkpoint", kAgentName, 0});
    std::string params, loop;
    learning::readOrFail(path, [&] {
      params = learning::readString(a, "params");
      loop = learning::readString(a, "loop");
    });
    setParamsJson(params, path, false);
    build(h.num_objects);
    num_objects_ = 0;  // set again once everything is read
    learning::loadModule(*actor_, a, "actor", path);
    learning::readSacParts(a, path, sacParts());
    anchor_ = nullptr;
    if (*anchor_kl_ > 0) {
      setAnchor(h.num_objects);  // its shape; the weights are the file's
      learning::loadModule(*anchor_, a, "anchor", path);
    }
    learning::readTrainingState(a, path, &train_rng_, &env_steps_, &updates_, &replay_);
    num_objects_ = h.num_objects;
    return loop;
  }

 private:
  // The checkpoint's critics, temperatures and optimizers (torch_support.h).
  learning::SacParts sacParts() const {
    return {q1_.ptr().get(),    q2_.ptr().get(),   q1_target_.ptr().get(), q2_target_.ptr().get(),
            &log_alpha_d_,      &log_alpha_c_,     actor_opt_.get(),       critic_opt_.get(),
            alpha_d_opt_.get(), alpha_c_opt_.get()};
  }

  void requireTrainingRanges() const {
    if (!(*anchor_kl_ >= 0 && std::isfinite(*anchor_kl_)))
      throw UserError("hybrid_sac: anchor_kl must be a finite number, at least 0");
    if (!(*explore_act_rules_ >= 0 && *explore_act_rules_ <= 1))
      throw UserError("hybrid_sac: explore_act_rules must be in [0, 1]");
  }

  static int positiveInt(double v, const char* what) {
    return learning::positiveInt(v, kAgentName, what);
  }

  // What an embedded output head gives the objects the source did not see (startFrom).
  enum class Unseen { kLast, kAsTheFarthest };
  // In reward units: one relocation (the scene's reward_relocation is -1).
  static constexpr float kUnseenObjectCost = 1.0f;

  // Copies `from` (networks for N_s objects) into `to` (the same layers for num_objects_): the
  // input layer `first` takes the 2 N_s state columns, then the rest of its inputs (the critics'
  // a_c) after all 2N; the output layer `head` (weight and bias) the N_s outputs, then for the
  // others either 0 weights and a bias 10 below the lowest (kLast) or the last output's weights
  // and its bias less kUnseenObjectCost (kAsTheFarthest).
  void embed(const torch::nn::Module& from, int from_n, torch::nn::Module* to,
             const std::string& first, const std::string& head, Unseen unseen) const {
    torch::NoGradGuard no_grad;
    const auto source = from.named_parameters();
    const int64_t n_s = from_n, n = num_objects_, s_s = 2 * n_s, s = 2 * n;
    for (auto& [name, t] : to->named_parameters().pairs()) {
      const Tensor& w = source[name];
      if (name == first) {
        t.zero_();
        t.narrow(1, 0, s_s).copy_(w.narrow(1, 0, s_s));
        t.narrow(1, s, w.size(1) - s_s).copy_(w.narrow(1, s_s, w.size(1) - s_s));
      } else if (name == head + "weight" || name == head + "bias") {
        const bool bias = name == head + "bias";
        t.narrow(0, 0, n_s).copy_(w);
        if (n == n_s) continue;
        Tensor rest = t.narrow(0, n_s, n - n_s);
        if (unseen == Unseen::kLast) {
          if (bias) {
            rest.fill_(w.min().item<float>() - 10.0f);
          } else {
            rest.zero_();
          }
        } else {
          rest.copy_(w.narrow(0, n_s - 1, 1).expand_as(rest));
          if (bias) rest.sub_(kUnseenObjectCost);
        }
      } else {
        assert(w.sizes() == t.sizes() && "only the input and output layers depend on N");
        t.copy_(w);
      }
    }
  }

  // anchor_kl > 0: a frozen copy of the actor as it starts (startFrom), the reference of the
  // actor loss's KL term. It travels in the checkpoints, so a resumed run anchors as it did.
  void setAnchor(int num_objects) {
    anchor_ = nullptr;
    if (*anchor_kl_ == 0) return;
    anchor_ = Actor(2 * num_objects, num_objects, positiveInt(*hidden_units_, "hidden_units"),
                    positiveInt(*hidden_layers_, "hidden_layers"), *log_std_min_, *log_std_max_);
    learning::hardUpdate(*anchor_, *actor_);
    for (auto& p : anchor_->parameters()) p.set_requires_grad(false);
  }

  void requireNetworks(const char* what) const {
    if (num_objects_ == 0)
      throw UserError(std::string("hybrid_sac: nothing to ") + what +
                      ": no model is loaded or trained");
  }

  void requireModelFor(const Observation& obs) const {
    if (num_objects_ == 0)
      throw UserError(
          "hybrid_sac has no model: load one (ortamp bench loads "
          "results/models/hybrid_sac/nNN/model.pt) or train one with ortamp train");
    if (static_cast<int>(obs.ids.size()) != num_objects_)
      throw UserError("hybrid_sac: the model is for N = " + std::to_string(num_objects_) +
                      ", the episode has N = " + std::to_string(obs.ids.size()));
  }

  std::string paramsJson() const { return learning::paramsToJson(*this); }

  // The stored parameters replace the current ones (a model is used as it was trained), except
  // eval_mode for a model: how to act is an evaluation choice (the agent's default or --param).
  // A checkpoint must hold every parameter; a model keeps the current value of one it lacks,
  // except obstacle_order (0).
  void setParamsJson(const std::string& text, const std::string& path, bool model) {
    if (model) {
      // A model written before obstacle_order existed saw the environment's numbering; other
      // settings it lacks (how to act or snap) keep their current values.
      learning::paramsFromJson(
          *this, text, path,
          {"eval_mode", "reach_first", "min_move_m", "base_on_rail", "act_snap_wall_m",
           "snap_target_way_m", "tried_spot_m", "failed_spot_m"},
          learning::MissingParams::kKeepCurrent, {{"obstacle_order", 0}});
    } else {
      learning::paramsFromJson(*this, text, path, {}, learning::MissingParams::kRefuse,
                               {{"anchor_kl", 0}, {"explore_act_rules", 0}});
    }
  }

  // Fresh networks, temperatures and optimizers for N objects.
  void build(int num_objects) {
    plain_stale_ = true;
    const int hidden = positiveInt(*hidden_units_, "hidden_units");
    const int layers = positiveInt(*hidden_layers_, "hidden_layers");
    if (!(*log_std_min_ < *log_std_max_))
      throw UserError("hybrid_sac: log_std_min must be below log_std_max");
    num_objects_ = num_objects;
    const int64_t s = 2 * num_objects;
    actor_ = Actor(s, num_objects, hidden, layers, *log_std_min_, *log_std_max_);
    q1_ = learning::Mlp(s + kContinuous, hidden, layers, num_objects);
    q2_ = learning::Mlp(s + kContinuous, hidden, layers, num_objects);
    q1_target_ = learning::Mlp(s + kContinuous, hidden, layers, num_objects);
    q2_target_ = learning::Mlp(s + kContinuous, hidden, layers, num_objects);
    learning::hardUpdate(*q1_target_, *q1_);
    learning::hardUpdate(*q2_target_, *q2_);
    for (auto& p : q1_target_->parameters()) p.set_requires_grad(false);
    for (auto& p : q2_target_->parameters()) p.set_requires_grad(false);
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

  // The state the networks see: the observation's (obstacle_order = 0), or the target first and
  // then the obstacles nearest its way in (1, agents/obstacle_order.h). `order` maps the view's
  // indices to the observation's; `buffer` holds a reordered state.
  const std::vector<float>& viewOf(const Observation& obs, std::vector<int>* order,
                                   std::vector<float>* buffer) const {
    const double kind = *obstacle_order_;
    if (kind != 0 && kind != 1) throw UserError("hybrid_sac: obstacle_order must be 0 or 1");
    if (kind == 1) {
      *order = wayInOrder(obs);
    } else {
      order->resize(obs.positions.size());
      std::iota(order->begin(), order->end(), 0);
    }
    bool identity = true;
    for (size_t v = 0; v < order->size(); ++v)
      identity = identity && (*order)[v] == static_cast<int>(v);
    if (identity) return obs.state;
    buffer->resize(obs.state.size());
    for (size_t v = 0; v < order->size(); ++v) {
      const size_t from = 2 * static_cast<size_t>((*order)[v]);
      (*buffer)[2 * v] = obs.state[from];
      (*buffer)[2 * v + 1] = obs.state[from + 1];
    }
    return *buffer;
  }

  // An action chosen on the view (viewOf's last order, view_), in the observation's numbering.
  Action toObservationIndex(Action a) const {
    assert(a.object >= 0 && a.object < static_cast<int>(view_.size()));
    a.object = view_[static_cast<size_t>(a.object)];
    return a;
  }

  // reach_first: is some approach line to view object k free of other objects? A grasp of an
  // object without one fails and leaves the state as it was, so choosing it spends one of the M_a
  // attempts for nothing. 1 asks the corridor rule (graspableByCorridor, the instance generator's
  // strip), 2 the gripper's swept footprint (graspableBySweep), which also sees the knuckles and
  // the linkage 72 mm either side of the line.
  bool open(const Observation& obs, int k) const {
    const int index = view_[static_cast<size_t>(k)];
    if (*reach_first_ == 2)
      return graspableBySweep(obs.approach_corridor, obs.grasp_sweep, obs.workspace_x_min_m,
                              obs.workspace_y_max_m, obs.object_radius_m, obs.positions, index);
    return graspableByCorridor(obs.approach_corridor, obs.workspace_x_min_m, obs.workspace_y_max_m,
                               obs.object_radius_m, obs.positions, index);
  }

  // The action with its spot snapped (snap_spot = 1) to the nearest one that keeps snap_gap_m to
  // the objects other than the one moved and (snap_approach_m > 0) has a clear way in; when no
  // spot has all that, the act-only boxes are let go first, then the way-in strips (the gap alone);
  // unchanged for the target, when already clear, or when no spot keeps the gap (a full board).
  // `acting`: act's call; the act-only rules (act_snap_wall_m, the target's way in, the spots
  // tried in this state and the spots of failed relocations) apply.
  Action snapped(const Observation& obs, Action a, bool acting) {
    snap_.reset();
    const double mode = *snap_spot_, gap = *snap_gap_m_, approach = *snap_approach_m_,
                 act_wall = *act_snap_wall_m_,
                 wall = acting && act_wall > 0 ? act_wall : *snap_wall_m_;
    if (mode != 0 && mode != 1) throw UserError("hybrid_sac: snap_spot must be 0 or 1");
    if (!(gap >= 0 && gap < 1)) throw UserError("hybrid_sac: snap_gap_m must be in [0, 1) m");
    if (!(approach >= 0 && approach < 1))
      throw UserError("hybrid_sac: snap_approach_m must be in [0, 1) m");
    const double half_width_m = 0.5 * (obs.workspace_y_max_m - obs.workspace_y_min_m);
    if (!(*snap_wall_m_ >= 0 && *snap_wall_m_ < half_width_m))
      throw UserError("hybrid_sac: snap_wall_m must be at least 0 m and leave some of the board");
    if (!(act_wall >= 0 && act_wall < half_width_m))
      throw UserError(
          "hybrid_sac: act_snap_wall_m must be at least 0 m and leave some of the board");
    if (mode == 0 || a.object == 0) return a;
    std::vector<ObjectXY> others;
    for (size_t i = 0; i < obs.positions.size(); ++i)
      if (static_cast<int>(i) != a.object) others.push_back(obs.positions[i]);
    // At least the place check's clearance, and a tenth of a millimetre more so the way back
    // through [-1, 1] keeps the spot clear. The open gripper's fingers need a wider gap than the
    // check's clearance, or they meet the neighbour on the way in (docs/experiments.md).
    const double keep_out = 2 * obs.object_radius_m + std::max(gap, obs.object_clearance_m) + 1e-4;
    const ObjectXY wanted = spotOf(obs, a.place[0], a.place[1]);
    // The open gripper's fingers stand beside the object (at yaw 0, along y), so a spot next to a
    // side wall, though inside the place bounds, can fail on the wall (snap_wall_m).
    const SpotBox board{obs.place_x_min_m, obs.place_x_max_m,
                        std::max(obs.place_y_min_m, obs.workspace_y_min_m + wall),
                        std::min(obs.place_y_max_m, obs.workspace_y_max_m - wall)};
    // The way in to the spot from the front: no other object in front of it within
    // snap_approach_m of its line along x, so behind each object a strip that width is kept out.
    std::vector<SpotBox> shadows;
    if (approach > 0)
      for (const ObjectXY& o : others)
        shadows.push_back({o.x_m, board.x_max_m + 1, o.y_m - approach, o.y_m + approach});
    const size_t way_in_strips = shadows.size();  // the act-only boxes come after them
    // In a state met before (eval_mode 3), the spots sent there already: the continuous head does
    // not depend on the object, so after a failed placement the next object would go to the same
    // spot, next to the same wall or neighbour.
    const double tried_m = *tried_spot_m_;
    if (!(tried_m >= 0 && tried_m < 1))
      throw UserError("hybrid_sac: tried_spot_m must be in [0, 1) m");
    const auto keepOutSquares = [&](const std::vector<ObjectXY>& spots, double half_m) {
      for (const ObjectXY& t : spots)
        shadows.push_back({t.x_m - half_m, t.x_m + half_m, t.y_m - half_m, t.y_m + half_m});
    };
    if (acting && tried_ && tried_m > 0) keepOutSquares(*tried_, tried_m);
    // The spots of the episode's failed relocations, in any state: a far-away move changes the
    // state but not what made the spot fail.
    const double failed_m = *failed_spot_m_;
    if (!(failed_m >= 0 && failed_m < 1))
      throw UserError("hybrid_sac: failed_spot_m must be in [0, 1) m");
    if (acting && failed_m > 0) keepOutSquares(failed_spots_, failed_m);
    // The target's way in (snap_target_way_m > 0): a relocated obstacle is not set down in front of
    // the target, within snap_target_way_m of its line along x, where it would block it again.
    const double way = *snap_target_way_m_;
    if (!(way >= 0 && way < 1))
      throw UserError("hybrid_sac: snap_target_way_m must be in [0, 1) m");
    if (acting && way > 0)
      shadows.push_back({board.x_min_m - 1, obs.positions[0].x_m + obs.object_radius_m,
                         obs.positions[0].y_m - way, obs.positions[0].y_m + way});
    // No spot clears every box: the act-only ones go first (explore has none), then the strips.
    std::optional<ObjectXY> spot = nearestClearSpot(others, wanted, keep_out, board, shadows);
    if (!spot && shadows.size() > way_in_strips && way_in_strips > 0) {
      shadows.resize(way_in_strips);
      spot = nearestClearSpot(others, wanted, keep_out, board, shadows);
    }
    if (!spot && !shadows.empty()) spot = nearestClearSpot(others, wanted, keep_out, board);
    if (!spot) return a;
    const std::array<double, 2> from = a.place;
    a.place = {toUnit(spot->x_m, obs.place_x_min_m, obs.place_x_max_m),
               toUnit(spot->y_m, obs.place_y_min_m, obs.place_y_max_m)};
    if (a.place != from) snap_ = Snap{from, a.place};
    return a;
  }

  // act's action, from the plain copy of the actor (refreshed after every change of weights):
  // the same distribution as policyAction.
  // With `excluded`, the argmax skips those objects.
  Action plainAction(const std::vector<float>& state, bool sample,
                     const std::vector<int>* excluded = nullptr) {
    if (plain_stale_) refreshPlain();
    plainHeads(state);
    Action a;
    double c[kContinuous];
    if (sample) {
      plain_.log_std.apply(h_, &log_std_);
      const float top = *std::max_element(logits_.begin(), logits_.end());
      probs_.resize(logits_.size());
      for (size_t k = 0; k < logits_.size(); ++k) probs_[k] = std::exp(logits_[k] - top);
      a.object = learning::sampleCategorical(probs_.data(), num_objects_, act_rng_);
      float eps[kContinuous];
      learning::standardNormals(act_rng_, kContinuous, eps);
      for (int i = 0; i < kContinuous; ++i) {
        const double raw = std::tanh(static_cast<double>(log_std_[static_cast<size_t>(i)]));
        const double log_std =
            plain_.log_std_min + 0.5 * (plain_.log_std_max - plain_.log_std_min) * (raw + 1.0);
        c[i] = std::tanh(static_cast<double>(mean_[static_cast<size_t>(i)]) +
                         std::exp(log_std) * static_cast<double>(eps[i]));
      }
    } else {
      a.object = -1;  // the first maximum, as argmax
      for (int k = 0; k < num_objects_; ++k) {
        if (excluded && std::find(excluded->begin(), excluded->end(), k) != excluded->end())
          continue;
        if (a.object < 0 ||
            logits_[static_cast<size_t>(k)] > logits_[static_cast<size_t>(a.object)])
          a.object = k;
      }
      for (int i = 0; i < kContinuous; ++i)
        c[i] = std::tanh(static_cast<double>(mean_[static_cast<size_t>(i)]));
    }
    a.base = {c[0], c[1]};
    a.place = {c[2], c[3]};
    return a;
  }

  // The trunk and the logits and mean heads of the plain copy, into h_, logits_, mean_.
  void plainHeads(const std::vector<float>& state) {
    h_ = state;
    for (const PlainActor::Layer& l : plain_.trunk) {
      l.apply(h_, &tmp_);
      for (float& v : tmp_) v = v > 0 ? v : 0;  // ReLU
      h_.swap(tmp_);
    }
    plain_.logits.apply(h_, &logits_);
    plain_.mean.apply(h_, &mean_);
  }

  // Copies the weights for act, then checks an invariant on a probe state: the plain forward is
  // the actor's. Done at load, so the bench's first act pays nothing extra.
  void refreshPlain() {
    plain_ = PlainActor::from(*actor_, positiveInt(*hidden_layers_, "hidden_layers"), *log_std_min_,
                              *log_std_max_);
    plain_stale_ = false;
    std::vector<float> probe(static_cast<size_t>(2 * num_objects_));
    for (size_t k = 0; k < probe.size(); ++k) probe[k] = static_cast<float>(std::sin(1.0 + k));
    plainHeads(probe);
    torch::InferenceMode no_autograd;
    const Tensor s =
        torch::from_blob(probe.data(), {1, static_cast<int64_t>(probe.size())}, torch::kFloat32);
    const ActorImpl::Out out = actor_->forward(s);
    const Tensor logits = out.logits.contiguous(), mean = out.mean.contiguous();
    double worst = 0;
    for (int k = 0; k < num_objects_; ++k)
      worst = std::max(worst, std::abs(static_cast<double>(logits.data_ptr<float>()[k] -
                                                           logits_[static_cast<size_t>(k)])));
    for (int i = 0; i < kContinuous; ++i)
      worst = std::max(worst, std::abs(static_cast<double>(mean.data_ptr<float>()[i] -
                                                           mean_[static_cast<size_t>(i)])));
    if (!(worst < 1e-3))
      throw std::logic_error("hybrid_sac: the plain actor differs from LibTorch's by " +
                             std::to_string(worst) + " (a bug)");
  }

  // One action from the actor: sampled (exploring, or resampling after a failure) or the mode.
  Action policyAction(const std::vector<float>& state, bool sample, std::mt19937_64& rng) {
    torch::InferenceMode no_autograd;  // act never builds a graph
    const Tensor s = torch::from_blob(const_cast<float*>(state.data()),
                                      {1, static_cast<int64_t>(state.size())}, torch::kFloat32);
    const ActorImpl::Out out = actor_->forward(s);
    Action a;
    float c[kContinuous];
    if (sample) {
      const Tensor probs = torch::softmax(out.logits, -1).contiguous();
      a.object = learning::sampleCategorical(probs.data_ptr<float>(), num_objects_, rng);
      const Tensor eps = learning::standardNormal(1, kContinuous, rng);
      const Tensor act = torch::tanh(out.mean + torch::exp(out.log_std) * eps).contiguous();
      std::copy_n(act.data_ptr<float>(), kContinuous, c);
    } else {
      a.object = static_cast<int>(out.logits.argmax(-1).item<int64_t>());
      const Tensor act = torch::tanh(out.mean).contiguous();
      std::copy_n(act.data_ptr<float>(), kContinuous, c);
    }
    a.base = {static_cast<double>(c[0]), static_cast<double>(c[1])};
    a.place = {static_cast<double>(c[2]), static_cast<double>(c[3])};
    return a;
  }

  void update(int batch_size) {
    replay_.sample(batch_size, train_rng_, &batch_);
    const int64_t b = batch_size, sd = 2 * num_objects_;
    const Tensor s = torch::from_blob(batch_.state.data(), {b, sd}, torch::kFloat32);
    const Tensor s2 = torch::from_blob(batch_.next_state.data(), {b, sd}, torch::kFloat32);
    const Tensor a_c =
        torch::from_blob(batch_.continuous.data(), {b, kContinuous}, torch::kFloat32);
    const Tensor a_d = torch::from_blob(batch_.discrete.data(), {b, 1}, torch::kInt64);
    const Tensor r = torch::from_blob(batch_.reward.data(), {b}, torch::kFloat32);
    const Tensor done = torch::from_blob(batch_.terminal.data(), {b}, torch::kFloat32);
    const double alpha_d = std::exp(log_alpha_d_.item<double>());
    const double alpha_c = std::exp(log_alpha_c_.item<double>());

    // ---- critics: the soft Bellman target with the entropy bonus of Eq. (1) ----
    Tensor y;
    {
      torch::NoGradGuard no_grad;
      const ActorImpl::Out next = actor_->forward(s2);
      const Tensor log_pi_d = torch::log_softmax(next.logits, -1);  // [B, N]
      const learning::SquashedSample a2 = learning::squashedGaussian(
          next.mean, next.log_std, learning::standardNormal(b, kContinuous, train_rng_));
      const Tensor in2 = torch::cat({s2, a2.action}, 1);
      const Tensor q_next = torch::min(q1_target_->forward(in2), q2_target_->forward(in2));
      y = hybrid_sac::softTarget(r, done, *gamma_, log_pi_d, q_next, a2.log_prob, alpha_d, alpha_c);
    }
    const Tensor in = torch::cat({s, a_c}, 1);
    const Tensor q1 = q1_->forward(in).gather(1, a_d).squeeze(1);
    const Tensor q2 = q2_->forward(in).gather(1, a_d).squeeze(1);
    const Tensor critic_loss = F::mse_loss(q1, y) + F::mse_loss(q2, y);
    critic_opt_->zero_grad();
    critic_loss.backward();
    critic_opt_->step();

    // A run started from a model (--init-from) has fresh critics: for the first actor_delay updates
    // only they learn, on the model's own policy, before their gradients may move it.
    if (updates_ < static_cast<int64_t>(*actor_delay_)) {
      finishUpdate(critic_loss, 0.0);
      return;
    }

    // ---- actor: the exact expectation over a_d, a reparameterised a_c ----
    const ActorImpl::Out now = actor_->forward(s);
    const Tensor log_pi_d = torch::log_softmax(now.logits, -1);
    const Tensor pi_d = log_pi_d.exp().detach();
    const learning::SquashedSample a_new = learning::squashedGaussian(
        now.mean, now.log_std, learning::standardNormal(b, kContinuous, train_rng_));
    const Tensor in_new = torch::cat({s, a_new.action}, 1);
    const Tensor q_new = torch::min(q1_->forward(in_new), q2_->forward(in_new));  // [B, N]
    Tensor actor_loss = hybrid_sac::actorLoss(log_pi_d, q_new, a_new.log_prob, alpha_d, alpha_c);
    if (*anchor_kl_ > 0) {
      // Fine-tuning from an embedded model: the policy stays near the one it started from.
      Tensor log_pi0_d;
      ActorImpl::Out start;
      {
        torch::NoGradGuard no_grad;
        start = anchor_->forward(s);
        log_pi0_d = torch::log_softmax(start.logits, -1);
      }
      actor_loss =
          actor_loss + *anchor_kl_ * hybrid_sac::anchorKl(log_pi_d, log_pi0_d, now.mean,
                                                          now.log_std, start.mean, start.log_std)
                                         .mean();
    }
    actor_opt_->zero_grad();
    actor_loss.backward();
    actor_opt_->step();
    // The actor's backward also filled the critics' gradients; the next critic step zeroes them.

    // ---- temperatures, each toward its own target entropy ----
    const Tensor entropy_d = -(pi_d * log_pi_d).sum(-1).detach();  // [B]
    const Tensor entropy_c = -a_new.log_prob.detach();             // [B], one-sample estimate
    if (*autotune_alpha_d_ != 0) {
      const double target_d =
          hybrid_sac::discreteTargetEntropy(*target_entropy_d_ratio_, num_objects_);
      const Tensor loss = hybrid_sac::temperatureLoss(log_alpha_d_, entropy_d, target_d);
      alpha_d_opt_->zero_grad();
      loss.backward();
      alpha_d_opt_->step();
    }
    if (*autotune_alpha_c_ != 0) {
      const Tensor loss = hybrid_sac::temperatureLoss(log_alpha_c_, entropy_c, *target_entropy_c_);
      alpha_c_opt_->zero_grad();
      loss.backward();
      alpha_c_opt_->step();
    }

    plain_stale_ = true;
    finishUpdate(critic_loss, actor_loss.item<double>());
  }

  // Polyak-averages the target critics and records the update.
  void finishUpdate(const Tensor& critic_loss, double actor_loss) {
    learning::polyakUpdate(*q1_target_, *q1_, *tau_);
    learning::polyakUpdate(*q2_target_, *q2_, *tau_);
    ++updates_;
    last_.updated = true;
    last_.critic_loss = critic_loss.item<double>();
    last_.actor_loss = actor_loss;
    last_.alpha_d = std::exp(log_alpha_d_.item<double>());
    last_.alpha_c = std::exp(log_alpha_c_.item<double>());
  }

  // Settings (pointers into the parameter table, which declareParam keeps stable).
  double *hidden_units_, *hidden_layers_, *gamma_, *tau_, *lr_actor_, *lr_critic_, *lr_alpha_,
      *batch_size_, *replay_capacity_, *learning_starts_, *updates_per_step_, *actor_delay_,
      *alpha_d_init_, *alpha_c_init_, *autotune_alpha_d_, *autotune_alpha_c_,
      *target_entropy_d_ratio_, *target_entropy_c_, *log_std_min_, *log_std_max_, *anchor_kl_,
      *eval_mode_, *reach_first_, *min_move_m_, *base_on_rail_, *snap_spot_, *snap_gap_m_,
      *snap_approach_m_, *snap_wall_m_, *act_snap_wall_m_, *snap_target_way_m_, *tried_spot_m_,
      *failed_spot_m_, *obstacle_order_, *explore_act_rules_;

  int num_objects_ = 0;
  Actor actor_{nullptr};
  Actor anchor_{nullptr};  // anchor_kl's reference (startFrom), frozen
  learning::Mlp q1_{nullptr}, q2_{nullptr}, q1_target_{nullptr}, q2_target_{nullptr};
  Tensor log_alpha_d_, log_alpha_c_;
  std::unique_ptr<torch::optim::Adam> actor_opt_, critic_opt_, alpha_d_opt_, alpha_c_opt_;
  ReplayBuffer replay_;
  ReplayBatch batch_;
  std::mt19937_64 train_rng_, act_rng_;
  int64_t env_steps_ = 0, updates_ = 0;
  LearnStats last_;
  bool explore_by_act_ = false;  // explore_act_rules: this episode explores by act's rules
  std::vector<float> last_state_;
  std::map<std::vector<float>, std::vector<int>> chosen_in_;      // eval_mode 3: objects by state
  std::map<std::vector<float>, std::vector<ObjectXY>> tried_in_;  // eval_mode 3: spots by state
  std::vector<ObjectXY>* tried_ = nullptr;  // act's state's, while it snaps (else null)
  std::vector<ObjectXY> failed_spots_;      // the spots of the episode's failed relocations
  std::optional<ObjectXY> last_spot_;       // act's last relocation's spot, and its state
  std::vector<float> last_spot_state_;
  struct Snap {
    std::array<double, 2> from, to;  // the actor's spot and the snapped one, in [-1, 1]
  };
  std::optional<Snap> snap_;  // explore()'s last snap, until remember() stores the step
  PlainActor plain_;
  bool plain_stale_ = true;
  std::vector<float> h_, tmp_, logits_, mean_, log_std_, probs_;  // act's buffers, reused
  std::vector<int> skipped_;           // act's objects the argmax skips (view indices)
  std::vector<int> ranked_;            // choose()'s candidates, by logit
  std::vector<int> view_, next_view_;  // viewOf's orders (view -> observation index): act's, next's
  std::vector<float> view_state_, next_state_;  // viewOf's reordered states
};

}  // namespace

ORTAMP_REGISTER_AGENT(HybridSac, "hybrid_sac",
                      "hybrid SAC, the paper's method (learned; loads results/models)");

}  // namespace ortamp
