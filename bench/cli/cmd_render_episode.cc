// `ortamp render-episode`: runs an agent on one instance and renders the robot at its planned
// configurations, one PNG per sub-action (like the paper's Fig. 8), plus a contact sheet and
// steps.jsonl (one line per step: the action, the chosen object, the spot, the outcome and the
// frames that show it). The default view is from the top, where every object is visible; each
// tile rings the chosen object (amber) and marks its relocation spot (magenta cross); captions
// wrap instead of being cut.
#include <dirent.h>

#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "agents/agent.h"
#include "bench/bench_runner.h"
#include "bench/cli/commands.h"
#include "bench/cli/instance_source.h"
#include "bench/snapshot.h"
#include "sim/common/errors.h"
#include "sim/common/json_io.h"
#include "sim/physics/renderer.h"
#include "sim/task/env.h"

namespace ortamp::cli {
namespace {

struct Frame {
  cv::Mat image;
  std::string caption;
};

cv::Mat contactSheet(const std::vector<Frame>& frames, int columns) {
  const int w = frames[0].image.cols / 2, h = frames[0].image.rows / 2;
  const int rows = (static_cast<int>(frames.size()) + columns - 1) / columns;
  cv::Mat sheet(rows * h, columns * w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < frames.size(); ++i) {
    cv::Mat small;
    cv::resize(frames[i].image, small, {w, h}, 0, 0, cv::INTER_AREA);
    small.copyTo(sheet(
        cv::Rect(static_cast<int>(i % columns) * w, static_cast<int>(i / columns) * h, w, h)));
  }
  return sheet;
}

// A longer earlier episode in the same folder must not leave its last frames beside this one's.
void removeStaleFrames(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  std::vector<std::string> stale;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    const bool frame = name.size() > 10 && name.rfind("frame_", 0) == 0 &&
                       name.compare(name.size() - 4, 4, ".png") == 0 &&
                       name.find_first_not_of("0123456789", 6) == name.size() - 4;
    if (frame || name == "contact_sheet.png" || name == "steps.jsonl") stale.push_back(name);
  }
  ::closedir(d);
  for (const std::string& name : stale)
    if (std::remove((dir + "/" + name).c_str()) != 0)
      throw UserError(dir + "/" + name + ": cannot remove the earlier episode's file");
}

}  // namespace

