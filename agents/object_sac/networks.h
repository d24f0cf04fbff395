// The object-centric networks of hybrid SAC (agents/object_sac/): actor and critics read the board
// as a set of object rows (object_features.h), through shared weights and self-attention, so no
// weight depends on N and permuting the objects permutes the outputs (equivariance).
//
//   SetEncoder  rows [B, M, F] and the absent-object mask [B, M] -> h [B, M, W]: a per-object MLP,
//               then `blocks` self-attention blocks (pre-norm, residual), absent objects never
//               attended to; and the context c [B, W], the mean of h over present objects.
//   Actor       pi_d(a_d | s): one logit per object from [h_i, c, h_target];
//               pi_c(a_c | s, a_d): for every object k the Gaussian (mean, log_std) of a_c when k
//               is the one chosen, from [h_k, c, h_target] (Eq. (1)'s pi(a^c | s, a^d)).
//   Critic      Q(s, a_d = k, a_c) for every object k at once, given one a_c per object.
//
// Only the learned agents' sources include this header (LibTorch).
#pragma once

#include <torch/torch.h>

#include "agents/learning/torch_support.h"
#include "agents/object_sac/dimensions.h"

namespace ortamp::object_sac {

struct NetworkShape {
  int features = 6;
  int width = 64;         // W
  int blocks = 2;         // self-attention blocks
  int heads = 4;          // W must be a multiple
  int head_hidden = 128;  // hidden width of the per-object output MLPs
};

// Multi-head self-attention over the objects, absent ones masked out as keys.
class SelfAttentionImpl : public torch::nn::Module {
 public:
  SelfAttentionImpl(int width, int heads);
  // h: [B, M, W]; absent: [B, M] bool. Returns [B, M, W].
  torch::Tensor forward(const torch::Tensor& h, const torch::Tensor& absent);

 private:
  int heads_;
  torch::nn::Linear q_{nullptr}, k_{nullptr}, v_{nullptr}, out_{nullptr};
};
TORCH_MODULE(SelfAttention);

struct Encoded {
  torch::Tensor h;        // [B, M, W]
  torch::Tensor context;  // [B, W]
  torch::Tensor target;   // [B, W]: h of row 0
};

class SetEncoderImpl : public torch::nn::Module {
 public:
  explicit SetEncoderImpl(const NetworkShape& shape);
  Encoded forward(const torch::Tensor& rows, const torch::Tensor& absent);

 private:
  torch::nn::Linear in1_{nullptr}, in2_{nullptr};
  std::vector<torch::nn::LayerNorm> norm1_, norm2_;
  std::vector<SelfAttention> attention_;
  std::vector<torch::nn::Linear> ff1_, ff2_;
};
TORCH_MODULE(SetEncoder);

// Per object, [h_i, c, h_target] broadcast: [B, M, 3W].
torch::Tensor objectContext(const Encoded& e);

struct ActorOut {
  torch::Tensor logits;   // [B, M], absent objects at -1e9 (probability 0)
  torch::Tensor mean;     // [B, M, 4]: a_c's pre-tanh mean if object k is chosen
  torch::Tensor log_std;  // [B, M, 4], within [log_std_min, log_std_max]
};

class ActorImpl : public torch::nn::Module {
 public:
  ActorImpl(const NetworkShape& shape, double log_std_min, double log_std_max);
  ActorOut forward(const torch::Tensor& rows, const torch::Tensor& absent);

 private:
  double log_std_min_, log_std_max_;
  SetEncoder encoder_{nullptr};
  learning::Mlp logit_{nullptr}, gaussian_{nullptr};
};
TORCH_MODULE(Actor);

class CriticImpl : public torch::nn::Module {
 public:
  explicit CriticImpl(const NetworkShape& shape);
  // action: [B, M, 4], the a_c to score for each object. Returns Q [B, M].
  torch::Tensor forward(const torch::Tensor& rows, const torch::Tensor& absent,
                        const torch::Tensor& action);
  // The per-object context [B, M, 3W] the output head reads, and the head on it: forward is
  // head(encode(rows, absent), action). The actor's loss needs Q's gradient in the action only,
  // so it encodes without gradients.
  torch::Tensor encode(const torch::Tensor& rows, const torch::Tensor& absent);
  torch::Tensor head(const torch::Tensor& context, const torch::Tensor& action);
  // Q(s, a_d, a_c) of one object per state: choice [B, 1] (int64), action [B, 4]. Returns [B].
  // The same values as forward's at those rows, with the output head run on them alone.
  torch::Tensor chosen(const torch::Tensor& rows, const torch::Tensor& absent,
                       const torch::Tensor& choice, const torch::Tensor& action);

 private:
  SetEncoder encoder_{nullptr};
  learning::Mlp q_{nullptr};
};
TORCH_MODULE(Critic);

// The replay's flat states [B, 1 + M F] as rows [B, M, F] and the absent mask [B, M].
struct Board {
  torch::Tensor rows, absent, count;  // count: [B] float, the objects present
};
Board boardOf(const torch::Tensor& flat_states, int max_objects, int features);
// The same board cut to as many rows as its largest state has objects.
Board trimmed(const Board& board);

}  // namespace ortamp::object_sac
