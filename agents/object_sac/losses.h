// The losses of the object-centric hybrid SAC, as pure functions of tensors, so each is tested
// against hand-computed values. B transitions, M object rows (absent ones with pi_d = 0).
//
// The continuous policy depends on the chosen object, pi_c(a_c | s, a_d), so Eq. (1)'s joint
// entropy keeps its full form:
//   H(pi(.|s)) = sum_k pi_d(k|s) ( -log pi_d(k|s) + H(pi_c(.|s, k)) ),
// estimated with one reparameterised sample a_k ~ pi_c(.|s, k) per object k. Every loss below
// takes the expectation over a_d exactly (a sum weighted by pi_d) and over a_c by that sample.
//
// Only the learned agents include this header (LibTorch).
#pragma once

#include <torch/torch.h>

namespace ortamp::object_sac {

// The soft value of a state under Eq. (1), per transition:
//   V(s) = sum_k pi_d(k|s) ( Q(s, k, a_k) - alpha_d log pi_d(k|s) - alpha_c log pi_c(a_k|s, k) )
// log_pi_d, q, log_pi_c: [B, M] (q: the min of the twin critics). Returns [B].
torch::Tensor softValue(const torch::Tensor& log_pi_d, const torch::Tensor& q,
                        const torch::Tensor& log_pi_c, double alpha_d, double alpha_c);

// The critics' target, y = r + gamma (1 - done) V(s') with V of the target critics. Returns [B].
torch::Tensor softTarget(const torch::Tensor& reward, const torch::Tensor& done, double gamma,
                         const torch::Tensor& next_value);

// The actor's loss, -E_s[V(s)] with Q of the critics (their gradient stops at the action):
//   E_s[ sum_k pi_d(k|s) ( alpha_d log pi_d(k|s) + alpha_c log pi_c(a_k|s, k) - Q(s, k, a_k) ) ].
// Returns a scalar.
torch::Tensor actorLoss(const torch::Tensor& log_pi_d, const torch::Tensor& q,
                        const torch::Tensor& log_pi_c, double alpha_d, double alpha_c);

// The entropies the temperatures are tuned on, per transition: the discrete -sum_k pi_d log pi_d
// and the continuous part of Eq. (1), sum_k pi_d(k) (-log pi_c(a_k|s, k)). Both [B], detached.
torch::Tensor discreteEntropy(const torch::Tensor& log_pi_d);
torch::Tensor continuousEntropy(const torch::Tensor& log_pi_d, const torch::Tensor& log_pi_c);

// A temperature's loss, mean over B of log_alpha (H - H̄) (H, H̄ detached; H̄ per transition, as
// the discrete target ratio * log N depends on each state's N): its gradient raises alpha when
// the entropy is below its target. log_alpha: [1]; entropy, target: [B]. Returns a scalar.
torch::Tensor temperatureLoss(const torch::Tensor& log_alpha, const torch::Tensor& entropy,
                              const torch::Tensor& target);

}  // namespace ortamp::object_sac
