#include "agents/object_sac/losses.h"

namespace ortamp::object_sac {

using torch::Tensor;

Tensor softValue(const Tensor& log_pi_d, const Tensor& q, const Tensor& log_pi_c, double alpha_d,
                 double alpha_c) {
  // Eq. (1): Q plus the joint entropy, the continuous part weighted by pi_d(k|s).
  return (log_pi_d.exp() * (q - alpha_d * log_pi_d - alpha_c * log_pi_c)).sum(-1);
}

Tensor softTarget(const Tensor& reward, const Tensor& done, double gamma,
                  const Tensor& next_value) {
  return reward + gamma * (1 - done) * next_value;
}

Tensor actorLoss(const Tensor& log_pi_d, const Tensor& q, const Tensor& log_pi_c, double alpha_d,
                 double alpha_c) {
  return -softValue(log_pi_d, q, log_pi_c, alpha_d, alpha_c).mean();
}

Tensor discreteEntropy(const Tensor& log_pi_d) {
  return -(log_pi_d.exp() * log_pi_d).sum(-1).detach();
}

Tensor continuousEntropy(const Tensor& log_pi_d, const Tensor& log_pi_c) {
  return -(log_pi_d.exp() * log_pi_c).sum(-1).detach();
}

Tensor temperatureLoss(const Tensor& log_alpha, const Tensor& entropy, const Tensor& target) {
  return (log_alpha * (entropy - target).detach()).mean();
}

}  // namespace ortamp::object_sac
