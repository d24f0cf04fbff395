#include "agents/hybrid_sac_losses.h"

#include <cmath>

namespace ortamp::hybrid_sac {

torch::Tensor softTarget(const torch::Tensor& reward, const torch::Tensor& done, double gamma,
                         const torch::Tensor& log_pi_d_next, const torch::Tensor& q_next_min,
                         const torch::Tensor& log_pi_c_next, double alpha_d, double alpha_c) {
  const torch::Tensor pi_d = log_pi_d_next.exp();
  // Eq. (1) inside the value of s': alpha_d H(pi_d) and alpha_c H(pi_c) (one sample of a'_c).
  const torch::Tensor v_next =
      (pi_d * (q_next_min - alpha_d * log_pi_d_next)).sum(-1) - alpha_c * log_pi_c_next;
  return reward + gamma * (1.0 - done) * v_next;
}

torch::Tensor actorLoss(const torch::Tensor& log_pi_d, const torch::Tensor& q_min,
                        const torch::Tensor& log_pi_c, double alpha_d, double alpha_c) {
  const torch::Tensor pi_d = log_pi_d.exp();
  return ((pi_d * (alpha_d * log_pi_d - q_min)).sum(-1) + alpha_c * log_pi_c).mean();
}

torch::Tensor anchorKl(const torch::Tensor& log_pi_d, const torch::Tensor& log_pi0_d,
                       const torch::Tensor& mean, const torch::Tensor& log_std,
                       const torch::Tensor& mean0, const torch::Tensor& log_std0) {
  const torch::Tensor discrete = (log_pi_d.exp() * (log_pi_d - log_pi0_d)).sum(-1);
  const torch::Tensor var = (2.0 * log_std).exp(), var0 = (2.0 * log_std0).exp();
  const torch::Tensor continuous =
      (log_std0 - log_std + (var + (mean - mean0).pow(2)) / (2.0 * var0) - 0.5).sum(-1);
  return discrete + continuous;
}

torch::Tensor temperatureLoss(const torch::Tensor& log_alpha, const torch::Tensor& entropy,
                              double target_entropy) {
  return (log_alpha * (entropy.detach() - target_entropy)).mean();
}

double discreteTargetEntropy(double ratio, int num_objects) {
  return ratio * std::log(static_cast<double>(num_objects));
}

}  // namespace ortamp::hybrid_sac
