// `dore`: DORE (Cheong et al. 2021), the learned planner the paper positions hybrid SAC against:
// the continuous "where to relocate" becomes the cells of a grid map, and two deep Q-networks
// decide in sequence, first which object to move (the target's cell: grasp it), then the cell it
// goes to. Only DORE's public abstract is available; where it leaves a choice open, the choice
// made here, from the abstract and the paper's description (Sec. 2), is:
//   - Grid (agents/dore_grid.h): square cells of `cell_m` over the placement range, by default
//     0.08 m, a cylinder's diameter plus its clearance (4 x 9 cells on the default scene; 0.04 m
//     gives 8 x 18).
//   - State: the grid map itself, an occupancy image: channel 0 the obstacles, 1 the target, and
//     for the second network 2 the object chosen (a 1 in the cell of each centre); then two
//     offset channels (where in its cell each object's centre lies: whether the fingers fit
//     beside a neighbour turns on a centimetre, and a cell is 8) and two coordinate channels
//     (CoordConv: what the nominal base reaches depends on where a cell is, which a convolution
//     alone cannot tell). agents/dore_grid.h has the layout.
//   - Network 1 ("which object"): one Q-value per cell, masked to cells holding an object; the
//     target's cell means a_d = 0 (grasp the target), another the relocation of the object there.
//     Network 2 ("where"): one Q-value per cell, masked to cells whose centre is inside the
//     placement range, clear of every other object by 2 r + placement_gap_m, and not where the
//     object already stands (at act, with place_in_cell, also cells with room off the centre:
//     see Evaluation below). The gap is 0.03 m by default: the open fingers need about 21-24 mm
//     beside a neighbour, and with 0.01 m most failed placements were the retreat hitting one.
//     Nor, unless no other cell is free, in the target's way in: in front of the target and less
//     than corridor_m (0.11 m: the open gripper's half-width, 0.06 m, plus a radius and a margin)
//     from its line along x. Greedy placements went to the front row, where a cell in the
//     target's way puts the obstacle straight back (docs/experiments.md).
//   - Networks: small and fully convolutional (3x3 conv, 3x3 conv, a global summary of mean and
//     max over the cells fed back to every cell, two 1x1 convs), so the weights do not depend on
//     the grid size and the same design runs at both resolutions.
//   - Learning: Double DQN with the environment's rewards (the paper's), one target for both
//     networks, since a relocation's value is the return of the whole action:
//        y = r + gamma (1 - done) Q̄1(s', argmax_{valid c} Q1(s', c))
//     Q1(s, c1) and Q2(s, c1, c2) regress to y (Huber loss); target networks are hard copies every
//     target_update_steps updates; epsilon-greedy over the valid cells, linear from eps_start to
//     eps_end over eps_decay_steps environment steps (uniform before learning_starts).
//   - Curriculum: the weights do not depend on N, so `ortamp train --init-from` starts a run for
//     one N from a model of another. The shipped N = 10 and N = 15 models are the N = 5 one as it
//     is (`--steps 0`, scripts/train_models.sh), which did better than every fine-tuning tried.
//   - Base: DORE plans no base motion; the base stays at its nominal pose for every grasp and
//     placement (a_c1 = the nominal x for both).
// Evaluation (act): greedy. A failed step leaves the state unchanged, so the failed choice is
// masked (the next best is tried instead of repeating it until M_a). With mask_revisits = 1 (the
// default) so is every choice made in a state met earlier in the episode: a greedy policy that
// moves obstacles around in a cycle (every step a success) would otherwise repeat it until M_a.
// With place_in_cell = 1 (the default) a cell whose centre is not clear but which has room takes
// the object at its clear point nearest the centre (dore::placementSpot): at N = 15 few centres
// are clear, every relocation was masked and the target was tried again until M_a.
// The defaults live in agents/dore.json; `--param` overrides any of them.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "agents/dore_grid.h"
#include "agents/learning/hyperparameters.h"
#include "agents/learning/learning_agent.h"
#include "agents/learning/plain_forward.h"
#include "agents/learning/replay_buffer.h"
#include "agents/learning/torch_support.h"
#include "sim/common/errors.h"
#include "sim/common/random.h"
#include "sim/task/observation_view.h"

namespace ortamp {
namespace {

using torch::Tensor;
namespace nn = torch::nn;
namespace F = torch::nn::functional;

constexpr const char* kAgentName = "dore";

// Q-values per cell from an occupancy image [B, C, rows, cols] -> [B, rows * cols].
class GridQNetImpl : public nn::Module {
 public:
  GridQNetImpl(int64_t in_channels, int64_t channels) {
    conv1_ = register_module("conv1",
                             nn::Conv2d(nn::Conv2dOptions(in_channels, channels, 3).padding(1)));
    conv2_ =
        register_module("conv2", nn::Conv2d(nn::Conv2dOptions(channels, channels, 3).padding(1)));
    global_ = register_module("summary", nn::Linear(2 * channels, channels));
    head1_ = register_module("head1", nn::Conv2d(nn::Conv2dOptions(2 * channels, channels, 1)));
    head2_ = register_module("head2", nn::Conv2d(nn::Conv2dOptions(channels, 1, 1)));
  }

