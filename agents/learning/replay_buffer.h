// The replay buffer shared by the learned agents: plain floats (never tensors, which could carry
// an autograd or inference-mode flag into training), a ring of fixed capacity, sampled uniformly
// with the caller's generator so a seeded run repeats exactly.
//
// Thread rules: not thread-safe; one per agent.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace ortamp {

struct ReplayBatch {
  int size = 0;
  std::vector<float> state;       // size x state_dim
  std::vector<int64_t> discrete;  // size
  std::vector<float> continuous;  // size x continuous_dim
  std::vector<float> reward;      // size
  std::vector<float> next_state;  // size x state_dim
  std::vector<float> terminal;    // size; 1 where the episode ended with no future
};

class ReplayBuffer {
 public:
  ReplayBuffer() = default;
  // Throws UserError for a non-positive capacity or dimension.
  ReplayBuffer(int capacity, int state_dim, int continuous_dim);

  void add(const std::vector<float>& state, int discrete, const float* continuous, float reward,
           const std::vector<float>& next_state, bool terminal);
  // `batch_size` transitions drawn uniformly with replacement. Requires size() > 0.
  void sample(int batch_size, std::mt19937_64& rng, ReplayBatch* out) const;

  int size() const { return s_.size; }
  int capacity() const { return s_.capacity; }
  int stateDim() const { return s_.state_dim; }
  int continuousDim() const { return s_.continuous_dim; }

  // The raw storage, for checkpoints: `next` and `size` with the arrays restore the ring exactly.
  struct Storage {
    int capacity = 0, state_dim = 0, continuous_dim = 0, next = 0, size = 0;
    std::vector<float> state, continuous, reward, next_state, terminal;
    std::vector<int64_t> discrete;
  };
  const Storage& storage() const { return s_; }
  // Throws UserError when the arrays do not match the dimensions (a damaged checkpoint).
  void restore(Storage storage);

 private:
  Storage s_;
};

}  // namespace ortamp
