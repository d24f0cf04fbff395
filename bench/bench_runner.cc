#include "bench/bench_runner.h"

#include "sim/task/instance_certificate.h"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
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
#include "agents/learning/learning_agent.h"
#include "sim/common/duration_text.h"
#include "sim/common/errors.h"
#include "sim/common/json_io.h"
#include "sim/common/random.h"
#include "sim/model/instance.h"
#include "sim/task/env.h"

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
  r.instance = inst.objects;
  r.certificate = inst.certificate.status;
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
    r.steps.push_back({a.object, a.base, a.place, code, s.info.cause});
    r.success = s.terminated;
    r.relocated = s.info.relocated;
    obs = std::move(s.observation);
  }
  r.queries = obs.query ? obs.query->queries() : 0;
  r.failures = joinFailures(codes);
  return r;
}

// The bench's own files in an output folder (what --overwrite removes).
bool isBenchFile(const std::string& name) {
  static const char* kFiles[] = {"episodes.jsonl", "episodes.csv",      "summary.json", "table1.md",
                                 "table2.md",      "planning_time.png", "attempts.png"};
  for (const char* f : kFiles)
    if (name == f) return true;
  return name.size() == 12 && name.rfind("ompl_n", 0) == 0 && name.substr(8) == ".log";
}

// Refuses an output folder whose old results would be lost or mixed; --overwrite removes the
// bench's own files from it (other files stay).
void prepareOutputFolder(const BenchOptions& opt) {
  struct stat st;
  if (::stat(opt.out.c_str(), &st) == 0 && !S_ISDIR(st.st_mode))
    throw UserError("--out " + opt.out + ": is a file, not a folder");
  std::vector<std::string> entries;
  if (DIR* d = ::opendir(opt.out.c_str())) {
    while (const dirent* e = ::readdir(d))
      if (std::string(e->d_name) != "." && std::string(e->d_name) != "..")
        entries.push_back(e->d_name);
    ::closedir(d);
  }
  if (!entries.empty() && !opt.resume && !opt.overwrite)
    throw UserError("--out " + opt.out +
                    " is not empty: give --resume to continue the run it holds, or --overwrite "
                    "to replace its results");
  if (opt.resume) {
    std::ifstream journal(opt.out + "/episodes.jsonl");
    if (!entries.empty() && !journal)
      throw UserError("--resume: " + opt.out +
                      " holds no episodes.jsonl to resume from (--overwrite replaces it)");
  }
  makeDirectories(opt.out);
  if (opt.overwrite)
    for (const std::string& e : entries)
      if (isBenchFile(e) && std::remove((opt.out + "/" + e).c_str()) != 0)
        throw UserError(opt.out + "/" + e + ": cannot remove (--overwrite)");
}

std::string brief(const json& j) {
  std::string s = j.dump();
  return s.size() > 120 ? s.substr(0, 117) + "..." : s;
}

// --resume continues only the run the journal was made from.
void requireSameRun(const json& old_header, const json& header, const std::string& path) {
  const std::pair<const char*, json::json_pointer> fields[] = {
      {"agents", json::json_pointer("/agents")},
      {"objects", json::json_pointer("/objects")},
      {"episodes", json::json_pointer("/episodes")},
      {"instances", json::json_pointer("/instances/hashes")},
      {"agent parameters", json::json_pointer("/params")},
      {"learned models", json::json_pointer("/models")},
      {"scene", json::json_pointer("/scene/hash")}};
  for (const auto& [what, ptr] : fields) {
    // A journal from before the learned agents has no "models": none were used.
    const json missing = std::string(what) == "learned models" ? json::object() : json(nullptr);
    const json old_value = old_header.contains(ptr) ? old_header.at(ptr) : missing;
    if (old_value == header.at(ptr)) continue;
    std::string detail = brief(old_value) + " there, " + brief(header.at(ptr)) + " now";
    if (std::string(what) == "instances") {
      const std::string old_source =
          old_header.value(json::json_pointer("/instances/source"), std::string("?"));
      const std::string source = header.at(json::json_pointer("/instances/source"));
      detail = old_source == source ? "'" + source + "' holds other instances now"
                                    : "'" + old_source + "' there, '" + source + "' now";
    }
    if (std::string(what) == "scene")
      detail = "'" + old_header.value(json::json_pointer("/scene/path"), std::string("?")) +
               "' there, '" + header.at(json::json_pointer("/scene/path")).get<std::string>() +
               "' now";
    throw UserError("--resume: " + path + " was made with other " + what + " (" + detail +
                    "); use another --out, or --overwrite to discard it");
  }
}

}  // namespace

