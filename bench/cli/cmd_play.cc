// `ortamp play`: replays a scripted episode, one JSON line per step on stdout. The actions come
// from a file (--actions), or from a bench journal (--journal DIR/episodes.jsonl --agent A
// --objects N --index I): then the instance, the episode seed and the scene are the journal's,
// and every step's outcome is compared with the one the journal recorded (a difference is an
// error: the replay is exact or it says so).
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <memory>

#include <nlohmann/json.hpp>

#include "bench/bench_runner.h"
#include "bench/cli/commands.h"
#include "bench/cli/instance_source.h"
#include "sim/common/errors.h"
#include "sim/common/json_io.h"
#include "sim/motion/arm_kinematics.h"
#include "sim/task/env.h"

namespace ortamp::cli {
namespace {

using nlohmann::json;

// One accepted motion for the trajectory file: its waypoints, the gripper's opening, what the
// gripper does at its end, whether the step executed it, and the held object's pose at each
// waypoint (so a replay in the exported scene can move the object's free body with the hand).
json segmentJson(const Segment& s, const SceneConfig& scene, const ArmKinematics& kin) {
  json waypoints = json::array(), held_poses = json::array();
  for (const RobotConfig& c : s.path) {
    json w = {c.base_x_m};
    for (double q : c.arm_q_rad) w.push_back(q);
    waypoints.push_back(w);
    if (s.held < 0) continue;
    const Eigen::Isometry3d tcp = kin.tcpPose(c.base_x_m, c.arm_q_rad);
    Eigen::Matrix3d r;
    r.col(0) = -tcp.linear().col(2);
    r.col(1) = tcp.linear().col(1);
    r.col(2) = tcp.linear().col(0);
    const Eigen::Quaterniond q(r);
    held_poses.push_back({tcp.translation().x(), tcp.translation().y(), tcp.translation().z(),
                          q.w(), q.x(), q.y(), q.z()});
  }
  json j = {{"step", s.step},
            {"sub_action", s.sub_action},
            {"phase", s.phase},
            {"object", s.object < 0 ? json(nullptr) : json(s.object)},
            {"held", s.held < 0 ? json(nullptr) : json(s.held)},
            {"executed", s.executed},
            {"event", s.event.empty() ? json(nullptr) : json(s.event)},
            {"gripper_opening_m",
             s.held >= 0 ? 2 * scene.object.radius_m : scene.gripper.pregrasp_opening_m},
            {"waypoints", waypoints}};
  if (s.held >= 0) j["held_poses"] = held_poses;
  return j;
}

}  // namespace
namespace {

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

// The episode a journal recorded, ready to replay.
struct JournalEpisode {
  EpisodeRecord record;
  std::string scene_path, scene_hash;
};

JournalEpisode readJournalEpisode(const std::string& path, const std::string& agent, int n,
                                  int index) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw UserError("--journal " + path + ": is a folder; give its episodes.jsonl");
  std::ifstream in(path);
  if (!in) throw UserError("--journal " + path + ": cannot open file");
  std::string line;
  if (!std::getline(in, line)) throw UserError("--journal " + path + ": empty file");
  const nlohmann::json header = parseJournalHeader(line, path);
  JournalEpisode e;
  e.scene_path = header.value(nlohmann::json::json_pointer("/scene/path"), std::string());
  e.scene_hash = header.value(nlohmann::json::json_pointer("/scene/hash"), std::string());
  bool found = false;
  int count = 0;
  while (std::getline(in, line)) {
    EpisodeRecord r;
    if (!episodeFromJsonLine(line, &r)) continue;
    ++count;
    if (r.agent == agent && r.num_objects == n && r.index == index) {
      e.record = r;
      found = true;
    }
  }
  if (!found)
    throw UserError("--journal " + path + ": no episode of agent '" + agent +
                    "' with N = " + std::to_string(n) + ", index " + std::to_string(index) +
                    " among its " + std::to_string(count) + " (the header lists agents " +
                    header.value("agents", nlohmann::json::array()).dump() + ", objects " +
                    header.value("objects", nlohmann::json::array()).dump() + ")");
  return e;
}

}  // namespace

