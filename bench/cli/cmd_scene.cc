// Subcommands that make and look at instances: `instances`, `export`, `render`.
#include <cstdio>
#include <memory>

#include "bench/cli/commands.h"
#include "bench/cli/instance_source.h"
#include "sim/common/errors.h"
#include "sim/common/json_io.h"
#include "sim/model/scene_builder.h"
#include "sim/physics/renderer.h"
#include "sim/task/instance_certificate.h"

namespace ortamp::cli {

Runner addInstancesCommand(CLI::App& app) {
  struct Opts {
    std::string objects = "5,10,15";
    int count = 50;
    uint64_t seed = 2023;
    std::string out;
    bool allow_graspable = false;
    int max_queries = certificateSearchOptions().max_queries;
    int episode_seeds = CertifyOptions().episode_seeds;
    SceneOption scene;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("--objects", o->objects, "comma-separated object counts N (default 5,10,15)");
  app.add_option("--count", o->count, "instances per N (default 50)")->check(atLeast(1));
  app.add_option("--seed", o->seed, "seed of the sets (default 2023)")->check(seedValue());
  app.add_option("--out", o->out, "output folder (one nNN.json per N)")->required();
  app.add_option("--queries", o->max_queries,
                 "certificate search: feasibility queries per search (default " +
                     std::to_string(certificateSearchOptions().max_queries) + ")")
      ->check(atLeast(1));
  app.add_option("--episode-seeds", o->episode_seeds,
                 "certificate search: episode seeds tried per instance before it is called "
                 "uncertified (default " +
                     std::to_string(CertifyOptions().episode_seeds) + ")")
      ->check(atLeast(1));
  app.add_flag("--allow-graspable", o->allow_graspable,
               "geometric draws only: no screening by the real checks, no certificates, the "
               "target may be graspable at the start");
  o->scene.addOption(app);
  return [o] {
    const SceneConfig scene = o->scene.load();
    const std::vector<int> counts = parseIntList(o->objects, "--objects");
    const std::string seed = std::to_string(o->seed);
    for (int n : counts)
      if (n < 2 && !o->allow_graspable)
        throw UserError("--objects " + std::to_string(n) +
                        ": with one object nothing can block the target, and by default every "
                        "instance's target is blocked (--seed " +
                        seed +
                        "); give --allow-graspable to keep instances whose target is graspable");
    checkOutputFolder(o->out, "--out");
    makeDirectories(o->out);
    for (int n : counts) {
      InstanceSet set;
      const std::string path = o->out + "/" + instanceSetFileName(n);
      try {
        if (o->allow_graspable) {
          GeneratorOptions gen;
          gen.require_target_blocked = false;
          set = generateInstanceSet(scene, n, o->count, o->seed, gen);
        } else {
          CertifyOptions copt;
          copt.search.max_queries = o->max_queries;
          copt.episode_seeds = o->episode_seeds;
          CertifiedSetStats st;
          set = generateCertifiedSet(
              scene, n, o->count, o->seed, copt, &st, [&](int i, const Instance& inst) {
                std::fprintf(stderr, "\r[N = %d] %d/%d instances, %d certified  ", n, i + 1,
                             o->count, st.certified);
                (void)inst;
              });
          std::fprintf(stderr,
                       "\n[N = %d] %d candidates drawn: %d graspable at the start, %d provably "
                       "unsolvable (rejected); kept %d: %d certified, %d uncertified (solvability "
                       "unknown)\n",
                       n, st.drawn, st.graspable_at_start, st.unsolvable, o->count, st.certified,
                       st.uncertified);
        }
      } catch (const UserError& e) {
        throw UserError(std::string(e.what()) + " (--objects " + std::to_string(n) + " --seed " +
                        seed + ")");
      }
      writeInstanceSetFile(set, path);
      std::fprintf(stderr, "wrote %s: %d instances, N = %d, seed %llu\n", path.c_str(), o->count, n,
                   static_cast<unsigned long long>(o->seed));
    }
    return 0;
  };
}

Runner addExportCommand(CLI::App& app) {
  struct Opts {
    InstanceSource source;
    SceneOption scene;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  o->source.addOptions(app);
  o->scene.addOption(app);
  app.add_option("--out", o->out, "MJCF file to write")->required();
  return [o] {
    checkOutputFile(o->out, "--out", ".xml");
    const SceneConfig scene = o->scene.load();
    const Instance inst = o->source.load(scene);
    const std::string xml = buildSceneXml(scene, inst);
    // Compile once before writing, so a broken export never reaches the user's tools.
    mj_deleteModel(compileMjcf(xml, o->out));
    writeFileAtomically(o->out, xml);
    std::fprintf(stderr, "wrote %s (%d objects)\n", o->out.c_str(), inst.numObjects());
    return 0;
  };
}

Runner addRenderCommand(CLI::App& app) {
  struct Opts {
    InstanceSource source;
    SceneOption scene;
    std::string out;
    std::string view = "front";
    int width = 640, height = 480;
    std::vector<double> lookat;
    double distance = 0, azimuth = 0, elevation = 0;
    bool has_distance = false, has_azimuth = false, has_elevation = false;
  };
  auto o = std::make_shared<Opts>();
  o->source.addOptions(app);
  o->scene.addOption(app);
  app.add_option("--out", o->out, "PNG file to write")->required();
  app.add_option("--view", o->view, "camera preset: front (like the paper's Fig. 6) or top")
      ->check(CLI::IsMember({"front", "top"}));
  app.add_option("--width", o->width, "image width in pixels (default 640)")
      ->check(CLI::Range(16, 8192));
  app.add_option("--height", o->height, "image height in pixels (default 480)")
      ->check(CLI::Range(16, 8192));
  app.add_option("--lookat", o->lookat, "camera target x,y,z in metres")
      ->delimiter(',')
      ->expected(3);
  app.add_option("--distance", o->distance, "camera distance in metres")
      ->check(positiveNumber())
      ->each([o](const std::string&) { o->has_distance = true; });
  app.add_option("--azimuth", o->azimuth, "camera azimuth in degrees")
      ->check(numberIn(-360, 360))
      ->each([o](const std::string&) { o->has_azimuth = true; });
  app.add_option("--elevation", o->elevation, "camera elevation in degrees")
      ->check(numberIn(-90, 90))
      ->each([o](const std::string&) { o->has_elevation = true; });
  return [o] {
    checkOutputFile(o->out, "--out", ".png");
    const SceneConfig scene = o->scene.load();
    const Instance inst = o->source.load(scene);
    World world(scene, inst.numObjects());
    MjDataPtr d = world.makeData();
    world.setObjects(d.get(), inst.objects);
    CameraSpec cam = defaultCamera(scene, parseView(o->view));
    if (o->lookat.size() == 3) cam.lookat_m = {o->lookat[0], o->lookat[1], o->lookat[2]};
    if (o->has_distance) cam.distance_m = o->distance;
    if (o->has_azimuth) cam.azimuth_deg = o->azimuth;
    if (o->has_elevation) cam.elevation_deg = o->elevation;
    OffscreenRenderer renderer(world, o->width, o->height);
    writePng(renderer.render(d.get(), cam), o->out);
    std::fprintf(stderr, "wrote %s (%d x %d, %s view)\n", o->out.c_str(), o->width, o->height,
                 o->view.c_str());
    return 0;
  };
}

}  // namespace ortamp::cli
