// Micro benchmarks of the hot paths (Google Benchmark). Targets, from the issues:
//   instance generation N = 15: <= 1 ms; 640 x 480 offscreen render: >= 20 frames/s;
//   one collision pass over the full scene (robot, shelf, 15 objects): <= 20 us;
//   a full step of four sub-actions with real checks: median <= 5 ms, p99 <= 50 ms;
//   one IK solve with a warm start: median <= 100 us; at least 200 steps per second on one core;
//   hybrid_sac's act at N = 15: <= 50 us on one core (no autograd graph); the spot snapping a
//   relocation adds to act is timed alone (BM_NearestClearSpot).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "agents/learning/learning_agent.h"
#include "sim/model/instance.h"
#include "sim/motion/ik.h"
#include "sim/physics/renderer.h"
#include "sim/physics/world.h"
#include "sim/task/clear_spot.h"
#include "sim/task/env.h"

namespace {

const ortamp::SceneConfig& scene() {
  static const ortamp::SceneConfig s = ortamp::loadDefaultSceneConfig();
  return s;
}

// The kept N = 10 instance set that the bench runs on.
const ortamp::InstanceSet& keptSet10() {
  static const ortamp::InstanceSet set = ortamp::readInstanceSetFile(
      scene(), std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/n10.json");
  return set;
}

void BM_GenerateInstance(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(ortamp::generateInstance(scene(), n, seed++));
}
BENCHMARK(BM_GenerateInstance)->Arg(5)->Arg(10)->Arg(15)->Unit(benchmark::kMicrosecond);

void BM_CollisionPass(benchmark::State& state) {
  ortamp::World world(scene(), 15);
  ortamp::MjDataPtr d = world.makeData();
  world.setObjects(d.get(), ortamp::generateInstance(scene(), 15, 1).objects);
  int collisions = 0;
  for (auto _ : state) collisions += world.collide(d.get()).penetrating_contacts;
  benchmark::DoNotOptimize(collisions);
  state.counters["contacts"] = d->ncon;
}
BENCHMARK(BM_CollisionPass)->Unit(benchmark::kMicrosecond);

// The verdict the feasibility checks use: same answer as the full pass, fewer pairs.
void BM_CollisionVerdictFast(benchmark::State& state) {
  ortamp::World world(scene(), 15);
  ortamp::MjDataPtr d = world.makeData();
  world.setObjects(d.get(), ortamp::generateInstance(scene(), 15, 1).objects);
  int collisions = 0;
  const double tolerance_m = world.scene().env.collision_tolerance_m;
  for (auto _ : state) collisions += world.inCollision(d.get(), tolerance_m);
  benchmark::DoNotOptimize(collisions);
  state.counters["pairs"] = static_cast<double>(world.candidatePairs());
}
BENCHMARK(BM_CollisionVerdictFast)->Unit(benchmark::kMicrosecond);

void BM_Render640x480(benchmark::State& state) {
  ortamp::World world(scene(), 15);
  ortamp::MjDataPtr d = world.makeData();
  world.setObjects(d.get(), ortamp::generateInstance(scene(), 15, 1).objects);
  ortamp::OffscreenRenderer renderer(world, 640, 480);
  const ortamp::CameraSpec cam = ortamp::defaultCamera(scene(), ortamp::View::kFront);
  for (auto _ : state) benchmark::DoNotOptimize(renderer.render(d.get(), cam));
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Render640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

// A warm-started side-grasp IK: the seed is the solution 1 cm away along the approach line. The
// base stands near the shelf, where the whole board is in reach (from the nominal base the back
// rows are at the edge of reach, and a step's IK rarely works there).
void BM_IkWarmStart(benchmark::State& state) {
  const ortamp::SceneConfig& s = scene();
  const ortamp::BasePose base{s.base.x_max_m - 0.02};
  ortamp::IkOptions opts;
  opts.max_restarts = 64;
  const ortamp::PandaIk cold(s.arm, s.gripper, opts);
  const ortamp::PandaIk ik(s.arm, s.gripper);
  std::vector<std::pair<ortamp::GraspPose, ortamp::ArmQ>> cases;
  for (double x = 0.85; x <= 1.15; x += 0.05)
    for (double y = -0.3; y <= 0.3; y += 0.1) {
      ortamp::GraspPose g{{x, y, s.shelf.board_top_z_m + s.object.grasp_height_m}, 0.0};
      const ortamp::IkResult r = cold.solve(g, base, s.arm.q_home_rad);
      if (!r.success) continue;
      g.tcp_world_m.x() -= 0.01;
      cases.emplace_back(g, r.q_rad);
    }
  size_t i = 0;
  int failed = 0;
  for (auto _ : state) {
    const auto& c = cases[i++ % cases.size()];
    failed += !ik.solve(c.first, base, c.second).success;
  }
  state.counters["failed"] = failed;
}
BENCHMARK(BM_IkWarmStart)->Unit(benchmark::kMicrosecond);

// Full steps that run all four sub-actions successfully (relocating an obstacle), timed one by
// one so the median and the 99th percentile come out. The pool: every obstacle of the first
// instances of the N = 10 set, moved to spots on a grid; only steps whose four checks all pass
// count, since a failed check ends the step early.
void BM_EnvFullStep(benchmark::State& state) {
  const ortamp::InstanceSet& set = keptSet10();
  ortamp::Env env(std::make_shared<const ortamp::World>(scene(), 10));
  std::vector<double> ms;
  int attempts = 0;
  double checks = 0, iks = 0;
  for (auto _ : state) {
    for (;;) {
      const int k = attempts++;
      const ortamp::Instance& inst = set.instances[(k / 9) % set.instances.size()];
      env.reset(inst, static_cast<uint64_t>(k));
      ortamp::Action a;
      a.object = 1 + k % 9;
      a.base = {0.0, 0.0};
      a.place = {-0.9 + 0.45 * (k % 5), -0.9 + 0.3 * (k % 7)};
      const ortamp::StepResult r = env.step(a);
      if (r.info.failure == ortamp::Failure::kNone) {
        ms.push_back(1000.0 * r.info.env_seconds);
        checks += r.info.collision_checks;
        iks += r.info.ik_solves;
        break;
      }
    }
  }
  std::sort(ms.begin(), ms.end());
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
  state.counters["checks_per_step"] = checks / ms.size();
  state.counters["ik_per_step"] = iks / ms.size();
  state.counters["success_share"] = static_cast<double>(ms.size()) / attempts;
}
BENCHMARK(BM_EnvFullStep)->Unit(benchmark::kMillisecond)->Iterations(300);

// What a training loop sees: uniformly random actions (most fail one of the checks and end the
// step early) on episodes of the N = 10 set, resetting when an episode ends. `steps_per_s` is
// for one core, from the time the environment reports for its steps (resets excluded); the
// issue asks for at least 200.
void BM_EnvRandomActions(benchmark::State& state) {
  const ortamp::InstanceSet& set = keptSet10();
  ortamp::Env env(std::make_shared<const ortamp::World>(scene(), 10));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int episode = 0, steps = 0, successes = 0;
  double env_seconds = 0;
  env.reset(set.instances[0], 0);
  for (auto _ : state) {
    ortamp::Action a;
    a.object = static_cast<int>(rng() % 10);
    a.base = {unit(rng), unit(rng)};
    a.place = {unit(rng), unit(rng)};
    const ortamp::StepResult r = env.step(a);
    ++steps;
    successes += r.info.failure == ortamp::Failure::kNone;
    env_seconds += r.info.env_seconds;
    if (r.terminated || r.truncated) {
      ++episode;
      env.reset(set.instances[episode % set.instances.size()], static_cast<uint64_t>(episode));
    }
  }
  state.counters["steps_per_s"] = steps / env_seconds;
  state.counters["mean_ms"] = 1000.0 * env_seconds / steps;
  state.counters["success_share"] = static_cast<double>(successes) / steps;
}
BENCHMARK(BM_EnvRandomActions)->Unit(benchmark::kMillisecond)->Iterations(2000);

}  // namespace

// A learned agent with `params` set, freshly initialised for N objects (seed 1).
std::unique_ptr<ortamp::Agent> initializedAgent(const std::string& name, int n,
                                                const std::map<std::string, double>& params) {
  std::unique_ptr<ortamp::Agent> agent = ortamp::AgentRegistry::instance().make(name);
  for (const auto& [key, value] : params) agent->setParam(key, value);
  dynamic_cast<ortamp::LearningAgent&>(*agent).initialize(n, 1);
  return agent;
}

// A learned agent's update on a replay filled with 1000 copies of one transition (the cost of a
// gradient step does not depend on the data), timed per learn() call.
void timeUpdates(benchmark::State& state, const std::string& name, int n,
                 std::map<std::string, double> params) {
  params["learning_starts"] = 0;
  std::unique_ptr<ortamp::Agent> agent = initializedAgent(name, n, params);
  auto& learned = dynamic_cast<ortamp::LearningAgent&>(*agent);
  ortamp::Env env(std::make_shared<const ortamp::World>(scene(), n));
  const ortamp::Observation obs = env.reset(3);
  for (int i = 0; i < 1000; ++i) learned.remember(obs, learned.explore(obs), -1.0, obs, false);
  for (auto _ : state) benchmark::DoNotOptimize(learned.learn());
}

// hybrid_sac's act: one actor forward on a 2N state (weights as initialised: the cost of the
// forward does not depend on their values), and the snap of its spot when the object chosen is
// not the target. The snap's search depends on the board and on the object chosen, so the calls
// cycle through 16 boards. Arg 0: N; arg 1: eval_mode (1 argmax, 0 sample); arg 2: snap_spot (1
// shipped, 0 the forward alone).
void BM_HybridSacAct(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::unique_ptr<ortamp::Agent> agent =
      initializedAgent("hybrid_sac", n,
                       {{"eval_mode", static_cast<double>(state.range(1))},
                        {"snap_spot", static_cast<double>(state.range(2))}});
  ortamp::Env env(std::make_shared<const ortamp::World>(scene(), n));
  std::vector<ortamp::Observation> boards;
  for (uint64_t seed = 1; seed <= 16; ++seed) boards.push_back(env.reset(seed));
  size_t next = 0;
  for (auto _ : state) {
    agent->reset(1);  // a fresh episode: eval_mode 3 remembers nothing from another board
    benchmark::DoNotOptimize(agent->act(boards[next]));
    next = (next + 1) % boards.size();
  }
}
BENCHMARK(BM_HybridSacAct)
    ->Args({15, 1, 1})
    ->Args({15, 0, 1})
    ->Args({15, 1, 0})
    ->Args({5, 1, 1})
    ->Args({5, 1, 0})
    ->Unit(benchmark::kMicrosecond);

// hybrid_sac's spot snapping (snap_spot = 1) at N = 15: the nearest spot clear of the 14 objects
// not moved, wanted at another object's centre (never clear, so every candidate is tried).
// Each iteration moves a different object onto the next one's centre. Argument: snap_approach_m
// in mm (0: circles only; 95: also the strip behind each of the 14, as the shipped setting).
void BM_NearestClearSpot(benchmark::State& state) {
  ortamp::Env env(std::make_shared<const ortamp::World>(scene(), 15));
  const ortamp::Observation obs = env.reset(3);
  const double keep_out = 2 * obs.object_radius_m + obs.object_clearance_m;
  const double approach_m = static_cast<double>(state.range(0)) / 1000.0;
  const ortamp::SpotBox box{obs.place_x_min_m, obs.place_x_max_m, obs.place_y_min_m,
                            obs.place_y_max_m};
  const size_t n = obs.positions.size();
  size_t moved = 0;
  for (auto _ : state) {
    std::vector<ortamp::ObjectXY> others;
    std::vector<ortamp::SpotBox> shadows;
    for (size_t i = 0; i < n; ++i) {
      if (i == moved) continue;
      const ortamp::ObjectXY& o = obs.positions[i];
      others.push_back(o);
      if (approach_m > 0)
        shadows.push_back({o.x_m, box.x_max_m + 1, o.y_m - approach_m, o.y_m + approach_m});
    }
    benchmark::DoNotOptimize(
        ortamp::nearestClearSpot(others, obs.positions[(moved + 1) % n], keep_out, box, shadows));
    moved = (moved + 1) % n;
  }
}
BENCHMARK(BM_NearestClearSpot)->Arg(0)->Arg(95)->Unit(benchmark::kMicrosecond);

// One hybrid_sac update (critics, actor, both temperatures, Polyak) with the shipped settings:
// what a training step costs beside the environment's step.
void BM_HybridSacUpdate(benchmark::State& state) {
  timeUpdates(state, "hybrid_sac", static_cast<int>(state.range(0)), {});
}
BENCHMARK(BM_HybridSacUpdate)->Arg(5)->Arg(15)->Unit(benchmark::kMillisecond);

// dore's settings of a benchmark: arg 1 the cell size in mm (80: 4 x 9 cells, 40: 8 x 18), arg 2
// the channels of each convolution (16, the shipped width, or 32).
std::map<std::string, double> doreSettings(const benchmark::State& state) {
  return {{"cell_m", static_cast<double>(state.range(1)) / 1000.0},
          {"conv_channels", static_cast<double>(state.range(2))}};
}

// dore's act: network 1 on the grid map, then network 2 (untrained weights: the cost does not
// depend on their values). Arg 0: N.
void BM_DoreAct(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::unique_ptr<ortamp::Agent> agent = initializedAgent("dore", n, doreSettings(state));
  ortamp::Env env(std::make_shared<const ortamp::World>(scene(), n));
  const ortamp::Observation obs = env.reset(3);
  for (auto _ : state) {
    agent->reset(1);  // a fresh choice each time, not the memory of a failed one
    benchmark::DoNotOptimize(agent->act(obs));
  }
}
BENCHMARK(BM_DoreAct)
    ->Args({5, 80, 16})
    ->Args({15, 80, 16})
    ->Args({5, 40, 16})
    ->Args({15, 40, 16})
    ->Args({15, 80, 32})
    ->Unit(benchmark::kMicrosecond);

// One dore update (both Q-networks, batch of the shipped size): its training cost per step.
void BM_DoreUpdate(benchmark::State& state) {
  timeUpdates(state, "dore", static_cast<int>(state.range(0)), doreSettings(state));
}
BENCHMARK(BM_DoreUpdate)
    ->Args({5, 80, 16})
    ->Args({15, 80, 16})
    ->Args({5, 40, 16})
    ->Args({15, 40, 16})
    ->Args({15, 80, 32})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
