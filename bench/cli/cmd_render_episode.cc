// `ortamp render-episode`: runs an agent on one instance and renders the robot at its planned
// configurations, one PNG per sub-action (like the paper's Fig. 8), plus a contact sheet.
#include <dirent.h>

#include <cstdio>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "agents/agent.h"
#include "bench/bench_runner.h"
#include "bench/cli/commands.h"
#include "bench/cli/instance_source.h"
#include "sim/env.h"
#include "sim/errors.h"
#include "sim/json_io.h"
#include "sim/renderer.h"

namespace ortamp::cli {
namespace {

struct Frame {
  cv::Mat image;
  std::string caption;
};

void caption(cv::Mat& img, const std::string& text) {
  const int h = std::max(18, img.rows / 22);
  cv::rectangle(img, {0, 0}, {img.cols, h + 8}, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::putText(img, text, {6, h}, cv::FONT_HERSHEY_SIMPLEX, h / 30.0, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
}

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
    std::string view = "front";
    std::vector<std::string> params;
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
  app.add_option("--view", o->view, "front or top")->check(CLI::IsMember({"front", "top"}));
  return [o] {
    checkOutputFolder(o->out, "--out");
    const SceneConfig scene = o->scene.load();
    const Instance inst = o->source.load(scene);
    std::unique_ptr<Agent> agent = AgentRegistry::instance().make(o->agent);
    AgentParams params;
    for (const std::string& p : o->params) parseParamAssignment(p, "--param", &params);
    for (const auto& [name, values] : params)
      if (name != o->agent)
        throw UserError("--param " + name + "." + values.begin()->first + ": '" + name +
                        "' is not the --agent");
    applyParams(*agent, params);
    makeDirectories(o->out);
    removeStaleFrames(o->out);
    auto world = std::make_shared<const World>(scene, inst.numObjects());
    Env env(world);
    env.setRecordMotions(true);
    Observation obs = env.reset(inst, o->episode_seed);
    agent->reset(o->episode_seed);
    OffscreenRenderer renderer(*world, o->width, o->height);
    const CameraSpec camera = defaultCamera(scene, parseView(o->view));
    MjDataPtr d = world->makeData();
    std::vector<Frame> frames;
    const auto shoot = [&](const std::vector<ObjectXY>& objects, int held, const Waypoint& w,
                           const std::string& text) {
      world->setObjects(d.get(), objects);
      world->setHeldObject(d.get(), held);
      world->setBase(d.get(), w[0]);
      world->setArm(d.get(), {w[1], w[2], w[3], w[4], w[5], w[6], w[7]});
      world->setGripperOpening(d.get(),
                               held >= 0 ? 2 * scene.object.radius_m : scene.gripper.stroke_m);
      Frame f{renderer.render(d.get(), camera), text};
      caption(f.image, text);
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%02zu.png", frames.size());
      writePng(f.image, o->out + name);
      frames.push_back(std::move(f));
    };
    Waypoint home{env.baseX()};
    for (int i = 0; i < 7; ++i) home[i + 1] = scene.arm.q_home_rad[i];
    shoot(env.objects(), -1, home, "start");
    static const char* kWhat[] = {"(i) base move for grasping", "(ii) grasp",
                                  "(iii) base move for relocating", "(iv) place"};
    for (int step = 0; !env.done(); ++step) {
      const std::vector<ObjectXY> before = env.objects();
      const Action a = agent->act(obs);
      const StepResult r = env.step(a);
      const std::string head =
          "step " + std::to_string(step + 1) + " obj " + std::to_string(r.info.object_id) + ": ";
      for (const Segment& s : r.info.segments) {
        const int k = s.sub_action == "i"     ? 0
                      : s.sub_action == "ii"  ? 1
                      : s.sub_action == "iii" ? 2
                                              : 3;
        // The pose that shows the sub-action: the end of a base move, the end of an approach.
        if (s.phase == "base_move" || s.phase == "approach")
          shoot(before, s.phase == "approach" && k == 3 ? s.object : s.held, s.waypoints.back(),
                head + kWhat[k]);
      }
      if (r.info.failure != Failure::kNone)
        shoot(before, -1, home,
              head + "failed (" + failureCode(r.info.failure) + ") " + r.info.cause.substr(0, 60));
      obs = r.observation;
    }
    writePng(contactSheet(frames, 4), o->out + "/contact_sheet.png");
    std::fprintf(stderr, "wrote %zu frames and %s/contact_sheet.png\n", frames.size(),
                 o->out.c_str());
    return 0;
  };
}

}  // namespace ortamp::cli