  Tensor forward(const Tensor& image) {
    const Tensor h = torch::relu(conv2_->forward(torch::relu(conv1_->forward(image))));
    // The whole board in a few numbers, so a cell's value can depend on what blocks the target
    // far from it (two 3x3 convolutions alone see 5 x 5 cells).
    const Tensor flat = h.flatten(2);
    const Tensor summary =
        torch::relu(global_->forward(torch::cat({flat.mean(2), std::get<0>(flat.max(2))}, 1)));
    const Tensor everywhere = summary.unsqueeze(2).unsqueeze(3).expand_as(h);
    return head2_->forward(torch::relu(head1_->forward(torch::cat({h, everywhere}, 1)))).flatten(1);
  }

 private:
  nn::Conv2d conv1_{nullptr}, conv2_{nullptr}, head1_{nullptr}, head2_{nullptr};
  nn::Linear global_{nullptr};
};
TORCH_MODULE(GridQNet);

// GridQNet's forward without LibTorch, for act: on a 4 x 9 grid LibTorch's per-call overhead was
// most of act's time. Cells are stored cell-major (all channels of one cell together) and each
// weight transposed, so every layer adds one input's weight column to all outputs of a cell
// (learning::addInputColumns). The sums run in another order than LibTorch's convolutions, so
// the values agree to rounding (checked at every copy, and tests/test_dore.cc), not bit for bit.
class PlainGridQNet {
 public:
  static PlainGridQNet from(GridQNet& net) {
    PlainGridQNet p;
    const auto params = net->named_parameters();
    const auto param = [&](const std::string& name) { return learning::floatsOf(params[name]); };
    // [out][in] (a Linear, or a 1 x 1 convolution) -> [in][out].
    const auto transposed = [&](const std::string& name) {
      return learning::floatsOf(params[name].flatten(1).t());
    };
    // [out][in][ky][kx] -> [ky][kx][in][out].
    const auto conv = [&](const std::string& name) {
      return Conv3x3(learning::floatsOf(params[name + ".weight"].permute({2, 3, 1, 0})),
                     param(name + ".bias"), static_cast<int>(params[name + ".weight"].size(1)));
    };
    p.channels_ = static_cast<int>(params["conv1.weight"].size(0));
    p.in_channels_ = static_cast<int>(params["conv1.weight"].size(1));
    p.conv1_ = conv("conv1");
    p.conv2_ = conv("conv2");
    p.summary_w_ = transposed("summary.weight");
    p.summary_b_ = param("summary.bias");
    p.head1_w_ = transposed("head1.weight");
    p.head1_b_ = param("head1.bias");
    p.head2_w_ = param("head2.weight");
    p.head2_b_ = param("head2.bias")[0];
    return p;
  }

  // The Q-value of each cell of an image laid out as LibTorch's [channels, rows, cols].
  void forward(const float* image, int rows, int cols, std::vector<float>* q) {
    const int cells = rows * cols, c = channels_;
    x_.resize(static_cast<size_t>(cells * in_channels_));
    for (int i = 0; i < in_channels_; ++i)
      for (int k = 0; k < cells; ++k)
        x_[static_cast<size_t>(k * in_channels_ + i)] = image[i * cells + k];
    conv1_.apply(x_, rows, cols, &h1_);
    conv2_.apply(h1_, rows, cols, &h2_);
    // The summary: mean and max of each channel over the cells, a linear layer, ReLU.
    std::vector<float> pooled(static_cast<size_t>(2 * c), 0.f);
    for (int o = 0; o < c; ++o) pooled[static_cast<size_t>(c + o)] = h2_[static_cast<size_t>(o)];
    for (int k = 0; k < cells; ++k)
      for (int o = 0; o < c; ++o) {
        const float v = h2_[static_cast<size_t>(k * c + o)];
        pooled[static_cast<size_t>(o)] += v;
        float& m = pooled[static_cast<size_t>(c + o)];
        m = v > m ? v : m;
      }
    for (int o = 0; o < c; ++o) pooled[static_cast<size_t>(o)] /= static_cast<float>(cells);
    std::vector<float> summary(summary_b_);
    learning::addInputColumns(summary_w_.data(), pooled.data(), 2 * c, c, summary.data());
    for (float& v : summary) v = v > 0 ? v : 0;
    // head1 on [h, summary] per cell: the summary's part is the same for every cell.
    std::vector<float> shared(head1_b_);
    learning::addInputColumns(&head1_w_[static_cast<size_t>(c * c)], summary.data(), c, c,
                              shared.data());
    q->resize(static_cast<size_t>(cells));
    std::vector<float> hidden(static_cast<size_t>(c));
    for (int k = 0; k < cells; ++k) {
      hidden = shared;
      learning::addInputColumns(head1_w_.data(), &h2_[static_cast<size_t>(k * c)], c, c,
                                hidden.data());
      float v = head2_b_;
      for (int o = 0; o < c; ++o)
        v += head2_w_[static_cast<size_t>(o)] * (hidden[o] > 0 ? hidden[o] : 0);
      (*q)[static_cast<size_t>(k)] = v;
    }
  }

