// Micro benchmarks of the hot paths (Google Benchmark). Targets, from the issues:
//   instance generation N = 15: <= 1 ms; 640 x 480 offscreen render: >= 20 frames/s;
//   one collision pass over the full scene (robot, shelf, 15 objects): <= 20 us.
#include <benchmark/benchmark.h>

#include "sim/instance.h"
#include "sim/renderer.h"
#include "sim/world.h"

namespace {

const ortamp::SceneConfig& scene() {
  static const ortamp::SceneConfig s = ortamp::loadDefaultSceneConfig();
  return s;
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

}  // namespace

BENCHMARK_MAIN();
