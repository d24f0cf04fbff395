#include "agents/object_sac/networks.h"

#include <cmath>

#include "sim/common/errors.h"

namespace ortamp::object_sac {

using torch::Tensor;
namespace nn = torch::nn;

SelfAttentionImpl::SelfAttentionImpl(int width, int heads) : heads_(heads) {
  if (heads < 1 || width % heads != 0)
    throw UserError("hybrid_sac_oc: width " + std::to_string(width) +
                    " is not a multiple of heads " + std::to_string(heads));
  q_ = register_module("q", nn::Linear(width, width));
  k_ = register_module("k", nn::Linear(width, width));
  v_ = register_module("v", nn::Linear(width, width));
  out_ = register_module("out", nn::Linear(width, width));
}

Tensor SelfAttentionImpl::forward(const Tensor& h, const Tensor& absent) {
  const int64_t b = h.size(0), m = h.size(1), w = h.size(2), d = w / heads_;
  // [B, M, W] -> [B, heads, M, d]
  const auto split = [&](const Tensor& x) { return x.view({b, m, heads_, d}).transpose(1, 2); };
  const Tensor q = split(q_(h)), k = split(k_(h)), v = split(v_(h));
  Tensor scores = torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(static_cast<double>(d));
  // An absent object is no key: its column gets -inf before the softmax (row 0, the target, is
  // always present, so no row is all -inf).
  scores = scores.masked_fill(absent.view({b, 1, 1, m}), -std::numeric_limits<float>::infinity());
  const Tensor mixed = torch::matmul(torch::softmax(scores, -1), v);  // [B, heads, M, d]
  return out_(mixed.transpose(1, 2).contiguous().view({b, m, w}));
}

SetEncoderImpl::SetEncoderImpl(const NetworkShape& s) {
  in1_ = register_module("in1", nn::Linear(s.features, s.width));
  in2_ = register_module("in2", nn::Linear(s.width, s.width));
  for (int i = 0; i < s.blocks; ++i) {
    const std::string n = std::to_string(i);
    norm1_.push_back(register_module("norm1_" + n, nn::LayerNorm(nn::LayerNormOptions({s.width}))));
    attention_.push_back(register_module("attention" + n, SelfAttention(s.width, s.heads)));
    norm2_.push_back(register_module("norm2_" + n, nn::LayerNorm(nn::LayerNormOptions({s.width}))));
    ff1_.push_back(register_module("ff1_" + n, nn::Linear(s.width, 2 * s.width)));
    ff2_.push_back(register_module("ff2_" + n, nn::Linear(2 * s.width, s.width)));
  }
}

Encoded SetEncoderImpl::forward(const Tensor& rows, const Tensor& absent) {
  Tensor h = in2_(torch::relu(in1_(rows)));
  for (size_t i = 0; i < attention_.size(); ++i) {
    h = h + attention_[i](norm1_[i](h), absent);
    h = h + ff2_[i](torch::relu(ff1_[i](norm2_[i](h))));
  }
  // Padded rows never reach a present one (they are no keys); zero them so nothing downstream
  // (the context, a head) sees their values.
  const Tensor present = (~absent).unsqueeze(-1).to(h.dtype());
  h = h * present;
  Encoded e;
  e.context = h.sum(1) / present.sum(1);
  e.h = h;
  e.target = h.select(1, 0);
  return e;
}

Tensor objectContext(const Encoded& e) {
  const int64_t m = e.h.size(1);
  return torch::cat(
      {e.h, e.context.unsqueeze(1).expand({-1, m, -1}), e.target.unsqueeze(1).expand({-1, m, -1})},
      -1);
}

ActorImpl::ActorImpl(const NetworkShape& s, double log_std_min, double log_std_max)
    : log_std_min_(log_std_min), log_std_max_(log_std_max) {
  encoder_ = register_module("encoder", SetEncoder(s));
  logit_ = register_module("logit", learning::Mlp(3 * s.width, s.head_hidden, 1, 1));
  gaussian_ =
      register_module("gaussian", learning::Mlp(3 * s.width, s.head_hidden, 1, 2 * kContinuous));
}

ActorOut ActorImpl::forward(const Tensor& rows, const Tensor& absent) {
  const Tensor x = objectContext(encoder_(rows, absent));
  ActorOut out;
  out.logits = logit_(x).squeeze(-1).masked_fill(absent, -1e9);
  const Tensor g = gaussian_(x);
  out.mean = g.narrow(-1, 0, kContinuous);
  // The log-std squashed into its bounds (smooth, as CleanRL's SAC does).
  out.log_std = log_std_min_ + 0.5 * (log_std_max_ - log_std_min_) *
                                   (torch::tanh(g.narrow(-1, kContinuous, kContinuous)) + 1);
  return out;
}

CriticImpl::CriticImpl(const NetworkShape& s) {
  encoder_ = register_module("encoder", SetEncoder(s));
  q_ = register_module("q", learning::Mlp(3 * s.width + kContinuous, s.head_hidden, 2, 1));
}

Tensor CriticImpl::encode(const Tensor& rows, const Tensor& absent) {
  return objectContext(encoder_(rows, absent));
}

Tensor CriticImpl::head(const Tensor& context, const Tensor& action) {
  return q_(torch::cat({context, action}, -1)).squeeze(-1);
}

Tensor CriticImpl::forward(const Tensor& rows, const Tensor& absent, const Tensor& action) {
  return head(encode(rows, absent), action);
}

Tensor CriticImpl::chosen(const Tensor& rows, const Tensor& absent, const Tensor& choice,
                          const Tensor& action) {
  const Tensor x = objectContext(encoder_(rows, absent));  // [B, M, 3W]
  const Tensor row = x.gather(1, choice.unsqueeze(-1).expand({-1, 1, x.size(2)})).squeeze(1);
  return q_(torch::cat({row, action}, -1)).squeeze(-1);
}

Board boardOf(const Tensor& flat, int max_objects, int features) {
  Board b;
  const int64_t batch = flat.size(0);
  b.count = flat.select(1, 0);
  b.rows = flat.narrow(1, 1, static_cast<int64_t>(max_objects) * features)
               .view({batch, max_objects, features});
  const Tensor index = torch::arange(max_objects, torch::kFloat).unsqueeze(0);  // [1, M]
  b.absent = index >= b.count.unsqueeze(1);
  return b;
}

Board trimmed(const Board& b) {
  const int64_t m = static_cast<int64_t>(b.count.max().item<float>());
  Board t;
  t.count = b.count;
  t.rows = b.rows.narrow(1, 0, m);
  t.absent = b.absent.narrow(1, 0, m);
  return t;
}

}  // namespace ortamp::object_sac