 private:
  // A 3 x 3 convolution with padding 1 and a ReLU, on cell-major data; its weight laid out
  // [ky][kx][in][out].
  struct Conv3x3 {
    Conv3x3() = default;
    Conv3x3(std::vector<float> weight, std::vector<float> bias, int in)
        : in_(in),
          out_(static_cast<int>(bias.size())),
          bias_(std::move(bias)),
          wt_(std::move(weight)) {}
    void apply(const std::vector<float>& x, int rows, int cols, std::vector<float>* y) const {
      y->resize(static_cast<size_t>(rows * cols * out_));
      for (int r = 0; r < rows; ++r)
        for (int col = 0; col < cols; ++col) {
          float* acc = &(*y)[static_cast<size_t>((r * cols + col) * out_)];
          std::copy(bias_.begin(), bias_.end(), acc);
          for (int ky = 0; ky < 3; ++ky) {
            const int rr = r + ky - 1;
            if (rr < 0 || rr >= rows) continue;
            for (int kx = 0; kx < 3; ++kx) {
              const int cc = col + kx - 1;
              if (cc < 0 || cc >= cols) continue;
              learning::addInputColumns(&wt_[static_cast<size_t>((ky * 3 + kx) * in_ * out_)],
                                        &x[static_cast<size_t>((rr * cols + cc) * in_)], in_, out_,
                                        acc);
            }
          }
          for (int o = 0; o < out_; ++o) acc[o] = acc[o] > 0 ? acc[o] : 0;  // ReLU
        }
    }
    int in_ = 0, out_ = 0;
    std::vector<float> bias_, wt_;
  };

  int channels_ = 0, in_channels_ = 0;
  Conv3x3 conv1_, conv2_;
  std::vector<float> summary_w_, summary_b_, head1_w_, head1_b_, head2_w_;
  float head2_b_ = 0;
  std::vector<float> x_, h1_, h2_;
};

// One decision of the two networks: the cell of the object (c1, and its state index) and the
// cell it goes to (c2; -1 for the target's grasp).
struct Choice {
  int object_cell = -1;
  int object = 0;
  int place_cell = -1;
};

// The index of the largest value among the allowed entries (the first on ties), or -1.
int maskedArgmax(const float* values, const std::vector<char>& allowed) {
  int best = -1;
  for (size_t i = 0; i < allowed.size(); ++i)
    if (allowed[i] && (best < 0 || values[i] > values[static_cast<size_t>(best)]))
      best = static_cast<int>(i);
  return best;
}

int uniformAllowed(const std::vector<char>& allowed, std::mt19937_64& rng) {
  const auto count = static_cast<uint64_t>(std::count(allowed.begin(), allowed.end(), 1));
  if (count == 0) return -1;
  uint64_t k = rng() % count;
  for (size_t i = 0; i < allowed.size(); ++i)
    if (allowed[i] && k-- == 0) return static_cast<int>(i);
  return -1;
}

class Dore : public LearningAgent {
 public:
  Dore() {
    const std::string path = std::string(ORTAMP_AGENTS_DIR) + "/dore.json";
    const nlohmann::json file = learning::readHyperparameterFile(path);
    const auto value = [&](const char* key) { return learning::hyperparameter(file, path, key); };
#define ORTAMP_DORE_PARAM(name, doc) name##_ = &declareParam(#name, value(#name), doc)
    ORTAMP_DORE_PARAM(cell_m, "grid cell size (m); a model runs on the grid it learned");
    ORTAMP_DORE_PARAM(placement_gap_m, "free gap a placement cell keeps to the other objects (m)");
    ORTAMP_DORE_PARAM(corridor_m,
                      "placement cells stay this far to either side of the target's way in (m; "
                      "0: anywhere)");
    ORTAMP_DORE_PARAM(place_in_cell,
                      "act: 0 an object goes to its cell's centre; 1 to the clear spot nearest "
                      "the centre within the cell when the centre is not clear (training: 0)");
    ORTAMP_DORE_PARAM(conv_channels, "channels of each convolution of both Q-networks");
    ORTAMP_DORE_PARAM(gamma, "discount factor");
    ORTAMP_DORE_PARAM(lr, "Adam learning rate of both Q-networks");
    ORTAMP_DORE_PARAM(batch_size, "transitions per gradient step");
    ORTAMP_DORE_PARAM(replay_capacity, "transitions the replay buffer keeps");
    ORTAMP_DORE_PARAM(learning_starts, "uniform random steps before the first update");
    ORTAMP_DORE_PARAM(updates_per_step, "gradient steps per environment step");
    ORTAMP_DORE_PARAM(target_update_steps, "updates between hard copies to the target networks");
    ORTAMP_DORE_PARAM(eps_start, "epsilon of epsilon-greedy at the first learning step");
    ORTAMP_DORE_PARAM(eps_end, "epsilon after eps_decay_steps");
    ORTAMP_DORE_PARAM(eps_decay_steps, "environment steps over which epsilon falls linearly");
    ORTAMP_DORE_PARAM(mask_revisits,
                      "act: 1 masks the choices made in any state met before in the episode, 0 "
                      "only those made in an unchanged state (failed ones)");
#undef ORTAMP_DORE_PARAM
    learning::refuseUnknownKeys(*this, file, path);
    learning::useOneTorchThread();
  }

