// `ortamp play`: replays a scripted episode, one JSON line per step on stdout.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "bench/cli/commands.h"
#include "bench/cli/instance_source.h"
#include "sim/env.h"
#include "sim/errors.h"
#include "sim/json_io.h"

namespace ortamp::cli {
namespace {

using nlohmann::json;

double unitValue(const json& j, const std::string& key, const std::string& ctx) {
  return requireNumber(j, key, ctx);
}

std::vector<Action> readActions(const std::string& path) {
  const json j = readJsonFile(path);
  if (!j.is_array()) throw UserError(path + ": the actions file must be a JSON array");
  std::vector<Action> out;
  for (size_t k = 0; k < j.size(); ++k) {
    const std::string ctx = path + ": action " + std::to_string(k);
    const json& a = j[k];
    if (!a.is_object()) throw UserError(ctx + ": must be an object");
    for (const auto& item : a.items())
      if (item.key() != "object" && item.key() != "base_grasp" && item.key() != "base_place" &&
          item.key() != "place")
        throw UserError(ctx + ": unknown key '" + item.key() + "'");
    Action act;
    act.object = requireInt(a, "object", ctx);
    act.base[0] = unitValue(a, "base_grasp", ctx);
    // Grasping the target uses only (i) and (ii): the relocation values may be left out.
    if (act.object != 0 || a.contains("base_place")) act.base[1] = unitValue(a, "base_place", ctx);
    if (act.object != 0 || a.contains("place")) {
      if (!a.contains("place") || !a.at("place").is_array() || a.at("place").size() != 2 ||
          !a.at("place")[0].is_number() || !a.at("place")[1].is_number())
        throw UserError(ctx + ": 'place' must be an array of two numbers");
      act.place = {a.at("place")[0].get<double>(), a.at("place")[1].get<double>()};
    }
    out.push_back(act);
  }
  return out;
}

json actionJson(const Action& a) {
  return {{"object", a.object},
          {"base_grasp", a.base[0]},
          {"base_place", a.base[1]},
          {"place", {a.place[0], a.place[1]}}};
}

}  // namespace

Runner addPlayCommand(CLI::App& app) {
  struct Opts {
    InstanceSource source;
    SceneOption scene;
    std::string actions, trajectory;
    uint64_t episode_seed = 0;
  };
  auto o = std::make_shared<Opts>();
  o->source.addOptions(app);
  o->scene.addOption(app);
  app.add_option("--actions", o->actions, "JSON array of actions")->required();
  app.add_option("--episode-seed", o->episode_seed, "seed of the planners (default 0)")
      ->check(seedValue());
  app.add_option("--trajectory", o->trajectory, "write every accepted motion as JSON");
  return [o] {
    if (!o->trajectory.empty()) checkOutputFile(o->trajectory, "--trajectory", "");
    const SceneConfig scene = o->scene.load();
    const Instance inst = o->source.load(scene);
    const std::vector<Action> actions = readActions(o->actions);
    auto world = std::make_shared<const World>(scene, inst.numObjects());
    Env env(world);
    env.setRecordMotions(!o->trajectory.empty());
    env.reset(inst, o->episode_seed);
    json segments = json::array();
    for (size_t k = 0; k < actions.size(); ++k) {
      if (env.done())
        throw UserError(o->actions + ": action " + std::to_string(k) +
                        " comes after the episode ended");
      StepResult r;
      try {
        r = env.step(actions[k]);
      } catch (const UserError& e) {
        throw UserError(o->actions + ": action " + std::to_string(k) + ": " + e.what());
      }
      json objects = json::array();
      for (size_t i = 0; i < r.observation.ids.size(); ++i)
        objects.push_back({{"id", r.observation.ids[i]},
                           {"x", r.observation.positions[i].x_m},
                           {"y", r.observation.positions[i].y_m}});
      json subs = json::array();
      for (SubActionOutcome s : r.info.sub_actions) subs.push_back(outcomeName(s));
      const char* code = failureCode(r.info.failure);
      json line = {{"step", k},
                   {"action", actionJson(actions[k])},
                   {"object_id", r.info.object_id},
                   {"reward", r.reward},
                   {"terminated", r.terminated},
                   {"truncated", r.truncated},
                   {"failure", *code ? json(code) : json(nullptr)},
                   {"cause", r.info.cause.empty() ? json(nullptr) : json(r.info.cause)},
                   {"sub_actions", subs},
                   {"relocated", r.info.relocated},
                   {"base_x", r.observation.base_x_m},
                   {"env_ms", 1000.0 * r.info.env_seconds},
                   {"objects", objects}};
      std::printf("%s\n", line.dump().c_str());
      std::fflush(stdout);
      for (const Segment& s : r.info.segments)
        segments.push_back({{"step", s.step},
                            {"sub_action", s.sub_action},
                            {"phase", s.phase},
                            {"object", s.object < 0 ? json(nullptr) : json(s.object)},
                            {"held", s.held < 0 ? json(nullptr) : json(s.held)},
                            {"waypoints", s.waypoints}});
    }
    if (!o->trajectory.empty()) {
      const json doc = {{"format", "ortamp-trajectory/1"},
                        {"waypoint_layout", "[base_x, panda_joint1..7]"},
                        {"instance", json::parse(instanceToJson(inst))},
                        {"segments", segments}};
      writeFileAtomically(o->trajectory, doc.dump() + "\n");
    }
    return 0;
  };
}

}  // namespace ortamp::cli