Runner addPlayCommand(CLI::App& app) {
  struct Opts {
    InstanceSource source;
    SceneOption scene;
    std::string actions, trajectory, journal, agent;
    uint64_t episode_seed = 0;
    bool certificate = false;
  };
  auto o = std::make_shared<Opts>();
  o->source.addOptions(app);
  o->scene.addOption(app);
  app.add_option("--actions", o->actions, "JSON array of actions");
  app.add_option(
      "--journal", o->journal,
      "replay a bench episode from DIR/episodes.jsonl (with --agent, --objects, --index)");
  app.add_option("--agent", o->agent, "with --journal: the agent whose episode to replay");
  app.add_option("--episode-seed", o->episode_seed, "seed of the planners (default 0)")
      ->check(seedValue());
  app.add_option("--trajectory", o->trajectory, "write every accepted motion as JSON");
  app.add_flag("--certificate", o->certificate,
               "replay the instance's certificate (its actions and episode seed)");
  return [o] {
    if (!o->trajectory.empty()) checkOutputFile(o->trajectory, "--trajectory", "");
    const bool from_journal = !o->journal.empty();
    SceneConfig scene;
    Instance inst;
    std::vector<Action> actions;
    std::vector<StepRecord> recorded;
    uint64_t episode_seed = o->episode_seed;
    if (from_journal) {
      if (!o->actions.empty() || !o->source.file.empty())
        throw UserError(
            "--journal brings its own instance and actions: leave out --actions and "
            "--instance");
      if (o->agent.empty() || o->source.objects < 1)
        throw UserError("--journal needs --agent A, --objects N and --index I");
      const JournalEpisode e =
          readJournalEpisode(o->journal, o->agent, o->source.objects, o->source.index);
      const std::string scene_path = o->scene.path.empty() ? e.scene_path : o->scene.path;
      if (scene_path.empty()) throw UserError("--journal " + o->journal + ": names no scene");
      scene = loadSceneConfig(scene_path);
      if (contentHash(readJsonFile(scene_path).dump()) != e.scene_hash)
        throw UserError("--journal " + o->journal + ": its episodes ran on another scene than " +
                        scene_path + " (give the run's --scene)");
      inst.objects = e.record.instance;
      inst.seed = e.record.instance_seed;
      validateInstance(scene, inst, o->journal + ": the recorded instance");
      for (const StepRecord& st : e.record.steps) {
        Action a;
        a.object = st.object;
        a.base = st.base;
        a.place = st.place;
        actions.push_back(a);
      }
      recorded = e.record.steps;
      episode_seed = e.record.episode_seed;
    } else if (o->certificate) {
      if (!o->actions.empty()) throw UserError("--certificate brings its own actions");
      scene = o->scene.load();
      inst = o->source.load(scene);
      if (!inst.certificate.certified())
        throw UserError(
            "the instance has no certified plan (certificate: " +
            (inst.certificate.status.empty() ? std::string("none") : inst.certificate.status) +
            ")");
      for (const auto& v : inst.certificate.actions) {
        Action a;
        a.object = static_cast<int>(v[0]);
        a.base = {v[1], v[2]};
        a.place = {v[3], v[4]};
        actions.push_back(a);
      }
      episode_seed = inst.certificate.episode_seed;
    } else {
      if (o->actions.empty())
        throw UserError("give --actions FILE, --certificate, or --journal FILE");
      if (!o->agent.empty()) throw UserError("--agent applies with --journal only");
      scene = o->scene.load();
      inst = o->source.load(scene);
      actions = readActions(o->actions);
    }
    auto world = std::make_shared<const World>(scene, inst.numObjects());
    Env env(world);
    const ArmKinematics kin(scene.arm, scene.gripper);
    env.setRecordMotions(!o->trajectory.empty());
    env.reset(inst, episode_seed);
    const std::string source =
        from_journal ? o->journal : (o->certificate ? std::string("the certificate") : o->actions);
    json segments = json::array();
    for (size_t k = 0; k < actions.size(); ++k) {
      if (env.done())
        throw UserError(source + ": action " + std::to_string(k) +
                        " comes after the episode ended");
      StepResult r;
      try {
        r = env.step(actions[k]);
      } catch (const UserError& e) {
        throw UserError(source + ": action " + std::to_string(k) + ": " + e.what());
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
      if (from_journal && (recorded[k].failure != code || recorded[k].cause != r.info.cause)) {
        std::fprintf(stderr,
                     "error: the replay differs from the journal at step %zu: the journal says %s, "
                     "the replay %s\n",
                     k,
                     recorded[k].failure.empty()
                         ? "success"
                         : ("failure (" + recorded[k].failure + ")").c_str(),
                     *code ? (std::string("failure (") + code + ")").c_str() : "success");
        return 1;
      }
      for (const Segment& s : r.info.segments) segments.push_back(segmentJson(s, scene, kin));
    }
    if (!o->trajectory.empty()) {
      const json doc = {{"format", "ortamp-trajectory/2"},
                        {"waypoint_layout", "[base_x, panda_joint1..7]"},
                        {"held_pose_layout",
                         "[x, y, z, qw, qx, qy, qz] of the held object's body (its free joint's "
                         "qpos): centre at the site tcp, axis along the hand x"},
                        {"instance", json::parse(instanceToJson(inst))},
                        {"segments", segments}};
      writeFileAtomically(o->trajectory, doc.dump() + "\n");
    }
    return 0;
  };
}

}  // namespace ortamp::cli
