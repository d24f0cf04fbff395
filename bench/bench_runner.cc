#include "bench/bench_runner.h"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include <nlohmann/json.hpp>

#include "agents/agent.h"
#include "sim/env.h"
#include "sim/errors.h"
#include "sim/instance.h"
#include "sim/json_io.h"
#include "sim/random.h"

namespace ortamp {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

using EpisodeKey = std::tuple<std::string, int, int>;  // agent, N, index

uint64_t episodeSeed(uint64_t instance_seed) {
  return splitmixFinalize(instance_seed + 0x632be59bd9b4e019ULL);
}

std::string joinFailures(const std::vector<std::string>& codes) {
  std::string s;
  for (const std::string& c : codes) s += (s.empty() ? "" : ",") + c;
  return s;
}

// Runs one episode; an agent that throws or returns an invalid action fails the episode with the
// reason recorded.
EpisodeRecord runEpisode(Env& env, Agent& agent, const Instance& inst, int n, int index) {
  EpisodeRecord r;
  r.agent = agent.name();
  r.num_objects = n;
  r.index = index;
  r.instance_seed = inst.seed;
  r.episode_seed = episodeSeed(inst.seed ^ static_cast<uint64_t>(index));
  Observation obs = env.reset(inst, r.episode_seed);
  agent.reset(r.episode_seed);
  std::vector<std::string> codes;
  while (!env.done()) {
    Action a;
    const auto t0 = Clock::now();
    try {
      a = agent.act(obs);
    } catch (const std::exception& e) {
      r.error = std::string("act threw: ") + e.what();
      break;
    }
    r.planning_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    StepResult s;
    try {
      s = env.step(a);
    } catch (const UserError& e) {
      r.error = std::string("invalid action: ") + e.what();
      break;
    }
    ++r.attempts;
    r.env_ms += 1000.0 * s.info.env_seconds;
    const char* code = failureCode(s.info.failure);
    codes.push_back(*code ? code : "-");
    if (*code) r.last_cause = s.info.cause;
    r.success = s.terminated;
    r.relocated = s.info.relocated;
    obs = std::move(s.observation);
  }
  r.queries = obs.query ? obs.query->queries() : 0;
  r.failures = joinFailures(codes);
  return r;
}

std::string fmtDuration(double s) {
  char buf[32];
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  else
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s) / 3600,
                  (static_cast<int>(s) % 3600) / 60);
  return buf;
}

}  // namespace

std::string episodeToJsonLine(const EpisodeRecord& r) {
  return json{{"agent", r.agent},
              {"N", r.num_objects},
              {"index", r.index},
              {"instance_seed", r.instance_seed},
              {"episode_seed", r.episode_seed},
              {"success", r.success},
              {"attempts", r.attempts},
              {"relocated", r.relocated},
              {"planning_ms", r.planning_ms},
              {"env_ms", r.env_ms},
              {"queries", r.queries},
              {"failures", r.failures},
              {"last_cause", r.last_cause},
              {"error", r.error}}
      .dump();
}

bool episodeFromJsonLine(const std::string& line, EpisodeRecord* r) {
  try {
    const json j = json::parse(line);
    r->agent = j.at("agent").get<std::string>();
    r->num_objects = j.at("N").get<int>();
    r->index = j.at("index").get<int>();
    r->instance_seed = j.at("instance_seed").get<uint64_t>();
    r->episode_seed = j.at("episode_seed").get<uint64_t>();
    r->success = j.at("success").get<bool>();
    r->attempts = j.at("attempts").get<int>();
    r->relocated = j.at("relocated").get<int>();
    r->planning_ms = j.at("planning_ms").get<double>();
    r->env_ms = j.at("env_ms").get<double>();
    r->queries = j.at("queries").get<int>();
    r->failures = j.at("failures").get<std::string>();
    r->last_cause = j.at("last_cause").get<std::string>();
    r->error = j.at("error").get<std::string>();
    return true;
  } catch (const std::exception&) {
    return false;  // a line cut short by an interrupted run
  }
}

