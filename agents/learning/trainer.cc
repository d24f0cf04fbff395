#include "agents/learning/trainer.h"

#include <sys/stat.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <memory>
#include <sstream>

#include "agents/learning/learning_agent.h"
#include "sim/common/duration_text.h"
#include "sim/common/errors.h"
#include "sim/common/json_io.h"
#include "sim/common/random.h"
#include "sim/model/instance.h"
#include "sim/model/scene_config.h"
#include "sim/task/env.h"
#include "sim/task/instance_certificate.h"

namespace ortamp {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

const char* kLogHeader =
    "episode,step,length,reward,success,alpha_d,alpha_c,critic_loss,actor_loss,instance_seed";
// A run over a mix of N also logs each episode's N.
const char* kMixedLogHeader =
    "episode,step,length,reward,success,alpha_d,alpha_c,critic_loss,actor_loss,instance_seed,"
    "objects";

bool fileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// The loop's own state, saved inside the agent's checkpoint.
struct LoopState {
  int64_t step = 0;
  int64_t episode = 0;
  int64_t draws = 0;  // instances drawn (screened-out draws included)
  double seconds = 0;
  uint64_t seed = 0;
  std::string init_from;   // the model the run started from (empty: fresh networks)
  std::vector<int> mix;    // the N episodes draw from (empty in runs at one N)
  std::deque<int> recent;  // success of the last 100 episodes
  std::deque<double> recent_reward;

