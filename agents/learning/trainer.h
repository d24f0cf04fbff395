// The training loop the learned agents share (`ortamp train`): episodes on instances freshly
// generated from the training seed (never the kept sets the bench compares agents on), one
// transition into the agent's replay and its due updates per environment step, progress on
// stderr, a CSV log per episode, the Fig. 5 curves, checkpoints every few minutes and at the end.
//
// Output folder:
//   checkpoint.pt    everything needed to continue bit for bit (written atomically)
//   model.pt         the model the bench loads (at the end)
//   train_log.csv    one row per episode: episode, step, length, reward, success, alpha_d,
//                    alpha_c, critic_loss, actor_loss, instance_seed (and objects, the episode's
//                    N, in a run over a mix of N)
//   curves.png       episode length, episode reward and success rate against steps (Fig. 5)
//   train_run.json   what the run was made from (command line, agent parameters, seed, scene)
//
// Stopping: training stops at the first episode end at or after `steps` environment steps (an
// episode is never cut, so a checkpoint always falls between episodes and a resumed run repeats
// an uninterrupted one exactly). With one thread, the same seed and the same steps, two runs give
// identical logs.
//
// Thread rules: runs on the calling thread (LibTorch on one thread).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ortamp {

struct TrainOptions {
  std::string agent;
  int num_objects = 0;
  // A mix of N (`--objects 2,5,10`), for an agent whose one model acts at any N: each episode
  // draws its N from the list, seeded. Empty: every episode has num_objects.
  std::vector<int> objects;
  int64_t steps = 0;
  uint64_t seed = 0;
  std::string out;
  bool resume = false;
  // A model of the same agent whose networks are the starting weights of a fresh run (possibly
  // trained for another N: a curriculum). Read only when a run starts; a resumed run continues
  // from its checkpoint, which holds the networks and the path (train_run.json keeps it; another
  // path on --resume is refused). With steps = 0 the run trains nothing: model.pt is the
  // starting model for num_objects as it is (a transfer to another N without fine-tuning).
  std::string init_from;
  std::map<std::string, double> params;  // --param name=value (the agent's settings)
  std::string scene_path;                // empty: the default scene
  double checkpoint_seconds = 120;       // wall time between checkpoints
  // Keep only instances whose target is not graspable at the start by the environment's real
  // check (as in the kept sets; their relaxed test is left out, see targetGraspableAtStart).
  // Off by default: the generator's corridor rule alone (the paper trained on random
  // configurations), since the real check costs several whole episodes of random actions per
  // draw (docs/experiments.md).
  bool screen = false;
  bool progress = true;
  bool plots = true;
  std::string command_line;  // recorded in train_run.json
};

struct TrainSummary {
  int64_t steps = 0;
  int episodes = 0;
  double success_last_100 = 0;  // fraction of the last 100 episodes (or fewer) that succeeded
  double seconds = 0;
};

// Throws UserError (one line, nothing in `out` overwritten) for bad options, an agent that is not
// learned, a used output folder without --resume, and a checkpoint of another agent or N, cut
// short or corrupt, or made with other parameters or another seed, and an --init-from model the
// agent cannot start from.
TrainSummary runTraining(const TrainOptions& options);

// The seed of training episode `episode`'s instance: a derivation of its own, so no training
// instance is drawn the way a bench set is.
uint64_t trainingInstanceSeed(uint64_t seed, int num_objects, int64_t episode);

}  // namespace ortamp