  std::string name() const override { return kAgentName; }
  int numObjects() const override { return num_objects_; }

  void reset(uint64_t /*seed*/) override {
    last_state_.clear();
    chosen_in_.clear();
  }

  // ---- acting ----

  Action act(const Observation& obs) override {
    dore::Grid g = gridFor(obs);
    const double rule = *mask_revisits_, in_cell = *place_in_cell_;
    if (rule != 0 && rule != 1) throw UserError("dore: mask_revisits must be 0 or 1");
    if (in_cell != 0 && in_cell != 1) throw UserError("dore: place_in_cell must be 0 or 1");
    // An evaluation rule, like mask_revisits: training keeps to cell centres.
    g.place_in_cell = in_cell == 1;
    // After a failed step the state is the one the failed choice was made in; after a cycle of
    // relocations it is one met earlier (mask_revisits = 1). Either way, mask what was chosen
    // there.
    if (rule == 0 && obs.state != last_state_) chosen_in_.clear();
    last_state_ = obs.state;
    std::vector<Choice>& tried = chosen_in_[obs.state];
    if (plain_stale_) refreshPlain();
    tried.push_back(choose(obs, g, 0.0, act_rng_, tried, true));
    return actionOf(obs, g, tried.back());
  }

  Action explore(const Observation& obs) override {
    const dore::Grid g = gridFor(obs);
    return actionOf(obs, g, choose(obs, g, epsilon(), train_rng_, {}, false));
  }

  // ---- learning ----

  void initialize(int num_objects, uint64_t seed) override {
    if (num_objects < 1) throw UserError("dore: N must be at least 1");
    torch::manual_seed(seed);  // the initial weights
    build(num_objects);
    replay_ = ReplayBuffer(positiveInt(*replay_capacity_, "replay_capacity"), 2 * num_objects, 2);
    train_rng_.seed(splitmix64(seed ^ 0x646f7265ULL));
    env_steps_ = updates_ = 0;
    last_ = LearnStats{};
  }

  // The networks are fully convolutional, so a model learned for one N starts another: the
  // curriculum of scripts/train_models.sh (N = 5, then 10 from it, 15 as 10 is). The grid
  // and the layer sizes must match; the optimizers, the replay and the schedule start afresh.
  void startFrom(const std::string& path) override {
    assert(num_objects_ > 0 && "startFrom follows initialize");
    torch::serialize::InputArchive a;
    learning::openArchive(a, path, {"model", kAgentName, 0});
    std::string text;
    learning::readOrFail(path, [&] { text = learning::readString(a, "params"); });
    learning::requireSameParams(text, path,
                                {{"cell_m", *cell_m_}, {"conv_channels", *conv_channels_}},
                                "grid and layer sizes");
    learning::loadModule(*q_object_, a, "q_object", path);
    learning::loadModule(*q_place_, a, "q_place", path);
    plain_stale_ = true;
    learning::hardUpdate(*q_object_target_, *q_object_);
    learning::hardUpdate(*q_place_target_, *q_place_);
  }

  void remember(const Observation& obs, const Action& a, double reward, const Observation& next,
                bool terminal) override {
    const dore::Grid g = gridFor(obs);
    grid_ = g;
    const int place = a.object == 0 ? -1 : g.cellOf(spotOf(obs, a.place[0], a.place[1]));
    // continuous: the placement cell and the object's state index (channel 2 of network 2).
    const float c[2] = {static_cast<float>(place), static_cast<float>(a.object)};
    replay_.add(obs.state, g.cellOf(obs.positions[static_cast<size_t>(a.object)]), c,
                static_cast<float>(reward), next.state, terminal);
    ++env_steps_;
  }

