// The board as a set of objects, for the object-centric hybrid SAC (agents/object_sac/): one row
// of features per object, computed from the paper's state alone (the normalized positions of
// Observation::state, target first) and the base's position, padded to a fixed number of rows
// so one model serves every N. No LibTorch here.
//
// Row i (the object in state order i: 0 the target, then the environment's numbering):
//   x_i, y_i            its position, normalized to the workspace ([-1, 1])
//   x_i - x_t, y_i - y_t  its offset from the target
//   is_target           1 for row 0
//   base                the base's position, normalized to the base command range
// Rows past N are zero; `count` says how many are objects.
//
// Thread rules: pure functions.
#pragma once

#include <cstddef>
#include <vector>

#include "agents/object_sac/dimensions.h"
#include "sim/common/errors.h"
#include "sim/task/env.h"
#include "sim/task/observation_view.h"

namespace ortamp::object_sac {

// A state as the replay buffer keeps it: [count, rows x kFeatures], max_objects rows.
inline int stateDim(int max_objects) { return 1 + max_objects * kFeatures; }

// Throws UserError when the observation holds more objects than the model's rows.
inline std::vector<float> objectFeatures(const Observation& o, int max_objects) {
  const int n = static_cast<int>(o.state.size() / 2);
  if (n < 1 || n > max_objects)
    throw UserError("hybrid_sac_oc: a board of " + std::to_string(n) +
                    " objects, but the model reads 1 to " + std::to_string(max_objects));
  std::vector<float> out(static_cast<size_t>(stateDim(max_objects)), 0.0f);
  out[0] = static_cast<float>(n);
  const float xt = o.state[0], yt = o.state[1];
  const float base = static_cast<float>(baseUnit(o, o.base_x_m));
  for (int i = 0; i < n; ++i) {
    float* row = &out[1 + static_cast<size_t>(i) * kFeatures];
    const float x = o.state[2 * static_cast<size_t>(i)],
                y = o.state[2 * static_cast<size_t>(i) + 1];
    row[0] = x;
    row[1] = y;
    row[2] = x - xt;
    row[3] = y - yt;
    row[4] = i == 0 ? 1.0f : 0.0f;
    row[5] = base;
  }
  return out;
}

}  // namespace ortamp::object_sac