std::string contentHash(const std::string& text) {
  uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a, 64 bits
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[40];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void parseParamAssignment(const std::string& text, const std::string& option, AgentParams* params) {
  const size_t eq = text.find('=');
  const size_t dot = text.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 >= eq ||
      eq + 1 >= text.size())
    throw UserError(option + " '" + text +
                    "': expected AGENT.NAME=VALUE (see ortamp agents --params)");
  const std::string agent = text.substr(0, dot), name = text.substr(dot + 1, eq - dot - 1);
  const std::string value = text.substr(eq + 1);
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != value.size() || !std::isfinite(v))
    throw UserError(option + " '" + text + "': '" + value + "' is not a finite number");
  if ((*params)[agent].count(name))
    throw UserError(option + " '" + text + "': " + agent + "." + name + " is given twice");
  (*params)[agent][name] = v;
}

void applyParams(Agent& agent, const AgentParams& params) {
  const auto it = params.find(agent.name());
  if (it == params.end()) return;
  for (const auto& [name, value] : it->second) agent.setParam(name, value);
}

json parseJournalHeader(const std::string& line, const std::string& path) {
  try {
    const json j = json::parse(line);
    if (j.is_object() && j.contains("ortamp_journal")) return j;
  } catch (const std::exception&) {
  }
  throw UserError(path +
                  ": the first line is not a journal header (a journal from another program or "
                  "an older ortamp?)");
}

std::string episodeToJsonLine(const EpisodeRecord& r) {
  json steps = json::array();
  for (const StepRecord& s : r.steps)
    steps.push_back({{"action", {s.object, s.base[0], s.base[1], s.place[0], s.place[1]}},
                     {"failure", s.failure.empty() ? json(nullptr) : json(s.failure)},
                     {"cause", s.cause}});
  json objects = json::array();
  for (const ObjectXY& p : r.instance) objects.push_back({p.x_m, p.y_m});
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
              {"error", r.error},
              {"steps", steps},
              {"instance", objects},
              {"certificate", r.certificate}}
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
    r->steps.clear();
    for (const json& s : j.at("steps")) {
      const json& a = s.at("action");
      if (!a.is_array() || a.size() != 5) return false;
      StepRecord st;
      st.object = a[0].get<int>();
      st.base = {a[1].get<double>(), a[2].get<double>()};
      st.place = {a[3].get<double>(), a[4].get<double>()};
      st.failure = s.at("failure").is_null() ? "" : s.at("failure").get<std::string>();
      st.cause = s.at("cause").get<std::string>();
      r->steps.push_back(st);
    }
    r->certificate = j.contains("certificate") ? j.at("certificate").get<std::string>() : "";
    r->instance.clear();
    for (const json& p : j.at("instance")) {
      if (!p.is_array() || p.size() != 2) return false;
      r->instance.push_back({p[0].get<double>(), p[1].get<double>()});
    }
    return true;
  } catch (const std::exception&) {
    return false;  // a line cut short by an interrupted run
  }
}

std::string modelPath(const BenchOptions& options, const std::string& agent, int num_objects,
                      bool any_number_of_objects) {
  const std::string dir = options.models_dir.empty()
                              ? std::string(ORTAMP_SOURCE_DIR) + "/results/models"
                              : options.models_dir;
  if (any_number_of_objects) return dir + "/" + agent + "/model.pt";
  char n[16];
  std::snprintf(n, sizeof n, "n%02d", num_objects);
  return dir + "/" + agent + "/" + n + "/model.pt";
}

