#include "agents/learning/replay_buffer.h"

#include <algorithm>
#include <string>

#include "sim/common/errors.h"

namespace ortamp {

ReplayBuffer::ReplayBuffer(int capacity, int state_dim, int continuous_dim) {
  if (capacity < 1 || state_dim < 1 || continuous_dim < 0)
    throw UserError("replay buffer: capacity and state size must be positive (got capacity " +
                    std::to_string(capacity) + ", state size " + std::to_string(state_dim) + ")");
  s_.capacity = capacity;
  s_.state_dim = state_dim;
  s_.continuous_dim = continuous_dim;
  const size_t c = static_cast<size_t>(capacity);
  s_.state.assign(c * static_cast<size_t>(state_dim), 0.f);
  s_.next_state.assign(c * static_cast<size_t>(state_dim), 0.f);
  s_.continuous.assign(c * static_cast<size_t>(continuous_dim), 0.f);
  s_.reward.assign(c, 0.f);
  s_.terminal.assign(c, 0.f);
  s_.discrete.assign(c, 0);
}

void ReplayBuffer::add(const std::vector<float>& state, int discrete, const float* continuous,
                       float reward, const std::vector<float>& next_state, bool terminal) {
  const size_t sd = static_cast<size_t>(s_.state_dim), cd = static_cast<size_t>(s_.continuous_dim);
  if (state.size() != sd || next_state.size() != sd)
    throw UserError("replay buffer: a state of " + std::to_string(state.size()) +
                    " values where the buffer holds " + std::to_string(sd));
  const size_t i = static_cast<size_t>(s_.next);
  std::copy(state.begin(), state.end(), s_.state.begin() + static_cast<std::ptrdiff_t>(i * sd));
  std::copy(next_state.begin(), next_state.end(),
            s_.next_state.begin() + static_cast<std::ptrdiff_t>(i * sd));
  std::copy(continuous, continuous + cd,
            s_.continuous.begin() + static_cast<std::ptrdiff_t>(i * cd));
  s_.discrete[i] = discrete;
  s_.reward[i] = reward;
  s_.terminal[i] = terminal ? 1.f : 0.f;
  s_.next = (s_.next + 1) % s_.capacity;
  s_.size = std::min(s_.size + 1, s_.capacity);
}

void ReplayBuffer::sample(int batch_size, std::mt19937_64& rng, ReplayBatch* out) const {
  const size_t sd = static_cast<size_t>(s_.state_dim), cd = static_cast<size_t>(s_.continuous_dim);
  const size_t b = static_cast<size_t>(batch_size);
  out->size = batch_size;
  out->state.resize(b * sd);
  out->next_state.resize(b * sd);
  out->continuous.resize(b * cd);
  out->discrete.resize(b);
  out->reward.resize(b);
  out->terminal.resize(b);
  for (size_t k = 0; k < b; ++k) {
    // Modulo bias is below 2^-40 for any buffer that fits in memory.
    const size_t i = static_cast<size_t>(rng() % static_cast<uint64_t>(s_.size));
    std::copy_n(s_.state.begin() + static_cast<std::ptrdiff_t>(i * sd), sd,
                out->state.begin() + static_cast<std::ptrdiff_t>(k * sd));
    std::copy_n(s_.next_state.begin() + static_cast<std::ptrdiff_t>(i * sd), sd,
                out->next_state.begin() + static_cast<std::ptrdiff_t>(k * sd));
    std::copy_n(s_.continuous.begin() + static_cast<std::ptrdiff_t>(i * cd), cd,
                out->continuous.begin() + static_cast<std::ptrdiff_t>(k * cd));
    out->discrete[k] = s_.discrete[i];
    out->reward[k] = s_.reward[i];
    out->terminal[k] = s_.terminal[i];
  }
}

void ReplayBuffer::restore(Storage storage) {
  const size_t c = static_cast<size_t>(storage.capacity);
  const bool ok = storage.capacity > 0 && storage.state_dim > 0 && storage.continuous_dim >= 0 &&
                  storage.size >= 0 && storage.size <= storage.capacity && storage.next >= 0 &&
                  storage.next < storage.capacity &&
                  storage.state.size() == c * static_cast<size_t>(storage.state_dim) &&
                  storage.next_state.size() == storage.state.size() &&
                  storage.continuous.size() == c * static_cast<size_t>(storage.continuous_dim) &&
                  storage.reward.size() == c && storage.terminal.size() == c &&
                  storage.discrete.size() == c;
  if (!ok) throw UserError("replay buffer: the stored arrays do not match their dimensions");
  s_ = std::move(storage);
}

}  // namespace ortamp