  LearnStats learn() override {
    const int batch = positiveInt(*batch_size_, "batch_size");
    if (env_steps_ < static_cast<int64_t>(*learning_starts_) || replay_.size() < batch ||
        grid_.cells() == 0)
      return current();
    for (int u = 0; u < positiveInt(*updates_per_step_, "updates_per_step"); ++u) update(batch);
    return last_;
  }

  LearnStats current() const override {
    LearnStats s = last_;
    s.updated = false;
    s.alpha_d = 0;
    s.alpha_c = epsilon();  // the exploration rate, in the log's alpha_c column
    return s;
  }

  // ---- files ----

  void save(const std::string& path) const override {
    requireNetworks("save");
    torch::serialize::OutputArchive a;
    learning::writeHeader(a, {"model", kAgentName, num_objects_});
    learning::writeString(a, "params", learning::paramsToJson(*this));
    learning::saveModule(*q_object_, a, "q_object");
    learning::saveModule(*q_place_, a, "q_place");
    learning::saveArchiveAtomically(a, path);
  }

  void load(const std::string& path) override {
    num_objects_ = 0;  // until the whole model is in, there is none to act with
    torch::serialize::InputArchive a;
    const learning::FileHeader h = learning::openArchive(a, path, {"model", kAgentName, 0});
    std::string params;
    learning::readOrFail(path, [&] { params = learning::readString(a, "params"); });
    // How to act and where in a cell to place are evaluation choices: the agent's default or
    // --param, not the file's.
    learning::paramsFromJson(*this, params, path, {"mask_revisits", "place_in_cell"});
    build(h.num_objects);
    num_objects_ = 0;
    learning::loadModule(*q_object_, a, "q_object", path);
    learning::loadModule(*q_place_, a, "q_place", path);
    refreshPlain();  // here, so the bench's first act pays nothing extra
    num_objects_ = h.num_objects;
  }

  void saveCheckpoint(const std::string& path, const std::string& loop_state) const override {
    requireNetworks("checkpoint");
    torch::serialize::OutputArchive a;
    learning::writeHeader(a, {"checkpoint", kAgentName, num_objects_});
    learning::writeString(a, "params", learning::paramsToJson(*this));
    learning::writeString(a, "loop", loop_state);
    learning::saveModule(*q_object_, a, "q_object");
    learning::saveModule(*q_place_, a, "q_place");
    learning::saveModule(*q_object_target_, a, "q_object_target");
    learning::saveModule(*q_place_target_, a, "q_place_target");
    learning::writeOptimizer(a, "q_object_opt", *object_opt_);
    learning::writeOptimizer(a, "q_place_opt", *place_opt_);
    learning::writeTrainingState(a, train_rng_, env_steps_, updates_, replay_);
    learning::saveArchiveAtomically(a, path);
  }

  std::string loadCheckpoint(const std::string& path) override {
    torch::serialize::InputArchive a;
    const learning::FileHeader h = learning::openArchive(a, path, {"checkpoint", kAgentName, 0});
    std::string params, loop;
    learning::readOrFail(path, [&] {
      params = learning::readString(a, "params");
      loop = learning::readString(a, "loop");
    });
    learning::paramsFromJson(*this, params, path, {}, learning::MissingParams::kRefuse);
    build(h.num_objects);
    num_objects_ = 0;  // set again once everything is read
    learning::loadModule(*q_object_, a, "q_object", path);
    learning::loadModule(*q_place_, a, "q_place", path);
    learning::loadModule(*q_object_target_, a, "q_object_target", path);
    learning::loadModule(*q_place_target_, a, "q_place_target", path);
    learning::readOrFail(path, [&] {
      learning::readOptimizer(a, "q_object_opt", object_opt_.get());
      learning::readOptimizer(a, "q_place_opt", place_opt_.get());
    });
    learning::readTrainingState(a, path, &train_rng_, &env_steps_, &updates_, &replay_);
    num_objects_ = h.num_objects;
    return loop;
  }

 private:
  static int positiveInt(double v, const char* what) {
    return learning::positiveInt(v, kAgentName, what);
  }

  void requireNetworks(const char* what) const {
    if (num_objects_ == 0)
      throw UserError(std::string("dore: nothing to ") + what + ": no model is loaded or trained");
  }