namespace {
bool actsAtAnyN(const Agent& agent) {
  const auto* learned = dynamic_cast<const LearningAgent*>(&agent);
  return learned && learned->anyNumberOfObjects();
}
}  // namespace

std::unique_ptr<Agent> makeAgentFor(const BenchOptions& opt, const std::string& name, int n) {
  std::unique_ptr<Agent> agent = AgentRegistry::instance().make(name);
  applyParams(*agent, opt.params);
  if (!agent->learned()) return agent;
  const bool any_n = actsAtAnyN(*agent);
  const std::string path = modelPath(opt, name, n, any_n);
  if (::access(path.c_str(), R_OK) != 0)
    throw UserError(name + " needs a model for N = " + std::to_string(n) + ": " + path +
                    " is missing (train one with `ortamp train --agent " + name + " --objects " +
                    std::to_string(n) + "`, or give --models DIR)");
  agent->load(path);
  const auto* learned = dynamic_cast<const LearningAgent*>(agent.get());
  if (learned && !any_n && learned->numObjects() != n)
    throw UserError(path + ": a model for N = " + std::to_string(learned->numObjects()) +
                    ", not for N = " + std::to_string(n));
  if (learned && any_n && learned->numObjects() < n)
    throw UserError(path + ": a model that reads at most " + std::to_string(learned->numObjects()) +
                    " objects, not N = " + std::to_string(n));
  applyParams(*agent, opt.params);  // --param still overrides what the model file stored
  return agent;
}

namespace {

std::string fileHash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return contentHash(text.str());
}

}  // namespace