  std::string toJson() const {
    return json{{"step", step},
                {"episode", episode},
                {"draws", draws},
                {"seconds", seconds},
                {"seed", std::to_string(seed)},
                {"init_from", init_from},
                {"objects", mix},
                {"recent", recent},
                {"recent_reward", recent_reward}}
        .dump();
  }
  static LoopState fromJson(const std::string& text, const std::string& path) {
    LoopState s;
    try {
      const json j = json::parse(text);
      s.step = j.at("step").get<int64_t>();
      s.episode = j.at("episode").get<int64_t>();
      s.draws = j.at("draws").get<int64_t>();
      s.seconds = j.at("seconds").get<double>();
      s.seed = std::stoull(j.at("seed").get<std::string>());
      s.init_from = j.value("init_from", std::string());  // absent in runs made before it
      if (j.contains("objects")) s.mix = j.at("objects").get<std::vector<int>>();
      for (int v : j.at("recent")) s.recent.push_back(v);
      for (double v : j.at("recent_reward")) s.recent_reward.push_back(v);
    } catch (const std::exception& e) {
      throw UserError(path + ": the training loop's state is damaged (" + e.what() + ")");
    }
    return s;
  }
};

double mean(const std::deque<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
double rate(const std::deque<int>& v) {
  double s = 0;
  for (int x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

// The log keeps the rows of the episodes the checkpoint holds, so a resumed run continues it
// without a gap or a duplicate.
void truncateLog(const std::string& path, int64_t episodes, const char* header) {
  std::ifstream in(path);
  if (!in) throw UserError(path + ": missing beside the checkpoint (cannot resume the log)");
  std::string line, text;
  if (!std::getline(in, line) || line != header)
    throw UserError(path + ": not a training log (its header differs)");
  text = line + "\n";
  for (int64_t k = 0; k < episodes; ++k) {
    if (!std::getline(in, line))
      throw UserError(path + ": holds fewer episodes than the checkpoint (" + std::to_string(k) +
                      " of " + std::to_string(episodes) + ")");
    text += line + "\n";
  }
  writeFileAtomically(path, text);
}

}  // namespace

uint64_t trainingInstanceSeed(uint64_t seed, int num_objects, int64_t episode) {
  return splitmix64(instanceSeed(seed, num_objects, static_cast<int>(episode % (1LL << 30))) ^
                    (0x747261696e696e67ULL + static_cast<uint64_t>(episode >> 30)));
}

namespace {

// The text of a list of N: "5" or "2,5,10".
std::string listText(const std::vector<int>& v) {
  std::string s;
  for (int n : v) s += (s.empty() ? "" : ",") + std::to_string(n);
  return s;
}

}  // namespace

TrainSummary runTraining(const TrainOptions& opt) {
  if (opt.num_objects < 1) throw UserError("--objects must be at least 1");
  for (int n : opt.objects)
    if (n < 1) throw UserError("--objects must be at least 1, got " + std::to_string(n));
  const bool mixed = opt.objects.size() > 1;
  if (opt.steps < 0 || (opt.steps == 0 && opt.init_from.empty()))
    throw UserError(
        "--steps must be at least 1 (0 only with --init-from: the starting model as it is)");
  if (opt.out.empty()) throw UserError("--out is required");
  if (!(opt.checkpoint_seconds > 0)) throw UserError("--checkpoint-seconds must be positive");
  const AgentRegistry& registry = AgentRegistry::instance();
  std::unique_ptr<Agent> base = registry.make(opt.agent);
  auto* agent = dynamic_cast<LearningAgent*>(base.get());
  if (!agent) {
    std::string learned;
    for (const AgentInfo& info : registry.all())
      if (info.make()->learned()) learned += (learned.empty() ? "" : ", ") + info.name;
    throw UserError("agent '" + opt.agent + "' is not a learned agent (learned agents: " +
                    (learned.empty() ? "none" : learned) + ")");
  }
  if (mixed && !agent->anyNumberOfObjects())
    throw UserError("agent '" + opt.agent + "' trains for one N: --objects takes one value (got " +
                    listText(opt.objects) + ")");
  const std::vector<int> mix = mixed ? opt.objects : std::vector<int>{opt.num_objects};
  const char* log_header = mixed ? kMixedLogHeader : kLogHeader;
  for (const auto& [name, value] : opt.params) agent->setParam(name, value);
  const std::string scene_path = opt.scene_path.empty() ? defaultSceneConfigPath() : opt.scene_path;
  const SceneConfig scene = loadSceneConfig(scene_path);

  const std::string ckpt = opt.out + "/checkpoint.pt";
  const std::string log_path = opt.out + "/train_log.csv";
  const std::string run_path = opt.out + "/train_run.json";
  LoopState st;
  if (opt.resume) {
    if (!fileExists(ckpt)) throw UserError(ckpt + ": no checkpoint to resume from");
    st = LoopState::fromJson(agent->loadCheckpoint(ckpt), ckpt);
    if (!agent->anyNumberOfObjects() && agent->numObjects() != opt.num_objects)
      throw UserError(ckpt + ": a checkpoint for N = " + std::to_string(agent->numObjects()) +
                      ", not for --objects " + std::to_string(opt.num_objects));
    const std::vector<int> stored = st.mix.empty() ? std::vector<int>{opt.num_objects} : st.mix;
    if (agent->anyNumberOfObjects() && stored != mix)
      throw UserError(ckpt + ": a run over --objects " + listText(stored) + ", not " +
                      listText(mix));
    if (st.seed != opt.seed)
      throw UserError(ckpt + ": trained with --seed " + std::to_string(st.seed) + ", not " +
                      std::to_string(opt.seed));
    for (const auto& [name, value] : opt.params)
      for (const AgentParam& p : agent->params())
        if (p.name == name && p.value != value)
          throw UserError(ckpt + ": trained with " + name + " = " + json(p.value).dump() +
                          ", --param asks for " + json(value).dump() +
                          " (a resumed run keeps its parameters)");
    if (!opt.init_from.empty() && opt.init_from != st.init_from)
      throw UserError(
          ckpt + ": started from " +
          (st.init_from.empty() ? std::string("fresh networks") : "--init-from " + st.init_from) +
          ", not --init-from " + opt.init_from);
    truncateLog(log_path, st.episode, log_header);
  } else {
    if (fileExists(ckpt) || fileExists(log_path))
      throw UserError(opt.out + " already holds a training run: give --resume or another --out");
    agent->initialize(*std::max_element(mix.begin(), mix.end()), opt.seed);
    agent->setTrainingObjects(mix);
    if (!opt.init_from.empty()) agent->startFrom(opt.init_from);  // before anything is written
    makeDirectories(opt.out);
    st.seed = opt.seed;
    st.init_from = opt.init_from;
    if (mixed) st.mix = mix;
    writeFileAtomically(log_path, std::string(log_header) + "\n");
  }
  {
    json params = json::object();
    for (const AgentParam& p : agent->params()) params[p.name] = p.value;
    const json run = {
        {"agent", opt.agent},       {"objects", mixed ? json(mix) : json(opt.num_objects)},
        {"steps", opt.steps},       {"seed", opt.seed},
        {"screen", opt.screen},     {"params", params},
        {"scene", scene_path},      {"command", opt.command_line},
        {"init_from", st.init_from}};
    writeFileAtomically(run_path, run.dump(2) + "\n");
  }

  // One world and environment per N of the mix (a World is compiled for its N).
  std::map<int, std::unique_ptr<Env>> envs;
  for (int n : mix) envs[n] = std::make_unique<Env>(std::make_shared<const World>(scene, n));
  CertifyOptions screen_options;
  std::FILE* log = std::fopen(log_path.c_str(), "a");
  if (!log) throw UserError(log_path + ": cannot append");
  const auto t0 = Clock::now();
  const double seconds_before = st.seconds;
  const int64_t step_before = st.step;
  auto last_ckpt = t0, last_progress = t0;
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  const auto checkpoint = [&] {
    std::fflush(log);
    st.seconds = seconds_before + elapsed();
    agent->saveCheckpoint(ckpt, st.toJson());
    last_ckpt = Clock::now();
  };
  LearnStats stats = agent->current();
  const auto progress = [&](bool final_line) {
    const double el = elapsed();
    const double rate_sps = static_cast<double>(st.step - step_before) / std::max(el, 1e-9);
    const double eta = static_cast<double>(opt.steps - st.step) / std::max(rate_sps, 1e-9);
    std::fprintf(stderr,
                 "train %s N=%s: step %lld/%lld, %.0f steps/s, %lld episodes, reward %.2f, "
                 "success %.0f%% (last %zu), alpha_d %.3g, alpha_c %.3g, %s\n",
                 opt.agent.c_str(), listText(mix).c_str(), static_cast<long long>(st.step),
                 static_cast<long long>(opt.steps), rate_sps, static_cast<long long>(st.episode),
                 mean(st.recent_reward), 100.0 * rate(st.recent), st.recent.size(), stats.alpha_d,
                 stats.alpha_c, final_line ? "done" : ("ETA " + durationText(eta)).c_str());
    std::fflush(stderr);
  };

  try {
    // A first checkpoint at once, so a run killed early can still be resumed.
    if (!opt.resume) checkpoint();
    while (st.step < opt.steps) {
      // The episode's N: drawn from the episode's index in a mix, so a resumed run draws the same.
      const int n =
          mixed ? mix[splitmix64(opt.seed ^ (0x6d6978ULL + static_cast<uint64_t>(st.episode))) %
                      mix.size()]
                : opt.num_objects;
      Env& env = *envs.at(n);
      Instance inst;
      for (int tries = 0;; ++tries) {
        if (tries >= 1000)
          throw UserError(
              "training: 1000 draws in a row were screened out (the scene leaves no "
              "blocked target?)");
        inst = generateInstance(scene, n, trainingInstanceSeed(opt.seed, n, st.draws++));
        if (!opt.screen || !targetGraspableAtStart(env, inst, screen_options)) break;
      }
      const uint64_t episode_seed = splitmix64(inst.seed ^ 0x657069736f6465ULL);
      Observation obs = env.reset(inst, episode_seed);
      agent->reset(episode_seed);  // the Agent contract: at the start of every episode
      double reward = 0;
      int length = 0;
      bool success = false;
      while (!env.done()) {
        const Action a = agent->explore(obs);
        StepResult r = env.step(a);
        agent->remember(obs, a, r.reward, r.observation, r.terminated);
        const LearnStats s = agent->learn();
        if (s.updated) stats = s;
        reward += r.reward;
        ++length;
        ++st.step;
        success = r.terminated;
        obs = std::move(r.observation);
      }
      if (!stats.updated) stats = agent->current();
      ++st.episode;
      st.recent.push_back(success ? 1 : 0);
      st.recent_reward.push_back(reward);
      if (st.recent.size() > 100) {
        st.recent.pop_front();
        st.recent_reward.pop_front();
      }
      std::fprintf(log, "%lld,%lld,%d,%.6g,%d,%.6g,%.6g,%.6g,%.6g,%llu",
                   static_cast<long long>(st.episode), static_cast<long long>(st.step), length,
                   reward, success ? 1 : 0, stats.alpha_d, stats.alpha_c, stats.critic_loss,
                   stats.actor_loss, static_cast<unsigned long long>(inst.seed));
      if (mixed) std::fprintf(log, ",%d", n);
      std::fputc('\n', log);
      const auto now = Clock::now();
      if (std::chrono::duration<double>(now - last_ckpt).count() >= opt.checkpoint_seconds)
        checkpoint();
      if (opt.progress && std::chrono::duration<double>(now - last_progress).count() >= 15) {
        progress(false);
        last_progress = now;
      }
    }
    checkpoint();
  } catch (...) {
    std::fclose(log);
    throw;
  }
  std::fclose(log);
  agent->save(opt.out + "/model.pt");
  if (opt.progress) progress(true);
  if (opt.plots && st.episode == 0) {
    std::fprintf(stderr, "no episode was run: no curves to draw\n");
  } else if (opt.plots) {
    const std::string cmd = "/usr/bin/python3 '" + std::string(ORTAMP_SOURCE_DIR) +
                            "/scripts/plot_training.py' '" + log_path + "' '" + opt.out +
                            "/curves.png' >/dev/null";
    const int rc = std::system(cmd.c_str());
    if (rc != 0)
      std::fprintf(stderr, "warning: curves not drawn (scripts/plot_training.py exited with %d)\n",
                   rc);
  }
  TrainSummary out;
  out.steps = st.step;
  out.episodes = static_cast<int>(st.episode);
  out.success_last_100 = rate(st.recent);
  out.seconds = st.seconds;
  return out;
}

}  // namespace ortamp
