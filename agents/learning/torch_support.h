// LibTorch pieces the learned agents share: an MLP, the distributions LibTorch's C++ API lacks
// (Normal log-density, the tanh squashing correction, a categorical drawn with our own seeded
// generator), Polyak averaging, and archive files with a checked header, written atomically.
//
// Only the learned agents' sources include this header (a TU with torch/torch.h takes ~20 s to
// compile, and sim/, baselines/ and bench/ stay free of LibTorch).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "agents/learning/replay_buffer.h"

namespace ortamp::learning {

// Call before any torch work: one intra-op thread (a second one slowed a training step down on
// this 2-core machine; docs/experiments.md), and our runs repeat exactly only on one thread.
void useOneTorchThread();

// Linear layers with ReLU between them; the last layer is linear.
class MlpImpl : public torch::nn::Module {
 public:
  MlpImpl(int64_t inputs, int64_t hidden_units, int hidden_layers, int64_t outputs);
  torch::Tensor forward(torch::Tensor x);

 private:
  torch::nn::Sequential net_;
};
TORCH_MODULE(Mlp);

// log N(x; mean, exp(log_std)^2), elementwise.
torch::Tensor normalLogProb(const torch::Tensor& x, const torch::Tensor& mean,
                            const torch::Tensor& log_std);

// log |d tanh(u)/du| = log(1 - tanh(u)^2), elementwise, written as 2 (log 2 - u - softplus(-2u))
// so it stays finite where tanh(u) rounds to +-1.
torch::Tensor tanhLogDetJacobian(const torch::Tensor& u);

// a = tanh(mean + exp(log_std) * eps) (the reparameterisation: gradients flow to mean and
// log_std), and log pi(a) = sum over the last axis of [log N(u) - log(1 - tanh(u)^2)].
struct SquashedSample {
  torch::Tensor action;    // [B, C], in (-1, 1)
  torch::Tensor log_prob;  // [B]
};
SquashedSample squashedGaussian(const torch::Tensor& mean, const torch::Tensor& log_std,
                                const torch::Tensor& eps);

// Standard normal noise from our own generator (Box-Muller on the portable uniform draws of
// sim/common/random.h), so a seeded run is the same on any platform and resumes exactly.
torch::Tensor standardNormal(int64_t rows, int64_t cols, std::mt19937_64& rng);
// The same draws into a plain array (act's path, no tensor).
void standardNormals(std::mt19937_64& rng, int count, float* out);

// A draw from the categorical distribution with the given probabilities (inverse CDF).
int sampleCategorical(const float* probs, int n, std::mt19937_64& rng);

// target <- tau * source + (1 - tau) * target, parameter by parameter.
void polyakUpdate(torch::nn::Module& target, const torch::nn::Module& source, double tau);
// target <- source, parameter by parameter.
void hardUpdate(torch::nn::Module& target, const torch::nn::Module& source);

// ---- files ----
// A file is one line "ortamp-learned-1 <bytes> <fnv1a64 hex>" and then LibTorch's archive (a
// zip) of that many bytes, so a file cut short or with a changed byte is refused before LibTorch
// reads it. The archive starts with a header: its kind ("model" or "checkpoint"), the agent and
// N. Readers check it and throw UserError naming the file and what does not match.
struct FileHeader {
  std::string kind;
  std::string agent;
  int num_objects = 0;
};
void writeHeader(torch::serialize::OutputArchive& archive, const FileHeader& header);
// Opens `path` (UserError if missing, truncated or not one of our files) and checks the header:
// `expect.num_objects` 0 accepts any N. Returns the header read.
FileHeader openArchive(torch::serialize::InputArchive& archive, const std::string& path,
                       const FileHeader& expect);
// As openArchive for a reader that takes a model or a checkpoint: `expect.kind` is not checked
// (the header says which it is).
FileHeader openArchiveOfAnyKind(torch::serialize::InputArchive& archive, const std::string& path,
                                const FileHeader& expect);
// Writes the line and the archive to a temp file beside `path`, then renames it over `path`.
void saveArchiveAtomically(torch::serialize::OutputArchive& archive, const std::string& path);

void writeString(torch::serialize::OutputArchive& a, const std::string& key, const std::string& s);
std::string readString(torch::serialize::InputArchive& a, const std::string& key);
void writeFloats(torch::serialize::OutputArchive& a, const std::string& key,
                 const std::vector<float>& v);
std::vector<float> readFloats(torch::serialize::InputArchive& a, const std::string& key);
void writeInts(torch::serialize::OutputArchive& a, const std::string& key,
               const std::vector<int64_t>& v);
std::vector<int64_t> readInts(torch::serialize::InputArchive& a, const std::string& key);
// A generator's full state (its text form), so a resumed run draws the same numbers.
void writeRng(torch::serialize::OutputArchive& a, const std::string& key, const std::mt19937_64& r);
void readRng(torch::serialize::InputArchive& a, const std::string& key, std::mt19937_64* r);

// A module's parameters as a nested archive under `key`, and back. Loading refuses (UserError
// naming `path`) a missing key and tensors of other shapes, which would silently reshape ours.
void saveModule(const torch::nn::Module& m, torch::serialize::OutputArchive& archive,
                const std::string& key);
void loadModule(torch::nn::Module& m, torch::serialize::InputArchive& archive,
                const std::string& key, const std::string& path);

// A replay buffer's whole ring under keys "replay_*", and back (UserError naming `path` for
// arrays that do not fit together: a damaged checkpoint).
void writeReplay(torch::serialize::OutputArchive& a, const ReplayBuffer& replay);
void readReplay(torch::serialize::InputArchive& a, const std::string& path, ReplayBuffer* replay);

// An optimizer's state (Adam's moments and step counts) as a nested archive under `key`, and back
// (inside readOrFail: a missing key is a damaged file).
void writeOptimizer(torch::serialize::OutputArchive& a, const std::string& key,
                    const torch::optim::Optimizer& optimizer);
void readOptimizer(torch::serialize::InputArchive& a, const std::string& key,
                   torch::optim::Optimizer* optimizer);

// What every learned agent's checkpoint holds beside its networks and optimizers: the training
// generator, the environment-step and update counters and the replay buffer. Reading throws
// UserError naming `path` for a damaged file.
void writeTrainingState(torch::serialize::OutputArchive& a, const std::mt19937_64& rng,
                        int64_t env_steps, int64_t updates, const ReplayBuffer& replay);
void readTrainingState(torch::serialize::InputArchive& a, const std::string& path,
                       std::mt19937_64* rng, int64_t* env_steps, int64_t* updates,
                       ReplayBuffer* replay);

// What both hybrid SAC agents' checkpoints hold beside the actor, under the same keys: the twin
// critics and their targets, the two log-temperatures and the four optimizers. Pointers into the
// agent's own members (readSacParts writes through them; writeSacParts only reads).
struct SacParts {
  torch::nn::Module *q1, *q2, *q1_target, *q2_target;
  const torch::Tensor *log_alpha_d, *log_alpha_c;  // read into with copy_ (a const method)
  torch::optim::Optimizer *actor_opt, *critic_opt, *alpha_d_opt, *alpha_c_opt;
};
void writeSacParts(torch::serialize::OutputArchive& a, const SacParts& parts);
// UserError naming `path` for a missing key or a tensor of another shape.
void readSacParts(torch::serialize::InputArchive& a, const std::string& path,
                  const SacParts& parts);

// Runs `read` on an open archive; a missing key or a tensor of the wrong shape (a damaged file or
// one of another architecture) becomes a UserError naming `path`.
template <typename F>
void readOrFail(const std::string& path, F&& read);
void failRead(const std::string& path, const std::string& what);

template <typename F>
void readOrFail(const std::string& path, F&& read) {
  try {
    read();
  } catch (const c10::Error& e) {
    failRead(path, e.what_without_backtrace());
  }
}

}  // namespace ortamp::learning
