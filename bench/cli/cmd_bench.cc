// `ortamp agents` and `ortamp bench`.
#include <cstdio>
#include <memory>
#include <sstream>

#include "agents/agent.h"
#include "bench/bench_runner.h"
#include "bench/cli/commands.h"
#include "bench/cli/instance_source.h"
#include "sim/common/errors.h"

namespace ortamp::cli {
namespace {

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

Runner addAgentsCommand(CLI::App& app) {
  auto verbose = std::make_shared<bool>(false);
  app.add_flag("--params", *verbose, "also list each agent's parameters");
  return [verbose] {
    for (const AgentInfo& info : AgentRegistry::instance().all()) {
      std::printf("%-14s %s\n", info.name.c_str(), info.summary.c_str());
      if (!*verbose) continue;
      const std::unique_ptr<Agent> agent = info.make();
      for (const AgentParam& p : agent->params())
        std::printf("    %-24s %-10g %s%s\n", p.name.c_str(), p.value, p.doc.c_str(),
                    p.range ? (" (" + p.range->text() + ")").c_str() : "");
    }
    return 0;
  };
}

Runner addBenchCommand(CLI::App& app) {
  struct Opts {
    std::string agents = "vfh_plus,random,oracle";
    std::string objects = "5,10,15";
    BenchOptions bench;
    std::vector<std::string> params;
    bool seed_given = false;
    bool no_plots = false;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("--agents", o->agents,
                 "comma-separated agents (default vfh_plus,random,oracle; see ortamp agents)");
  app.add_option("--objects", o->objects, "comma-separated N (default 5,10,15)");
  app.add_option("--episodes", o->bench.episodes, "instances per N (default 50)")
      ->check(atLeast(1));
  app.add_option("--instances", o->bench.instances_dir,
                 "folder of instance sets nNN.json (default: the kept bench/instances)");
  app.add_option("--seed", o->bench.seed,
                 "generate fresh instance sets from this seed (default: none, the kept sets)")
      ->check(seedValue())
      ->each([o](const std::string&) { o->seed_given = true; });
  app.add_option("--jobs", o->bench.jobs, "episodes run in parallel, results identical (default 1)")
      ->check(atLeast(1));
  app.add_option("--out", o->bench.out,
                 "output folder (required; a used one needs --resume or "
                 "--overwrite)")
      ->required();
  app.add_flag("--resume", o->bench.resume,
               "continue the interrupted run in --out (its journal must match this run)");
  app.add_flag(
      "--overwrite", o->bench.overwrite,
      "replace the bench's files in a used --out (without it, a non-empty --out is refused)");
  app.add_option("--param", o->params,
                 "agent setting AGENT.NAME=VALUE, repeatable (see ortamp agents --params)");
  app.add_flag("--no-plots", o->no_plots, "skip the PNG plots (default: drawn)");
  app.add_option("--models", o->bench.models_dir,
                 "learned agents' models: DIR/AGENT/nNN/model.pt (default: results/models)");
  app.add_option("--scene", o->bench.scene_path,
                 "scene configuration JSON (default: scenes/default_scene.json)");
  return [o] {
    BenchOptions b = o->bench;
    b.agents = splitList(o->agents);
    b.objects = parseIntList(o->objects, "--objects");
    if (o->seed_given && !b.instances_dir.empty())
      throw UserError("give either --instances or --seed, not both");
    b.fresh = o->seed_given;
    b.plots = !o->no_plots;
    for (const std::string& p : o->params) parseParamAssignment(p, "--param", &b.params);
    runBench(b);
    std::fprintf(stderr, "wrote %s/{table1.md,table2.md,episodes.csv,summary.json,ompl_n*.log}\n",
                 b.out.c_str());
    return 0;
  };
}

}  // namespace ortamp::cli