std::vector<EpisodeRecord> runBench(const BenchOptions& opt) {
  if (opt.agents.empty()) throw UserError("--agents: give at least one agent");
  if (opt.episodes < 1) throw UserError("--episodes must be at least 1");
  if (opt.jobs < 1) throw UserError("--jobs must be at least 1");
  if (opt.out.empty()) throw UserError("--out is required");
  const AgentRegistry& registry = AgentRegistry::instance();
  for (const std::string& a : opt.agents) registry.make(a);  // unknown names fail here, at once
  const SceneConfig scene =
      opt.scene_path.empty() ? loadDefaultSceneConfig() : loadSceneConfig(opt.scene_path);

  // The instances: the kept sets, another stored set, or fresh ones from a seed.
  std::map<int, InstanceSet> sets;
  std::map<int, std::shared_ptr<const World>> worlds;
  const std::string dir = opt.instances_dir.empty()
                              ? std::string(ORTAMP_SOURCE_DIR) + "/bench/instances"
                              : opt.instances_dir;
  for (int n : opt.objects) {
    if (opt.fresh) {
      sets[n] = generateInstanceSet(scene, n, opt.episodes, opt.seed);
    } else {
      sets[n] = readInstanceSetFile(scene, dir + "/" + instanceSetFileName(n));
      if (static_cast<int>(sets[n].instances.size()) < opt.episodes)
        throw UserError(dir + "/" + instanceSetFileName(n) + " has " +
                        std::to_string(sets[n].instances.size()) +
                        " instances, --episodes asks for " + std::to_string(opt.episodes));
    }
    worlds[n] = std::make_shared<const World>(scene, n);
  }

  makeDirectories(opt.out);
  const std::string journal_path = opt.out + "/episodes.jsonl";
  std::map<EpisodeKey, EpisodeRecord> done;
  if (opt.resume) {
    std::ifstream in(journal_path);
    std::string line;
    while (std::getline(in, line)) {
      EpisodeRecord r;
      if (episodeFromJsonLine(line, &r)) done[{r.agent, r.num_objects, r.index}] = r;
    }
  }
  // Rewrite the journal with the complete lines only, so a cut-off line never stays behind.
  {
    std::string text;
    for (const auto& [key, r] : done) text += episodeToJsonLine(r) + "\n";
    writeFileAtomically(journal_path, text);
  }

  struct Work {
    std::string agent;
    int n, index;
  };
  std::vector<Work> work;
  for (const std::string& a : opt.agents)
    for (int n : opt.objects)
      for (int i = 0; i < opt.episodes; ++i)
        if (!done.count({a, n, i})) work.push_back({a, n, i});
  const size_t total = work.size();
  if (opt.progress)
    std::fprintf(stderr, "bench: %zu episodes to run (%zu already done), %d job(s)\n", total,
                 done.size(), opt.jobs);

  std::FILE* journal = std::fopen(journal_path.c_str(), "a");
  if (!journal) throw UserError(journal_path + ": cannot append");
  std::mutex mutex;
  std::atomic<size_t> next{0};
  size_t finished = 0;
  const auto t_start = Clock::now();
  std::string failure;
  const auto worker = [&] {
    std::map<int, std::unique_ptr<Env>> envs;
    std::map<std::string, std::unique_ptr<Agent>> agents;
    for (size_t k; (k = next++) < total;) {
      const Work& w = work[k];
      try {
        auto& env = envs[w.n];
        if (!env) env = std::make_unique<Env>(worlds[w.n]);
        auto& agent = agents[w.agent];
        if (!agent) agent = registry.make(w.agent);
        const EpisodeRecord r =
            runEpisode(*env, *agent, sets[w.n].instances[w.index], w.n, w.index);
        std::lock_guard<std::mutex> lock(mutex);
        std::fprintf(journal, "%s\n", episodeToJsonLine(r).c_str());
        std::fflush(journal);
        ::fsync(::fileno(journal));
        done[{r.agent, r.num_objects, r.index}] = r;
        ++finished;
        if (opt.progress) {
          const double el = std::chrono::duration<double>(Clock::now() - t_start).count();
          const double eta = el / finished * (total - finished);
          std::fprintf(stderr,
                       "[%zu/%zu] %s N=%d #%d: %s, %d attempts, %.0f ms planning  (ETA %s)\n",
                       finished, total, r.agent.c_str(), r.num_objects, r.index,
                       r.success ? "success" : (r.error.empty() ? "failed" : "error"), r.attempts,
                       r.planning_ms, fmtDuration(eta).c_str());
        }
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        if (failure.empty()) failure = e.what();
        next = total;  // stop handing out work; what finished is in the journal
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < opt.jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  std::fclose(journal);
  if (!failure.empty()) throw UserError("bench stopped: " + failure + " (rerun with --resume)");

  std::vector<EpisodeRecord> records;
  for (const std::string& a : opt.agents)
    for (int n : opt.objects)
      for (int i = 0; i < opt.episodes; ++i) records.push_back(done.at({a, n, i}));
  const double wall = std::chrono::duration<double>(Clock::now() - t_start).count();
  writeBenchReports(opt, records, wall);
  return records;
}

}  // namespace ortamp