  // The grid of this observation, after checking that a model exists for its N and that the
  // cell size is the one the networks learned with.
  dore::Grid gridFor(const Observation& obs) const {
    if (num_objects_ == 0)
      throw UserError(
          "dore has no model: load one (ortamp bench loads results/models/dore/nNN/model.pt) or "
          "train one with ortamp train");
    if (static_cast<int>(obs.ids.size()) != num_objects_)
      throw UserError("dore: the model is for N = " + std::to_string(num_objects_) +
                      ", the episode has N = " + std::to_string(obs.ids.size()));
    if (*cell_m_ != model_cell_m_)
      throw UserError(
          "dore: the model learned on a grid of cell_m = " + nlohmann::json(model_cell_m_).dump() +
          " m, asked to run with cell_m = " + nlohmann::json(*cell_m_).dump() +
          " (train a model for that grid)");
    return dore::Grid::fromObservation(obs, *cell_m_, *placement_gap_m_, *corridor_m_);
  }

  double epsilon() const {
    if (env_steps_ < static_cast<int64_t>(*learning_starts_)) return 1.0;
    const double t =
        std::min(1.0, static_cast<double>(env_steps_ - static_cast<int64_t>(*learning_starts_)) /
                          std::max(1.0, *eps_decay_steps_));
    return *eps_start_ + t * (*eps_end_ - *eps_start_);
  }

  // Copies the weights for act, then checks an invariant on a probe image: the plain forward is
  // LibTorch's, to rounding.
  void refreshPlain() {
    plain_object_ = PlainGridQNet::from(q_object_);
    plain_place_ = PlainGridQNet::from(q_place_);
    plain_stale_ = false;
    const int rows = 4, cols = 9;
    for (const bool placement : {false, true}) {
      const int channels = dore::imageChannels(placement);
      std::vector<float> probe(static_cast<size_t>(channels * rows * cols));
      for (size_t k = 0; k < probe.size(); ++k)
        probe[k] = k % 3 == 0 ? 0.f : static_cast<float>(std::sin(1.0 + static_cast<double>(k)));
      std::vector<float> mine;
      (placement ? plain_place_ : plain_object_).forward(probe.data(), rows, cols, &mine);
      torch::InferenceMode no_autograd;
      const Tensor q =
          (placement ? q_place_ : q_object_)
              ->forward(torch::from_blob(probe.data(), {1, channels, rows, cols}, torch::kFloat32))
              .contiguous();
      double worst = 0, scale = 1;
      for (int k = 0; k < rows * cols; ++k) {
        const double theirs = static_cast<double>(q.data_ptr<float>()[k]);
        worst =
            std::max(worst, std::abs(theirs - static_cast<double>(mine[static_cast<size_t>(k)])));
        scale = std::max(scale, std::abs(theirs));
      }
      if (!(worst < 1e-4 * scale))
        throw std::logic_error("dore: the plain network differs from LibTorch's by " +
                               std::to_string(worst) + " (a bug)");
    }
  }

  // Q-values of one image through `net` (no graph), into `out`; with `plain`, through that copy
  // of it (act) instead of LibTorch (training).
  void qValues(GridQNet& net, PlainGridQNet* plain, const dore::Grid& g,
               const std::vector<ObjectXY>& objects, int chosen, std::vector<float>* out) {
    const int channels = dore::imageChannels(chosen >= 0);
    image_.resize(static_cast<size_t>(channels * g.cells()));
    dore::drawImage(g, objects, chosen, image_.data());
    if (plain) {
      plain->forward(image_.data(), g.rows, g.cols, out);
      return;
    }
    torch::InferenceMode no_autograd;
    const Tensor q = net->forward(torch::from_blob(image_.data(), {1, channels, g.rows, g.cols},
                                                   torch::kFloat32))
                         .contiguous();
    out->assign(q.data_ptr<float>(), q.data_ptr<float>() + g.cells());
  }

  // Network 1 then network 2, epsilon-greedy over the valid cells, skipping `tried` choices;
  // `plain`: through the plain copies of the networks (act).
  Choice choose(const Observation& obs, const dore::Grid& g, double eps, std::mt19937_64& rng,
                const std::vector<Choice>& tried, bool plain) {
    const std::vector<ObjectXY>& objects = obs.positions;
    std::vector<char> objects_ok = dore::objectMask(g, objects);
    for (const Choice& t : tried)
      if (t.place_cell < 0) objects_ok[static_cast<size_t>(t.object_cell)] = 0;
    const bool greedy1 = !(unitInterval(rng) < eps);
    if (greedy1) qValues(q_object_, plain ? &plain_object_ : nullptr, g, objects, -1, &q1_);
    while (true) {
      Choice c;
      c.object_cell =
          greedy1 ? maskedArgmax(q1_.data(), objects_ok) : uniformAllowed(objects_ok, rng);
      if (c.object_cell < 0) {  // everything tried: the target's grasp, which may pass now
        c.object_cell = g.cellOf(objects[0]);
        c.object = 0;
        return c;
      }
      c.object = dore::objectInCell(g, objects, c.object_cell);
      if (c.object == 0) return c;
      std::vector<char> places_ok = dore::placementMask(g, objects, c.object);
      for (const Choice& t : tried)
        if (t.object_cell == c.object_cell && t.place_cell >= 0)
          places_ok[static_cast<size_t>(t.place_cell)] = 0;
      const bool greedy2 = !(unitInterval(rng) < eps);
      // Network 2 only where it has a cell to choose (its forward pass is most of act's time).
      const bool any_place = std::find(places_ok.begin(), places_ok.end(), 1) != places_ok.end();
      if (greedy2 && any_place)
        qValues(q_place_, plain ? &plain_place_ : nullptr, g, objects, c.object, &q2_);
      c.place_cell = greedy2 ? maskedArgmax(q2_.data(), places_ok) : uniformAllowed(places_ok, rng);
      if (c.place_cell >= 0) return c;
      objects_ok[static_cast<size_t>(c.object_cell)] = 0;  // nowhere to put it: another object
    }
  }

