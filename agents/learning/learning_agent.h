// The surface a learned agent offers the shared training loop (agents/learning/trainer.h), on top
// of the Agent interface. No LibTorch here: the trainer, the CLI and the bench see only this.
//
//   initialize(N, seed)   fresh networks for N objects, seeded (before the first step);
//   startFrom(model)      after initialize: take the networks of a saved model as the starting
//                         weights (`ortamp train --init-from`, a curriculum over N): dore's as they
//                         are, hybrid_sac's embedded from a smaller N; the default refuses;
//   explore(obs)          the action to take while training (sampled, or uniform before learning
//                         starts);
//   remember(...)         one transition into the agent's replay buffer;
//   learn()               the gradient steps due after one environment step;
//   saveCheckpoint/loadCheckpoint   everything needed to continue bit for bit (networks, target
//                         networks, optimizers, temperatures, counters, RNG states, replay), plus
//                         the loop's own state as an opaque string;
//   save/load (Agent)     the model that `act` needs, for the bench.
//
// Files are written atomically (temp file + rename). Loading refuses, with a UserError naming the
// file, a model of another agent or another N, a truncated or corrupt file and a missing one.
//
// Thread rules: as Agent (one instance per thread).
#pragma once

#include <string>
#include <vector>

#include "agents/agent.h"
#include "sim/common/errors.h"

namespace ortamp {

// What one update reports, for the log and the progress line. `updated` is false while the
// replay buffer is still filling.
struct LearnStats {
  bool updated = false;
  double critic_loss = 0;
  double actor_loss = 0;
  double alpha_d = 0;  // the discrete temperature (or 0 where the agent has none)
  double alpha_c = 0;  // the continuous temperature (or the exploration rate of a DQN)
};

class LearningAgent : public Agent {
 public:
  bool learned() const override { return true; }

  virtual void initialize(int num_objects, uint64_t seed) = 0;
  // Throws UserError (one line naming the file) for a model this agent cannot start from.
  virtual void startFrom(const std::string& model_path) {
    throw UserError(name() + " cannot start from a saved model (--init-from " + model_path + ")");
  }
  // 0 before initialize or load. An agent that acts at any N (anyNumberOfObjects) gives the
  // most objects its model reads; its model file serves every N (DIR/AGENT/model.pt in a bench).
  virtual int numObjects() const = 0;
  virtual bool anyNumberOfObjects() const { return false; }
  // Before the first step of a fresh run: the N the episodes draw from (kept in the model file).
  virtual void setTrainingObjects(const std::vector<int>& /*objects*/) {}
  virtual Action explore(const Observation& observation) = 0;
  // `terminal`: the episode ended in a state with no future (the target grasped); a truncation at
  // M_a is not terminal, the future is only cut off.
  virtual void remember(const Observation& observation, const Action& action, double reward,
                        const Observation& next, bool terminal) = 0;
  virtual LearnStats learn() = 0;
  // The current temperatures (or exploration rate), for progress lines between updates.
  virtual LearnStats current() const = 0;

  virtual void saveCheckpoint(const std::string& path, const std::string& loop_state) const = 0;
  // Returns the loop state saved with it.
  virtual std::string loadCheckpoint(const std::string& path) = 0;
};

}  // namespace ortamp
