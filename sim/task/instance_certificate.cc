#include "sim/task/instance_certificate.h"

#include "sim/common/errors.h"
#include "sim/common/random.h"
#include "sim/task/observation_view.h"

namespace ortamp {

namespace {
RelocationSearch screeningSearch(const Env& env, const CertifyOptions& options) {
  RelocationSearchOptions screen = options.search;
  screen.base_step_m = options.screen_base_step_m;
  screen.max_queries = 1 << 30;  // a proof must not stop for a budget
  return RelocationSearch(env.world().scene(), screen);
}
}  // namespace

bool targetGraspableAtStart(Env& env, const Instance& instance, const CertifyOptions& options) {
  const Observation o = env.reset(instance, certificateEpisodeSeed(instance));
  return screeningSearch(env, options).graspBase(*o.query, instance.objects, 0).has_value();
}

Screening screenInstance(Env& env, const Instance& instance, const CertifyOptions& options) {
  if (targetGraspableAtStart(env, instance, options)) return Screening::kGraspableAtStart;
  const Observation o = env.reset(instance, certificateEpisodeSeed(instance));
  if (screeningSearch(env, options).provablyUnsolvable(*o.query, instance.objects))
    return Screening::kUnsolvable;
  return Screening::kAccepted;
}

uint64_t certificateEpisodeSeed(const Instance& instance, int attempt) {
  uint64_t seed = splitmix64(instance.seed ^ 0xce27f1ca7eULL);
  for (int k = 0; k < attempt; ++k) seed = splitmix64(seed);
  return seed;
}

namespace {

// One certificate episode with one episode seed.
Certificate certifyWithSeed(Env& env, const Instance& instance, const CertifyOptions& options,
                            uint64_t episode_seed) {
  Certificate c;
  c.episode_seed = episode_seed;
  Observation o = env.reset(instance, c.episode_seed);
  RelocationSearch search(env.world().scene(), options.search);
  int failed_steps = 0;
  // The plan is played step by step and searched again only after a step failed (RRT-Connect
  // can miss with the step's own seed what it found with the seed of the search): a search is
  // the costly part, and a plan's later steps hold on the board they were planned for.
  std::vector<RelocationStep> plan_steps;
  size_t next = 0;
  while (!env.done()) {
    if (next >= plan_steps.size()) {
      const RelocationPlan plan =
          search.solve(*o.query, objectsById(o), o.max_actions - o.actions_taken - 1);
      if (plan.status != SearchStatus::kFound) {
        c.status = "uncertified";
        c.note = plan.note;
        c.actions.clear();
        return c;
      }
      plan_steps = plan.steps;
      next = 0;
    }
    const RelocationStep s = plan_steps[next++];
    const Action a =
        s.object == 0 ? graspTargetAction(o, s.grasp_base_x_m)
                      : relocationAction(o, s.object, s.spot, s.grasp_base_x_m, s.place_base_x_m);
    const StepResult r = env.step(a);
    c.actions.push_back(
        {static_cast<double>(a.object), a.base[0], a.base[1], a.place[0], a.place[1]});
    if (r.info.failure != Failure::kNone) {
      ++failed_steps;
      plan_steps.clear();
    }
    if (r.terminated) {
      c.status = "certified";
      c.note = std::to_string(c.actions.size() - 1) + " relocations, " +
               std::to_string(failed_steps) + " failed steps";
      return c;
    }
    o = r.observation;
  }
  c.status = "uncertified";
  c.note = "the plans' steps failed until the action limit";
  c.actions.clear();
  return c;
}

}  // namespace

Certificate certifyInstance(Env& env, const Instance& instance, const CertifyOptions& options) {
  if (options.episode_seeds < 1)
    throw UserError("a certificate needs at least 1 episode seed, got " +
                    std::to_string(options.episode_seeds));
  // An uncertified instance reports its first seed's episode, with how many seeds were tried.
  Certificate first;
  for (int k = 0; k < options.episode_seeds; ++k) {
    Certificate c = certifyWithSeed(env, instance, options, certificateEpisodeSeed(instance, k));
    if (c.certified()) {
      if (k > 0)
        c.note += " (episode seed " + std::to_string(k + 1) + " of " +
                  std::to_string(options.episode_seeds) + ")";
      return c;
    }
    if (k == 0) first = c;
  }
  first.note += "; " + std::to_string(options.episode_seeds) + " episode seeds tried";
  return first;
}

InstanceSet generateCertifiedSet(const SceneConfig& scene, int num_objects, int count,
                                 uint64_t set_seed, const CertifyOptions& options,
                                 CertifiedSetStats* stats,
                                 const std::function<void(int, const Instance&)>& progress) {
  if (count < 1) throw UserError("instance count must be at least 1, got " + std::to_string(count));
  if (num_objects < 2)
    throw UserError("a certified set needs at least 2 objects (something must block the target)");
  CertifiedSetStats local;
  CertifiedSetStats& st = stats ? *stats : local;
  Env env(std::make_shared<const World>(scene, num_objects));
  GeneratorOptions gen;
  gen.require_target_blocked = false;  // decided by the real checks below
  InstanceSet set;
  set.num_objects = num_objects;
  set.seed = set_seed;
  for (int i = 0; i < count; ++i) {
    uint64_t seed = instanceSeed(set_seed, num_objects, i);
    bool accepted = false;
    for (int k = 0; k < options.max_candidates && !accepted; ++k, seed = splitmix64(seed)) {
      Instance inst = generateInstance(scene, num_objects, seed, gen);
      ++st.drawn;
      const Screening s = screenInstance(env, inst, options);
      if (s == Screening::kGraspableAtStart) {
        ++st.graspable_at_start;
        continue;
      }
      if (s == Screening::kUnsolvable) {
        ++st.unsolvable;
        continue;
      }
      inst.attempts = k + 1;
      inst.certificate = certifyInstance(env, inst, options);
      ++(inst.certificate.certified() ? st.certified : st.uncertified);
      set.instances.push_back(inst);
      accepted = true;
      if (progress) progress(i, set.instances.back());
    }
    if (!accepted)
      throw UserError("no acceptable instance with " + std::to_string(num_objects) +
                      " objects for index " + std::to_string(i) + " within " +
                      std::to_string(options.max_candidates) + " draws (seed " +
                      std::to_string(set_seed) + ")");
  }
  return set;
}

}  // namespace ortamp
