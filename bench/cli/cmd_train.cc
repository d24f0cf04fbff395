// `ortamp train`: the shared training loop (agents/learning/trainer.h) for a learned agent.
#include <algorithm>
#include <cstdio>
#include <memory>

#include "agents/learning/trainer.h"
#include "bench/bench_runner.h"
#include "bench/cli/commands.h"
#include "bench/cli/instance_source.h"
#include "sim/common/errors.h"

namespace ortamp::cli {

Runner addTrainCommand(CLI::App& app) {
  struct Opts {
    TrainOptions train;
    std::vector<std::string> params;
    std::string objects;
    bool no_plots = false, quiet = false, screen = false;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("--agent", o->train.agent, "the learned agent to train (see ortamp agents)")
      ->required();
  app.add_option("--objects", o->objects,
                 "N, objects per instance; a comma-separated mix (2,5,10) for an agent whose one "
                 "model acts at any N: each episode draws its N from it")
      ->required();
  app.add_option("--steps", o->train.steps,
                 "environment steps (training stops at the first episode end at or after them); "
                 "0 with --init-from writes the starting model for this N as it is")
      ->required()
      ->check(atLeast(0));
  app.add_option("--seed", o->train.seed, "training seed (instances, planners, networks)")
      ->required()
      ->check(seedValue());
  app.add_option("--out", o->train.out,
                 "output folder: checkpoint.pt, model.pt, train_log.csv, curves.png")
      ->required();
  app.add_flag("--resume", o->train.resume, "continue the run in --out from its last checkpoint");
  app.add_option("--init-from", o->train.init_from,
                 "start from the networks of this model or checkpoint of the same agent, "
                 "possibly for a smaller N (a curriculum); read when a run starts (--resume may "
                 "leave it out)");
  app.add_option("--param", o->params,
                 "agent setting NAME=VALUE, repeatable (ortamp agents --params)");
  app.add_option("--checkpoint-seconds", o->train.checkpoint_seconds,
                 "wall time between checkpoints (default 120)")
      ->check(positiveNumber());
  app.add_flag("--screen", o->screen,
               "keep only instances whose target the real check finds not graspable at the start, "
               "as in the kept sets (default: the generator's corridor rule alone; the check costs "
               "~30 ms per draw)");
  app.add_option("--scene", o->train.scene_path,
                 "scene configuration JSON (default: scenes/default_scene.json)");
  app.add_flag("--no-plots", o->no_plots, "skip curves.png");
  app.add_flag("--quiet", o->quiet, "no progress lines on stderr");
  return [o] {
    TrainOptions t = o->train;
    const std::vector<int> objects = parseIntList(o->objects, "--objects");
    t.num_objects = *std::max_element(objects.begin(), objects.end());
    if (objects.size() > 1) t.objects = objects;
    t.plots = !o->no_plots;
    t.progress = !o->quiet;
    t.screen = o->screen;
    checkOutputFolder(t.out, "--out");
    AgentParams parsed;
    for (const std::string& p : o->params) {
      const size_t eq = p.find('='), dot = p.find('.');
      // NAME=VALUE, or AGENT.NAME=VALUE as the bench takes it.
      parseParamAssignment(dot != std::string::npos && dot < eq ? p : t.agent + "." + p, "--param",
                           &parsed);
    }
    for (const auto& [agent, values] : parsed) {
      if (agent != t.agent)
        throw UserError("--param " + agent + "." + values.begin()->first + ": '" + agent +
                        "' is not the agent trained (" + t.agent + ")");
      t.params = values;
    }
    t.command_line = "ortamp train --agent " + t.agent + " --objects " + o->objects + " --steps " +
                     std::to_string(t.steps) + " --seed " + std::to_string(t.seed) + " --out " +
                     t.out;
    for (const std::string& p : o->params) t.command_line += " --param " + p;
    if (o->screen) t.command_line += " --screen";
    if (!t.init_from.empty()) t.command_line += " --init-from " + t.init_from;
    const TrainSummary s = runTraining(t);
    if (s.episodes == 0) {
      std::fprintf(stderr,
                   "wrote the starting model for N = %s as it is (0 steps, from %s): "
                   "%s/{model.pt,checkpoint.pt,train_log.csv}\n",
                   o->objects.c_str(), t.init_from.c_str(), t.out.c_str());
      return 0;
    }
    std::fprintf(stderr,
                 "trained %s for N = %s: %lld steps, %d episodes, success %.0f%% over the last "
                 "100, %.0f s; wrote %s/{model.pt,checkpoint.pt,train_log.csv%s}\n",
                 t.agent.c_str(), o->objects.c_str(), static_cast<long long>(s.steps), s.episodes,
                 100 * s.success_last_100, s.seconds, t.out.c_str(), t.plots ? ",curves.png" : "");
    return 0;
  };
}

}  // namespace ortamp::cli
