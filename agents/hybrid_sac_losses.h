// The losses of hybrid SAC (agents/hybrid_sac.cc), as pure functions of tensors, so each is
// tested against hand-computed values and its gradients. Shapes: B transitions, N objects.
// Only the learned agents include this header (LibTorch).
#pragma once

#include <torch/torch.h>

namespace ortamp::hybrid_sac {

// The soft Bellman target, with Eq. (1)'s entropy bonus:
//   y = r + gamma (1 - done) [ sum_k pi_d(k|s') (min_j Q̄_j(s', a'_c)_k - alpha_d log pi_d(k|s'))
//                              - alpha_c log pi_c(a'_c|s') ]
// log_pi_d_next, q_next_min: [B, N]; log_pi_c_next, reward, done: [B]. Returns [B].
torch::Tensor softTarget(const torch::Tensor& reward, const torch::Tensor& done, double gamma,
                         const torch::Tensor& log_pi_d_next, const torch::Tensor& q_next_min,
                         const torch::Tensor& log_pi_c_next, double alpha_d, double alpha_c);

// The actor's loss: the exact expectation over a_d, the continuous log-probability once and
// unweighted (pi_c does not depend on a_d), Q once (inside the expectation):
//   E[ sum_k pi_d(k|s) (alpha_d log pi_d(k|s) - min_j Q_j(s, ã_c)_k) + alpha_c log pi_c(ã_c|s) ]
// log_pi_d, q_min: [B, N]; log_pi_c: [B]. Returns a scalar.
torch::Tensor actorLoss(const torch::Tensor& log_pi_d, const torch::Tensor& q_min,
                        const torch::Tensor& log_pi_c, double alpha_d, double alpha_c);

// The anchor of a fine-tuning run (anchor_kl): KL(pi || pi_0) per transition between the actor's
// policy and a frozen reference's, its discrete part exact (sum_k pi_d(k) (log pi_d(k) -
// log pi_0d(k))) plus the continuous part between the two diagonal Gaussians before the tanh
// (the same squash on both leaves a KL unchanged): per dimension log(sigma_0 / sigma) +
// (sigma^2 + (mu - mu_0)^2) / (2 sigma_0^2) - 1/2. log_pi_d, log_pi0_d: [B, N]; mean, log_std,
// mean0, log_std0: [B, 4]. Returns [B]; 0 where the two policies are the same.
torch::Tensor anchorKl(const torch::Tensor& log_pi_d, const torch::Tensor& log_pi0_d,
                       const torch::Tensor& mean, const torch::Tensor& log_std,
                       const torch::Tensor& mean0, const torch::Tensor& log_std0);

// A temperature's loss, mean over B of log_alpha (H - H̄) with H detached: its gradient raises
// alpha when the entropy H is below the target H̄ (a scalar, never a per-dimension vector that
// would broadcast to dim^2 terms). log_alpha: [1]; entropy: [B]. Returns a scalar.
torch::Tensor temperatureLoss(const torch::Tensor& log_alpha, const torch::Tensor& entropy,
                              double target_entropy);

// The discrete target entropy, ratio * log N (0.98 log N, near the maximum, would make alpha_d
// grow without bound for small N).
double discreteTargetEntropy(double ratio, int num_objects);

}  // namespace ortamp::hybrid_sac
