// The kept instance sets: drawn with the generation gap, screened by the environment's own checks
// and certified by a plan replayed through the Env.
//
// Screening (each candidate): the target must not be graspable at the start (the real grasp
// check, every approach yaw, the base swept along the rail in base_step_m steps), and the
// relaxed test (RelocationSearch::provablyUnsolvable) must not prove it unsolvable; a rejected
// candidate is replaced by the next draw. Certification: the search is run as an episode in the
// Env (search, play the plan step by step, search again after a step that failed) with a fixed
// episode seed; when the target is grasped the actions are the certificate, which `ortamp play
// --certificate` replays exactly. Otherwise the instance is "uncertified", with what was tried.
//
// Thread rules: the functions build their own Env; call them from any thread.
#pragma once

#include <functional>
#include <memory>

#include "sim/model/instance.h"
#include "sim/task/env.h"
#include "sim/task/relocation_search.h"

namespace ortamp {

// The certificate search: the oracle's rules on twice its per-act budget (a certificate is made
// once per kept instance, offline; 3000 left a third of the N = 15 plans out of reach).
inline RelocationSearchOptions certificateSearchOptions() {
  RelocationSearchOptions o;
  o.max_queries = 6000;
  return o;
}

struct CertifyOptions {
  RelocationSearchOptions search = certificateSearchOptions();  // max_queries: per search
  double screen_base_step_m = 0.02;  // the sweep that decides "graspable at the start"
  int max_candidates = 500;          // draws per instance before giving up
  // Episode seeds tried per instance, each a fresh certificate episode: RRT-Connect's draws
  // decide which relocations the search sees as feasible, and a plan one seed misses within the
  // budget another finds (docs/experiments.md). The certificate stores the seed it used.
  int episode_seeds = 3;
};

enum class Screening { kAccepted, kGraspableAtStart, kUnsolvable };

Screening screenInstance(Env& env, const Instance& instance, const CertifyOptions& options);
// The first half of the screening alone (what the training loop uses: the relaxed test costs more
// and rejects nothing at the default generation gap, see results/instances/instances.log).
bool targetGraspableAtStart(Env& env, const Instance& instance, const CertifyOptions& options);

// The episode seed of a certificate's try `attempt` (0, 1, ...); a certificate stores the one it
// was made, and is replayed, with.
uint64_t certificateEpisodeSeed(const Instance& instance, int attempt = 0);

Certificate certifyInstance(Env& env, const Instance& instance, const CertifyOptions& options);

struct CertifiedSetStats {
  int drawn = 0;               // candidates drawn
  int graspable_at_start = 0;  // rejected: the target was graspable at once
  int unsolvable = 0;          // rejected: the relaxed test proved them unsolvable
  int certified = 0;
  int uncertified = 0;
};

// `count` screened and certified instances for N objects; progress(i, instance) after each.
InstanceSet generateCertifiedSet(const SceneConfig& scene, int num_objects, int count,
                                 uint64_t set_seed, const CertifyOptions& options,
                                 CertifiedSetStats* stats,
                                 const std::function<void(int, const Instance&)>& progress = {});

}  // namespace ortamp