Runner addRenderEpisodeCommand(CLI::App& app) {
  struct Opts {
    std::string agent;
    InstanceSource source;
    SceneOption scene;
    std::string out;
    uint64_t episode_seed = 0;
    int width = 800, height = 600;
    std::string view = "top";
    std::vector<std::string> params;
    std::string models;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("--agent", o->agent, "agent to run (see ortamp agents)")->required();
  o->source.addOptions(app);
  o->scene.addOption(app);
  app.add_option("--out", o->out, "output folder (created)")->required();
  app.add_option("--episode-seed", o->episode_seed,
                 "seed of the agent and the planners (default 0)")
      ->check(seedValue());
  app.add_option("--width", o->width, "frame width (default 800)")->check(CLI::Range(64, 4096));
  app.add_option("--height", o->height, "frame height (default 600)")->check(CLI::Range(64, 4096));
  app.add_option("--param", o->params,
                 "agent setting AGENT.NAME=VALUE, repeatable (see ortamp agents --params)");
  app.add_option("--models", o->models,
                 "learned agents' models: DIR/AGENT/nNN/model.pt (default: results/models)");
  app.add_option("--view", o->view, "top (default: every object visible) or front")
      ->check(CLI::IsMember({"front", "top"}));
  return [o] {
    checkOutputFolder(o->out, "--out");
    const SceneConfig scene = o->scene.load();
    const Instance inst = o->source.load(scene);
    BenchOptions bench;  // how the bench makes an agent: its --param, a learned agent's model
    bench.models_dir = o->models;
    for (const std::string& p : o->params) parseParamAssignment(p, "--param", &bench.params);
    for (const auto& [name, values] : bench.params)
      if (name != o->agent)
        throw UserError("--param " + name + "." + values.begin()->first + ": '" + name +
                        "' is not the --agent");
    std::unique_ptr<Agent> agent = makeAgentFor(bench, o->agent, inst.numObjects());
    makeDirectories(o->out);
    removeStaleFrames(o->out);
    auto world = std::make_shared<const World>(scene, inst.numObjects());
    Env env(world);
    env.setRecordMotions(true);
    Observation obs = env.reset(inst, o->episode_seed);
    agent->reset(o->episode_seed);
    OffscreenRenderer renderer(*world, o->width, o->height);
    CameraSpec camera = defaultCamera(scene, parseView(o->view));
    if (o->view == "top") {
      // Closer than `render`'s top view and turned a quarter (the robot left, the shelf right),
      // so the landscape tile holds the shelf large and the arm's reach beside it.
      camera.lookat_m[0] = scene.shelf.front_x_m - 0.02;
      camera.distance_m = 1.5;
      camera.azimuth_deg = 90;
    }
    MjDataPtr d = world->makeData();
    std::vector<Frame> frames;
    const double fovy = world->model()->vis.global.fovy;
    const double top_z = scene.shelf.board_top_z_m + scene.object.height_m;
    const auto pixelOf = [&](const ObjectXY& p, double* radius_px) {
      cv::Point2d c, edge;
      const cv::Size size(o->width, o->height);
      if (!projectToImage(camera, fovy, size, {p.x_m, p.y_m, top_z}, &c) ||
          !projectToImage(camera, fovy, size, {p.x_m, p.y_m + scene.object.radius_m, top_z}, &edge))
        return false;
      *radius_px = cv::norm(edge - c);
      return true;
    };
    struct Marks {
      const ObjectXY* chosen = nullptr;
      const ObjectXY* spot = nullptr;
    };
    const auto shoot = [&](const std::vector<ObjectXY>& objects, int held, const RobotConfig& pose,
                           const std::string& text, const Marks& marks) {
      world->setObjects(d.get(), objects);
      world->setHeldObject(d.get(), held);
      world->setRobot(d.get(), pose);
      world->setGripperOpening(
          d.get(), held >= 0 ? 2 * scene.object.radius_m : scene.gripper.pregrasp_opening_m);
      Frame f{renderer.render(d.get(), camera), text};
      double r = 0;
      cv::Point2d c;
      if (marks.chosen && pixelOf(*marks.chosen, &r) &&
          projectToImage(camera, fovy, {o->width, o->height},
                         {marks.chosen->x_m, marks.chosen->y_m, top_z}, &c))
        markObject(f.image, c, r);
      if (marks.spot && pixelOf(*marks.spot, &r) &&
          projectToImage(camera, fovy, {o->width, o->height},
                         {marks.spot->x_m, marks.spot->y_m, top_z}, &c))
        markSpot(f.image, c, r);
      drawCaption(f.image, text);
      char name[64];
      std::snprintf(name, sizeof name, "frame_%02zu.png", frames.size());
      writePng(f.image, o->out + "/" + name);
      frames.push_back(std::move(f));
      return std::string(name);
    };
    const RobotConfig home{env.baseX(), scene.arm.q_home_rad};
    shoot(env.objects(), -1, home, "start: target red, obstacles blue", {});
    static const char* kWhat[] = {"(i) base move for grasping", "(ii) grasp",
                                  "(iii) base move for relocating", "(iv) place"};
    std::string steps;
    for (int step = 0; !env.done(); ++step) {
      const std::vector<ObjectXY> before = env.objects();
      const Action a = agent->act(obs);
      const StepResult r = env.step(a);
      const bool relocating = a.object != 0;
      const ObjectXY spot = env.placeCommand(a.place[0], a.place[1]);
      Marks marks;
      if (r.info.object_id >= 0) marks.chosen = &before[r.info.object_id];
      if (relocating) marks.spot = &spot;
      const std::string head = "step " + std::to_string(step + 1) + ", " +
                               (relocating ? "obstacle " + std::to_string(r.info.object_id)
                                           : std::string("the target")) +
                               ": ";
      nlohmann::json shown = nlohmann::json::array();
      for (const Segment& seg : r.info.segments) {
        const int k = seg.sub_action == "i"     ? 0
                      : seg.sub_action == "ii"  ? 1
                      : seg.sub_action == "iii" ? 2
                                                : 3;
        // The pose that shows the sub-action: the end of a base move, the end of an approach.
        if (seg.phase == "base_move" || seg.phase == "approach")
          shown.push_back(shoot(before, seg.phase == "approach" && k == 3 ? seg.object : seg.held,
                                seg.path.back(), head + kWhat[k], marks));
      }
      if (r.info.failure != Failure::kNone)
        shown.push_back(
            shoot(before, -1, home,
                  head + "failed (" + failureCode(r.info.failure) + "): " + r.info.cause, marks));
      const char* code = failureCode(r.info.failure);
      steps += nlohmann::json{{"step", step},
                              {"action",
                               {{"object", a.object},
                                {"base_grasp", a.base[0]},
                                {"base_place", a.base[1]},
                                {"place", {a.place[0], a.place[1]}}}},
                              {"object_id", r.info.object_id},
                              {"spot", relocating ? nlohmann::json({spot.x_m, spot.y_m})
                                                  : nlohmann::json(nullptr)},
                              {"reward", r.reward},
                              {"terminated", r.terminated},
                              {"truncated", r.truncated},
                              {"failure", *code ? nlohmann::json(code) : nlohmann::json(nullptr)},
                              {"cause", r.info.cause},
                              {"frames", shown}}
                   .dump() +
               "\n";
      obs = r.observation;
    }
    writeFileAtomically(o->out + "/steps.jsonl", steps);
    writePng(contactSheet(frames, 4), o->out + "/contact_sheet.png");
    std::fprintf(stderr, "wrote %zu frames, %s/contact_sheet.png and %s/steps.jsonl\n",
                 frames.size(), o->out.c_str(), o->out.c_str());
    return 0;
  };
}

}  // namespace ortamp::cli
