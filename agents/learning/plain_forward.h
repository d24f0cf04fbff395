// The kernel both learned agents' act paths run their layers with, outside LibTorch (whose
// per-call overhead on these small networks was most of act's time): a layer's weight stored
// transposed, inputs x outputs row-major, so that each input adds one contiguous column to every
// output. The outputs are independent, so that loop vectorises (a dot product per output is a
// chain of dependent adds), and an input of 0 (a ReLU that is off) is skipped. Each output sums
// its terms in ascending input order, so a caller that keeps LibTorch's order of the remaining
// additions (hybrid_sac: the bias last) gets LibTorch's floats bit for bit.
//
// Pure functions; safe from any thread.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace ortamp::learning {

// y[0..outputs) += x[i] * weight_t[i][0..outputs) for every input i with x[i] != 0, in order.
inline void addInputColumns(const float* __restrict weight_t, const float* __restrict x, int inputs,
                            int outputs, float* __restrict y) {
  for (int i = 0; i < inputs; ++i) {
    const float xi = x[i];
    if (xi == 0) continue;
    const float* __restrict w = weight_t + static_cast<size_t>(i) * static_cast<size_t>(outputs);
    for (int o = 0; o < outputs; ++o) y[o] += w[o] * xi;
  }
}

// A tensor's values in row-major order (a copy).
inline std::vector<float> floatsOf(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

}  // namespace ortamp::learning