  static Action actionOf(const Observation& obs, const dore::Grid& g, const Choice& c) {
    Action a;
    a.object = c.object;
    const double base = baseUnit(obs, obs.base_nominal_x_m);
    a.base = {base, base};
    if (c.place_cell >= 0) {
      const std::optional<ObjectXY> in_cell =
          dore::placementSpot(g, obs.positions, c.object, c.place_cell);
      assert(in_cell && "choose picks placement cells that have a spot");
      const ObjectXY spot = *in_cell;
      a.place = {toUnit(spot.x_m, obs.place_x_min_m, obs.place_x_max_m),
                 toUnit(spot.y_m, obs.place_y_min_m, obs.place_y_max_m)};
    }
    return a;
  }

  // Fresh networks and optimizers for N objects.
  void build(int num_objects) {
    plain_stale_ = true;
    const int channels = positiveInt(*conv_channels_, "conv_channels");
    if (!(*cell_m_ > 0)) throw UserError("dore: cell_m must be positive");
    num_objects_ = num_objects;
    model_cell_m_ = *cell_m_;
    const int in1 = dore::imageChannels(false), in2 = dore::imageChannels(true);
    q_object_ = GridQNet(in1, channels);
    q_place_ = GridQNet(in2, channels);
    q_object_target_ = GridQNet(in1, channels);
    q_place_target_ = GridQNet(in2, channels);
    learning::hardUpdate(*q_object_target_, *q_object_);
    learning::hardUpdate(*q_place_target_, *q_place_);
    for (auto& p : q_object_target_->parameters()) p.set_requires_grad(false);
    for (auto& p : q_place_target_->parameters()) p.set_requires_grad(false);
    object_opt_ = std::make_unique<torch::optim::Adam>(q_object_->parameters(),
                                                       torch::optim::AdamOptions(*lr_));
    place_opt_ = std::make_unique<torch::optim::Adam>(q_place_->parameters(),
                                                      torch::optim::AdamOptions(*lr_));
  }