std::vector<EpisodeRecord> runBench(const BenchOptions& opt) {
  if (opt.agents.empty()) throw UserError("--agents: give at least one agent");
  if (opt.episodes < 1) throw UserError("--episodes must be at least 1");
  if (opt.jobs < 1) throw UserError("--jobs must be at least 1");
  if (opt.out.empty()) throw UserError("--out is required");
  if (opt.resume && opt.overwrite) throw UserError("give either --resume or --overwrite, not both");
  for (size_t i = 0; i < opt.agents.size(); ++i)
    for (size_t k = 0; k < i; ++k)
      if (opt.agents[i] == opt.agents[k])
        throw UserError("--agents: '" + opt.agents[i] + "' is given twice");
  for (size_t i = 0; i < opt.objects.size(); ++i)
    for (size_t k = 0; k < i; ++k)
      if (opt.objects[i] == opt.objects[k])
        throw UserError("--objects: " + std::to_string(opt.objects[i]) + " is given twice");
  const AgentRegistry& registry = AgentRegistry::instance();
  // Unknown agents and parameters fail here, at once; the values used go into the header.
  json params_used = json::object();
  json models =
      json::object();  // learned agents: the hash of each model, so --resume sees a change
  for (const std::string& a : opt.agents) {
    std::unique_ptr<Agent> agent = registry.make(a);
    applyParams(*agent, opt.params);
    params_used[a] = json::object();
    for (const AgentParam& p : agent->params()) params_used[a][p.name] = p.value;
    if (agent->learned()) {
      models[a] = json::object();
      for (int n : opt.objects) {
        // Refuses a missing or wrong model before any episode runs.
        const std::unique_ptr<Agent> made = makeAgentFor(opt, a, n);
        models[a][std::to_string(n)] = fileHash(modelPath(opt, a, n, actsAtAnyN(*made)));
      }
    }
  }
  for (const auto& [agent, values] : opt.params)
    if (std::find(opt.agents.begin(), opt.agents.end(), agent) == opt.agents.end())
      throw UserError("--param " + agent + "." + values.begin()->first + ": '" + agent +
                      "' is not among --agents");
  const std::string scene_path = opt.scene_path.empty() ? defaultSceneConfigPath() : opt.scene_path;
  const SceneConfig scene = loadSceneConfig(scene_path);

  // The instances: the kept sets, another stored set, or fresh ones from a seed.
  std::map<int, InstanceSet> sets;
  std::map<int, std::shared_ptr<const World>> worlds;
  const std::string dir = opt.instances_dir.empty()
                              ? std::string(ORTAMP_SOURCE_DIR) + "/bench/instances"
                              : opt.instances_dir;
  json instance_hashes = json::object();
  json max_actions = json::object();  // M_a per N, for the paper's count of attempts
  for (int n : opt.objects) {
    if (opt.fresh) {
      // The same kind as the kept sets: screened by the real checks and certified.
      std::fprintf(stderr, "generating %d certified instances for N = %d from seed %llu\n",
                   opt.episodes, n, static_cast<unsigned long long>(opt.seed));
      sets[n] = generateCertifiedSet(scene, n, opt.episodes, opt.seed, {}, nullptr);
    } else {
      sets[n] = readInstanceSetFile(scene, dir + "/" + instanceSetFileName(n));
      if (static_cast<int>(sets[n].instances.size()) < opt.episodes)
        throw UserError(dir + "/" + instanceSetFileName(n) + " has " +
                        std::to_string(sets[n].instances.size()) +
                        " instances, --episodes asks for " + std::to_string(opt.episodes));
    }
    std::string text;
    for (int i = 0; i < opt.episodes; ++i) text += instanceToJson(sets[n].instances[i]) + "\n";
    instance_hashes[std::to_string(n)] = contentHash(text);
    worlds[n] = std::make_shared<const World>(scene, n);
    max_actions[std::to_string(n)] = scene.env.max_actions > 0 ? scene.env.max_actions : n;
  }
  const json header = {
      {"ortamp_journal", 1},
      {"agents", opt.agents},
      {"objects", opt.objects},
      {"episodes", opt.episodes},
      {"instances",
       {{"source", opt.fresh ? "generated from seed " + std::to_string(opt.seed) : dir},
        {"hashes", instance_hashes}}},
      {"params", params_used},
      {"models", models},
      {"max_actions", max_actions},
      {"scene", {{"path", scene_path}, {"hash", contentHash(readJsonFile(scene_path).dump())}}}};

  prepareOutputFolder(opt);
  const std::string journal_path = opt.out + "/episodes.jsonl";
  std::map<EpisodeKey, EpisodeRecord> done;
  if (opt.resume) {
    std::ifstream in(journal_path);
    std::string line;
    if (in && std::getline(in, line)) {
      requireSameRun(parseJournalHeader(line, journal_path), header, journal_path);
      std::vector<std::string> lines;
      while (std::getline(in, line)) lines.push_back(line);
      for (size_t k = 0; k < lines.size(); ++k) {
        EpisodeRecord r;
        if (episodeFromJsonLine(lines[k], &r)) {
          done[{r.agent, r.num_objects, r.index}] = r;
        } else if (k + 1 < lines.size() || !lines[k].empty()) {
          // The last line cut short is what an interrupted run leaves; anything else is damage.
          std::fprintf(stderr, "warning: %s line %zu is %s: dropped, its episode runs again\n",
                       journal_path.c_str(), k + 2,
                       k + 1 < lines.size() ? "corrupt" : "cut short (an interrupted run)");
        }
      }
    }
  }
  // Rewrite the journal with the complete lines only, so a cut-off line never stays behind.
  {
    std::string text = header.dump() + "\n";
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
        // Per N: a learned agent holds the model for its N.
        auto& agent = agents[w.agent + "/" + std::to_string(w.n)];
        if (!agent) agent = makeAgentFor(opt, w.agent, w.n);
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
                       r.planning_ms, durationText(eta).c_str());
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
  writeBenchReports(opt, records, wall, header);
  return records;
}

}  // namespace ortamp