  void update(int batch_size) {
    plain_stale_ = true;
    const dore::Grid& g = grid_;
    replay_.sample(batch_size, train_rng_, &batch_);
    const int64_t b = batch_size, plane = g.cells();
    const size_t sd = static_cast<size_t>(2 * num_objects_);
    const int64_t in1 = dore::imageChannels(false), in2 = dore::imageChannels(true);
    const size_t size1 = static_cast<size_t>(in1 * plane), size2 = static_cast<size_t>(in2 * plane);
    images_.assign(static_cast<size_t>(b) * size1, 0.0f);
    next_images_.assign(static_cast<size_t>(b) * size1, 0.0f);
    place_images_.assign(static_cast<size_t>(b) * size2, 0.0f);
    next_mask_.assign(static_cast<size_t>(b * plane), 0.0f);
    place_cells_.assign(static_cast<size_t>(b), 0);
    has_place_.assign(static_cast<size_t>(b), 0.0f);
    std::vector<float> state(sd), next(sd);
    for (int64_t i = 0; i < b; ++i) {
      const auto k = static_cast<size_t>(i);
      state.assign(batch_.state.begin() + static_cast<std::ptrdiff_t>(k * sd),
                   batch_.state.begin() + static_cast<std::ptrdiff_t>((k + 1) * sd));
      next.assign(batch_.next_state.begin() + static_cast<std::ptrdiff_t>(k * sd),
                  batch_.next_state.begin() + static_cast<std::ptrdiff_t>((k + 1) * sd));
      const std::vector<ObjectXY> objects = g.positions(state), objects2 = g.positions(next);
      dore::drawImage(g, objects, -1, images_.data() + k * size1);
      dore::drawImage(g, objects2, -1, next_images_.data() + k * size1);
      const std::vector<char> ok = dore::objectMask(g, objects2);
      for (int64_t c = 0; c < plane; ++c)
        next_mask_[k * static_cast<size_t>(plane) + static_cast<size_t>(c)] =
            ok[static_cast<size_t>(c)] ? 0.0f : -1e9f;
      const int place = static_cast<int>(batch_.continuous[2 * k]);
      const int chosen = static_cast<int>(batch_.continuous[2 * k + 1]);
      if (place >= 0) {
        place_cells_[k] = place;
        has_place_[k] = 1.0f;
        dore::drawImage(g, objects, chosen, place_images_.data() + k * size2);
      }
    }
    const auto image = [&](std::vector<float>& v, int64_t channels) {
      return torch::from_blob(v.data(), {b, channels, g.rows, g.cols}, torch::kFloat32);
    };
    const Tensor s = image(images_, in1), s2 = image(next_images_, in1),
                 sp = image(place_images_, in2);
    const Tensor c1 = torch::from_blob(batch_.discrete.data(), {b, 1}, torch::kInt64);
    const Tensor c2 = torch::from_blob(place_cells_.data(), {b, 1}, torch::kInt64);
    const Tensor has_place = torch::from_blob(has_place_.data(), {b}, torch::kFloat32);
    const Tensor r = torch::from_blob(batch_.reward.data(), {b}, torch::kFloat32);
    const Tensor done = torch::from_blob(batch_.terminal.data(), {b}, torch::kFloat32);

    // Double DQN: the online network picks the next object cell, the target network values it.
    Tensor y;
    {
      torch::NoGradGuard no_grad;
      const Tensor mask = torch::from_blob(next_mask_.data(), {b, plane}, torch::kFloat32);
      const Tensor best = (q_object_->forward(s2) + mask).argmax(1, true);
      const Tensor value = q_object_target_->forward(s2).gather(1, best).squeeze(1);
      y = r + *gamma_ * (1.0 - done) * value;
    }
    const Tensor q1 = q_object_->forward(s).gather(1, c1).squeeze(1);
    const Tensor object_loss = F::smooth_l1_loss(q1, y);
    object_opt_->zero_grad();
    object_loss.backward();
    object_opt_->step();

    // Network 2 learns from the relocations only (a target's grasp chose no cell).
    const Tensor q2 = q_place_->forward(sp).gather(1, c2).squeeze(1);
    const Tensor per =
        F::smooth_l1_loss(q2, y, F::SmoothL1LossFuncOptions().reduction(torch::kNone));
    const Tensor place_loss = (per * has_place).sum() / torch::clamp_min(has_place.sum(), 1.0);
    place_opt_->zero_grad();
    place_loss.backward();
    place_opt_->step();

    ++updates_;
    if (updates_ % positiveInt(*target_update_steps_, "target_update_steps") == 0) {
      learning::hardUpdate(*q_object_target_, *q_object_);
      learning::hardUpdate(*q_place_target_, *q_place_);
    }
    last_.updated = true;
    last_.critic_loss = object_loss.item<double>();  // the log's columns: network 1's loss,
    last_.actor_loss = place_loss.item<double>();    // then network 2's
    last_.alpha_d = 0;
    last_.alpha_c = epsilon();
  }

  double *cell_m_, *placement_gap_m_, *corridor_m_, *place_in_cell_, *conv_channels_, *gamma_, *lr_,
      *batch_size_, *replay_capacity_, *learning_starts_, *updates_per_step_, *target_update_steps_,
      *eps_start_, *eps_end_, *eps_decay_steps_, *mask_revisits_;

  int num_objects_ = 0;
  double model_cell_m_ = 0;
  GridQNet q_object_{nullptr}, q_place_{nullptr}, q_object_target_{nullptr},
      q_place_target_{nullptr};
  std::unique_ptr<torch::optim::Adam> object_opt_, place_opt_;
  ReplayBuffer replay_;
  ReplayBatch batch_;
  dore::Grid grid_;  // of the transitions in the replay (set by remember)
  std::mt19937_64 train_rng_, act_rng_;
  int64_t env_steps_ = 0, updates_ = 0;
  LearnStats last_;
  // act's memory within an episode: the state of the last act, and the choices made in each state
  // met (with mask_revisits = 0 only in the last one).
  std::vector<float> last_state_;
  std::map<std::vector<float>, std::vector<Choice>> chosen_in_;
  std::vector<float> image_, q1_, q2_;        // act's buffers, reused
  PlainGridQNet plain_object_, plain_place_;  // act's copies of q_object_ and q_place_
  bool plain_stale_ = true;                   // the networks changed since the copies were made
  std::vector<float> images_, next_images_, place_images_, next_mask_, has_place_;
  std::vector<int64_t> place_cells_;
};

}  // namespace

ORTAMP_REGISTER_AGENT(Dore, "dore",
                      "DORE: two DQNs on a grid map, base at its nominal pose (learned; loads "
                      "results/models)");

}  // namespace ortamp
