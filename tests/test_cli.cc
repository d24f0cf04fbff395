// The `ortamp` executable end to end: subcommands work, bad input is one line and a non-zero exit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <vector>

#include "sim/common/json_io.h"
#include "sim/model/instance.h"
#include "sim/task/env.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::lineCount;
using testing_support::runCommand;

const std::string kCli = ORTAMP_CLI;

TEST(Cli, HelpListsTheSubcommands) {
  const auto r = runCommand(kCli + " --help");
  EXPECT_EQ(r.status, 0);
  for (const char* sub : {"instances", "export", "render", "play"})
    EXPECT_NE(r.output.find(sub), std::string::npos) << sub;
  // `bench --help` states every default.
  const auto b = runCommand(kCli + " bench --help");
  EXPECT_EQ(b.status, 0);
  for (const char* d :
       {"(default vfh_plus,random,oracle", "(default 5,10,15)", "(default 50)", "(default 1)",
        "default: the kept bench/instances", "default: none, the kept sets",
        "default: scenes/default_scene.json", "(default: drawn)"})
    EXPECT_THAT(b.output, ::testing::HasSubstr(d));
}

TEST(Cli, InstancesWritesDeterministicSets) {
  const std::string dir = testing_support::tempDir("cli_instances");
  auto r = runCommand(kCli + " instances --objects 5,7 --count 3 --seed 9 --out " + dir + "/a");
  ASSERT_EQ(r.status, 0) << r.output;
  r = runCommand(kCli + " instances --objects 5,7 --count 3 --seed 9 --out " + dir + "/b");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(runCommand("cmp " + dir + "/a/n05.json " + dir + "/b/n05.json").status, 0);
  EXPECT_EQ(runCommand("cmp " + dir + "/a/n07.json " + dir + "/b/n07.json").status, 0);
  const InstanceSet set = readInstanceSetFile(testing_support::defaultScene(), dir + "/a/n07.json");
  EXPECT_EQ(set.instances.size(), 3u);
  EXPECT_EQ(set.num_objects, 7);
}

TEST(Cli, ExportWritesAModelMuJoCoLoadsAsItIs) {
  const std::string dir = testing_support::tempDir("cli_export");
  const std::string set = std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/n10.json";
  const auto r =
      runCommand(kCli + " export --instance " + set + " --index 4 --out " + dir + "/s.xml");
  ASSERT_EQ(r.status, 0) << r.output;
  char error[1000] = "";
  mjModel* m = mj_loadXML((dir + "/s.xml").c_str(), nullptr, error, sizeof error);
  ASSERT_NE(m, nullptr) << error;
  EXPECT_EQ(m->nmocap, 0);
  EXPECT_GE(mj_name2id(m, mjOBJ_BODY, "object_9"), 0);
  // Objects are free bodies that meet the board; no stand-in for a held object is left over.
  int free_joints = 0;
  for (int j = 0; j < m->njnt; ++j) free_joints += m->jnt_type[j] == mjJNT_FREE;
  EXPECT_EQ(free_joints, 10);
  EXPECT_LT(mj_name2id(m, mjOBJ_GEOM, "held_object"), 0);
  // The keyframe `home` opens the scene as an episode starts: every joint inside its range, no
  // contact deeper than the collision tolerance, the objects resting on the board.
  const int key = mj_name2id(m, mjOBJ_KEY, "home");
  ASSERT_GE(key, 0);
  mjData* d = mj_makeData(m);
  mj_resetDataKeyframe(m, d, key);
  mj_forward(m, d);
  const SceneConfig scene = testing_support::defaultScene();
  for (int j = 0; j < m->njnt; ++j) {
    if (!m->jnt_limited[j]) continue;
    const double q = d->qpos[m->jnt_qposadr[j]];
    EXPECT_GE(q, m->jnt_range[2 * j] - 1e-12) << mj_id2name(m, mjOBJ_JOINT, j);
    EXPECT_LE(q, m->jnt_range[2 * j + 1] + 1e-12) << mj_id2name(m, mjOBJ_JOINT, j);
  }
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    EXPECT_GE(c.dist, -scene.env.collision_tolerance_m)
        << mj_id2name(m, mjOBJ_GEOM, c.geom1) << " | " << mj_id2name(m, mjOBJ_GEOM, c.geom2);
  }
  for (int i = 0; i < 10; ++i) {
    const int g = mj_name2id(m, mjOBJ_GEOM, ("object_" + std::to_string(i)).c_str());
    ASSERT_GE(g, 0);
    EXPECT_NEAR(d->geom_xpos[3 * g + 2] - 0.5 * scene.object.height_m, scene.shelf.board_top_z_m,
                1e-9)
        << "object_" << i << " stands on the board";
  }
  mj_deleteData(d);
  // The exported positions are the instance's.
  const InstanceSet s = readInstanceSetFile(testing_support::defaultScene(), set);
  const int b = mj_name2id(m, mjOBJ_BODY, "object_3");
  EXPECT_NEAR(m->body_pos[3 * b], s.instances[4].objects[3].x_m, 1e-8);
  EXPECT_NEAR(m->body_pos[3 * b + 1], s.instances[4].objects[3].y_m, 1e-8);
  mj_deleteModel(m);
}

TEST(Cli, RenderWritesAPngOfTheRequestedSize) {
  const std::string dir = testing_support::tempDir("cli_render");
  const auto r =
      runCommand(kCli + " render --objects 10 --seed 3 --width 200 --height 150 --view top --out " +
                 dir + "/s.png");
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat png = cv::imread(dir + "/s.png");
  EXPECT_EQ(png.cols, 200);
  EXPECT_EQ(png.rows, 150);
}

TEST(Cli, PlayReplaysTheHandWrittenEpisodeAndWritesTheTrajectory) {
  const std::string dir = testing_support::tempDir("cli_play");
  const std::string data = std::string(ORTAMP_SOURCE_DIR) + "/tests/data/";
  const auto r =
      runCommand(kCli + " play --instance " + data + "one_blocker_instance.json --actions " + data +
                 "one_blocker_actions.json --trajectory " + dir + "/t.json 2>/dev/null");
  ASSERT_EQ(r.status, 0) << r.output;
  std::vector<nlohmann::json> lines;
  size_t start = 0;
  while (start < r.output.size()) {
    const size_t end = r.output.find('\n', start);
    lines.push_back(nlohmann::json::parse(r.output.substr(start, end - start)));
    start = end + 1;
  }
  ASSERT_EQ(lines.size(), 2u);
  for (const char* key :
       {"step", "action", "reward", "terminated", "truncated", "failure", "cause", "objects"})
    EXPECT_TRUE(lines[0].contains(key)) << key;
  EXPECT_TRUE(lines[0]["failure"].is_null());
  EXPECT_FALSE(lines[0]["terminated"].get<bool>());
  EXPECT_EQ(lines[0]["objects"][0]["id"], 0);
  EXPECT_TRUE(lines[1]["terminated"].get<bool>());
  const SceneConfig scene = testing_support::defaultScene();
  EXPECT_EQ(lines[0]["reward"].get<double>(), scene.env.reward_relocation);
  EXPECT_EQ(lines[1]["reward"].get<double>(), scene.env.reward_success);
  // The obstacle (id 1) now stands where place [0.5, 0.8] maps to; the target did not move.
  const Env env(std::make_shared<const World>(scene, 2));
  const ObjectXY spot = env.placeCommand(0.5, 0.8);
  bool seen = false;
  for (const auto& obj : lines[0]["objects"]) {
    if (obj["id"] != 1) continue;
    seen = true;
    EXPECT_EQ(obj["x"].get<double>(), spot.x_m);
    EXPECT_EQ(obj["y"].get<double>(), spot.y_m);
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(lines[1]["objects"][0]["x"].get<double>(), 1.0);
  EXPECT_EQ(lines[1]["objects"][0]["y"].get<double>(), 0.05);
  const nlohmann::json t = readJsonFile(dir + "/t.json");
  ASSERT_TRUE(t["segments"].is_array());
  EXPECT_GE(t["segments"].size(), 12u);
  std::string phases, events;
  for (const auto& seg : t["segments"]) {
    for (const char* key : {"step", "sub_action", "object", "held", "waypoints", "executed",
                            "event", "gripper_opening_m"})
      EXPECT_TRUE(seg.contains(key)) << key;
    EXPECT_EQ(seg["waypoints"][0].size(), 8u);
    EXPECT_TRUE(seg["executed"].get<bool>()) << "both steps succeeded";
    if (seg["step"] == 0) phases += seg["phase"].get<std::string>() + " ";
    if (!seg["event"].is_null()) events += seg["event"].get<std::string>() + " ";
    // A held object's pose rides with every waypoint, for a replay of its free body.
    if (!seg["held"].is_null()) {
      ASSERT_TRUE(seg.contains("held_poses"));
      EXPECT_EQ(seg["held_poses"].size(), seg["waypoints"].size());
      EXPECT_EQ(seg["held_poses"][0].size(), 7u);
      EXPECT_NEAR(seg["gripper_opening_m"].get<double>(), 2 * scene.object.radius_m, 1e-12);
    } else {
      EXPECT_FALSE(seg.contains("held_poses"));
    }
  }
  EXPECT_EQ(phases,
            "base_move to_pregrasp approach lift retreat to_home base_move to_pregrasp approach "
            "lower retreat to_home ");
  EXPECT_EQ(events, "grasp release grasp ");
  // The lift raises the object by lift_m: the held pose at the end of the lift, above the board.
  for (const auto& seg : t["segments"])
    if (seg["phase"] == "lift") {
      const double z_end = seg["held_poses"].back()[2].get<double>();
      const double z0 = scene.shelf.board_top_z_m + 0.5 * scene.object.height_m;
      EXPECT_NEAR(z_end - z0, scene.object.lift_m, 5e-4);
      EXPECT_NEAR(seg["held_poses"].front()[2].get<double>(), z0, 5e-4);
    }
}

TEST(Cli, PlayRejectsBadActionsWithOneLine) {
  const std::string dir = testing_support::tempDir("cli_play_bad");
  const std::string inst = std::string(ORTAMP_SOURCE_DIR) + "/tests/data/one_blocker_instance.json";
  const auto write = [&](const std::string& name, const std::string& text) {
    writeFileAtomically(dir + "/" + name, text);
    return dir + "/" + name;
  };
  const std::pair<std::string, std::string> cases[] = {
      {write("a.json",
             "[{\"object\": 5, \"base_grasp\": 0, \"base_place\": 0, \"place\": [0, 0]}]"),
       "out of range"},
      {write("b.json",
             "[{\"object\": 1, \"base_grasp\": 2, \"base_place\": 0, \"place\": [0, 0]}]"),
       "outside [-1, 1]"},
      {write("c.json", "[{\"object\": 1, \"base_grasp\": 0}]"), "base_place"},
      {write("d.json", "{\"object\": 1}"), "JSON array"},
      {write("e.json", "[{\"object\": 0, \"base_grasp\": 0, \"speed\": 1}]"),
       "unknown key 'speed'"},
  };
  for (const auto& [file, needle] : cases) {
    const auto r =
        runCommand("timeout 120 " + kCli + " play --instance " + inst + " --actions " + file);
    EXPECT_EQ(r.status, 2) << file << ": " << r.output;
    EXPECT_EQ(lineCount(r.output), 1) << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
  }
}

std::string readFileText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<nlohmann::json> jsonLines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] == '{') out.push_back(nlohmann::json::parse(line));
  return out;
}

// Every bench episode replays exactly from the journal: the same outcome at every step.
TEST(Cli, PlayReplaysBenchEpisodesFromTheJournalExactly) {
  const std::string dir = testing_support::tempDir("cli_journal");
  auto r = runCommand(kCli + " bench --agents random,nearest_first --objects 5 --episodes 2 " +
                      "--no-plots --param random.no_such=1 --out " + dir + "/b");
  EXPECT_EQ(r.status, 2) << "an unknown parameter is refused before anything runs";
  r = runCommand(kCli + " bench --agents random,nearest_first --objects 5 --episodes 2 " +
                 "--no-plots --out " + dir + "/b");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream journal(dir + "/b/episodes.jsonl");
  std::string line;
  std::getline(journal, line);  // the header
  int replayed = 0;
  std::vector<std::string> lines;
  while (std::getline(journal, line)) lines.push_back(line);
  for (const std::string& l : lines) {
    const nlohmann::json e = nlohmann::json::parse(l);
    ASSERT_EQ(e.at("steps").size(), e.at("attempts").get<size_t>());
    const auto p =
        runCommand(kCli + " play --journal " + dir + "/b/episodes.jsonl --agent " +
                   e.at("agent").get<std::string>() + " --objects 5 --index " +
                   std::to_string(e.at("index").get<int>()) + " --trajectory " + dir + "/t.json");
    ASSERT_EQ(p.status, 0) << p.output;
    const std::vector<nlohmann::json> steps = jsonLines(p.output);
    ASSERT_EQ(steps.size(), e.at("steps").size()) << p.output;
    for (size_t k = 0; k < steps.size(); ++k) {
      EXPECT_EQ(steps[k].at("failure"), e.at("steps")[k].at("failure")) << l;
      const nlohmann::json& a = e.at("steps")[k].at("action");
      EXPECT_EQ(steps[k].at("action").at("object"), a[0]);
      EXPECT_EQ(steps[k].at("action").at("place")[1], a[4]);
    }
    EXPECT_EQ(steps.back().at("terminated").get<bool>(), e.at("success").get<bool>());
    EXPECT_EQ(readJsonFile(dir + "/t.json").at("format"), "ortamp-trajectory/2");
    ++replayed;
  }
  EXPECT_EQ(replayed, 4);
  // A journal whose record says otherwise than the replay is caught, not trusted.
  nlohmann::json e = nlohmann::json::parse(lines[0]);
  e["steps"][0]["failure"] =
      e["steps"][0]["failure"].is_null() ? nlohmann::json("iv") : nlohmann::json(nullptr);
  lines[0] = e.dump();
  std::string text;
  std::getline(std::ifstream(dir + "/b/episodes.jsonl"), line);
  text = line + "\n";
  for (const std::string& l : lines) text += l + "\n";
  writeFileAtomically(dir + "/tampered.jsonl", text);
  const auto bad = runCommand(kCli + " play --journal " + dir + "/tampered.jsonl --agent " +
                              e.at("agent").get<std::string>() + " --objects 5 --index " +
                              std::to_string(e.at("index").get<int>()));
  EXPECT_EQ(bad.status, 1) << bad.output;
  EXPECT_NE(bad.output.find("error: the replay differs from the journal at step 0"),
            std::string::npos)
      << bad.output;
  const auto missing = runCommand(kCli + " play --journal " + dir +
                                  "/b/episodes.jsonl --agent oracle --objects 5 --index 0");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.output.find("no episode of agent 'oracle'"), std::string::npos);
}

TEST(Cli, RenderEpisodeRemovesAnEarlierEpisodesFrames) {
  const std::string dir = testing_support::tempDir("cli_render_episode");
  // What a longer earlier episode left: its last frames; a file of the user's stays.
  for (const char* f : {"frame_37.png", "frame_99.png", "steps.jsonl", "frame_notes.txt"})
    writeFileAtomically(dir + "/" + f, "old");
  const std::string set = std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/n05.json";
  const auto r =
      runCommand("timeout 300 " + kCli + " render-episode --agent nearest_first " + "--instance " +
                 set + " --index 0 --width 320 --height 240 --out " + dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(::access((dir + "/frame_37.png").c_str(), F_OK), 0) << "a stale frame stayed";
  EXPECT_NE(::access((dir + "/frame_99.png").c_str(), F_OK), 0) << "a stale frame stayed";
  EXPECT_EQ(::access((dir + "/frame_00.png").c_str(), F_OK), 0);
  EXPECT_EQ(::access((dir + "/contact_sheet.png").c_str(), F_OK), 0);
  EXPECT_EQ(::access((dir + "/frame_notes.txt").c_str(), F_OK), 0) << "not ours to remove";
  // steps.jsonl: one line per step, naming frames that exist; the step frames mark the chosen
  // object (amber ring) and a relocation's spot (magenta cross).
  const std::vector<nlohmann::json> steps = jsonLines(readFileText(dir + "/steps.jsonl"));
  ASSERT_FALSE(steps.empty());
  int amber = 0, magenta = 0;
  for (const nlohmann::json& s : steps) {
    for (const char* key : {"step", "action", "object_id", "spot", "failure", "cause", "frames"})
      EXPECT_TRUE(s.contains(key)) << key;
    EXPECT_EQ(s.at("spot").is_null(), s.at("action").at("object") == 0);
    for (const auto& f : s.at("frames")) {
      const cv::Mat img = cv::imread(dir + "/" + f.get<std::string>());
      ASSERT_FALSE(img.empty()) << f;
      for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) {
          const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
          amber += p[0] < 60 && p[1] > 150 && p[2] > 200;
          magenta += p[0] > 150 && p[1] < 60 && p[2] > 170;
        }
    }
  }
  EXPECT_GT(amber, 0) << "no ring around a chosen object";
  EXPECT_EQ(magenta > 0, !steps[0].at("spot").is_null()) << "a spot is marked when relocating";
}

// Every leaf of a JSON document: its path, and the object key it sits under (an array element's
// key is its array's).
void leaves(const nlohmann::json& j, const nlohmann::json::json_pointer& at, const std::string& key,
            std::vector<std::pair<nlohmann::json::json_pointer, std::string>>* out) {
  if (j.is_object()) {
    for (const auto& item : j.items()) leaves(item.value(), at / item.key(), item.key(), out);
  } else if (j.is_array()) {
    out->push_back({at, key});  // the array itself (replaced by a number, removed)
    for (size_t i = 0; i < j.size(); ++i) leaves(j[i], at / i, key, out);
  } else {
    out->push_back({at, key});
  }
}

// One change to one key: out of range, wrong type, or missing.
std::vector<std::pair<std::string, nlohmann::json>> mutationsOf(
    const nlohmann::json& doc, const nlohmann::json::json_pointer& at) {
  std::vector<std::pair<std::string, nlohmann::json>> out;
  for (const nlohmann::json& v :
       {nlohmann::json(1e308), nlohmann::json(-1e308), nlohmann::json(-1), nlohmann::json("x")}) {
    nlohmann::json m = doc;
    m[at] = v;
    out.push_back({at.to_string() + " = " + v.dump(), m});
  }
  nlohmann::json m = doc;
  if (m[at.parent_pointer()].is_array())
    m[at.parent_pointer()].erase(std::stoul(at.back()));
  else
    m[at.parent_pointer()].erase(at.back());
  out.push_back({at.to_string() + " missing", m});
  return out;
}

// A scene or instance change that was accepted must be harmless: an episode step runs on it.
void expectHarmless(const SceneConfig& scene, const Instance* instance, const std::string& what) {
  try {
    const Instance inst = instance ? *instance : generateInstance(scene, 3, 1);
    Env env(std::make_shared<const World>(scene, inst.numObjects()));
    env.reset(inst, 0);
    Action a;
    a.object = inst.numObjects() > 1 ? 1 : 0;
    env.step(a);
  } catch (const UserError&) {
    // refused later, in words: also fine
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << " was accepted and then failed: " << e.what();
  }
}

TEST(Cli, EveryKeyOfTheDefaultSceneIsRangeCheckedByName) {
  const std::string dir = testing_support::tempDir("scene_mutations");
  const nlohmann::json scene =
      readJsonFile(std::string(ORTAMP_SOURCE_DIR) + "/scenes/default_scene.json");
  std::vector<std::pair<nlohmann::json::json_pointer, std::string>> keys;
  leaves(scene, nlohmann::json::json_pointer(), "", &keys);
  ASSERT_GT(keys.size(), 100u);
  int refused = 0, accepted = 0;
  for (const auto& [at, key] : keys)
    for (const auto& [what, doc] : mutationsOf(scene, at)) {
      const std::string path = dir + "/scene.json";
      writeFileAtomically(path, doc.dump());
      try {
        const SceneConfig c = loadSceneConfig(path);
        ++accepted;
        expectHarmless(c, nullptr, what);
      } catch (const UserError& e) {
        ++refused;
        const std::string msg = e.what();
        EXPECT_EQ(msg.find('\n'), std::string::npos) << what << ": " << msg;
        if (key.empty()) continue;
        EXPECT_NE(msg.find(key), std::string::npos) << what << ": " << msg;
      }
    }
  // Out of range (1e308, -1e308) and wrong type are refused for every key (checked below); -1
  // may be in range (a DH offset of -1 m, a reward), and a missing name is no harm: those ran an
  // episode step above.
  EXPECT_GT(refused, static_cast<int>(3 * keys.size()));
  EXPECT_LT(accepted, static_cast<int>(keys.size())) << "most -1 values are out of range";
  for (const auto& [at, key] : keys)
    for (const nlohmann::json& v :
         {nlohmann::json(1e308), nlohmann::json(-1e308), nlohmann::json("x")}) {
      nlohmann::json m = scene;
      m[at] = v;
      writeFileAtomically(dir + "/scene.json", m.dump());
      if (at.to_string() == "/name" && v.is_string()) continue;
      EXPECT_THROW(loadSceneConfig(dir + "/scene.json"), UserError) << at.to_string() << " = " << v;
    }
}

TEST(Cli, EveryKeyOfAnInstanceFileIsCheckedAtLoad) {
  const std::string dir = testing_support::tempDir("instance_mutations");
  const SceneConfig scene = testing_support::defaultScene();
  const InstanceSet kept =
      readInstanceSetFile(scene, std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/n05.json");
  InstanceSet small = kept;
  small.instances.resize(2);
  const nlohmann::json set = nlohmann::json::parse(instanceSetToJson(small));
  const nlohmann::json one = nlohmann::json::parse(instanceToJson(kept.instances[0]));
  int refused = 0;
  for (const bool is_set : {true, false}) {
    const nlohmann::json& doc = is_set ? set : one;
    std::vector<std::pair<nlohmann::json::json_pointer, std::string>> keys;
    leaves(doc, nlohmann::json::json_pointer(), "", &keys);
    for (const auto& [at, key] : keys)
      for (const auto& [what, m] : mutationsOf(doc, at)) {
        const std::string path = dir + "/n05.json";
        writeFileAtomically(path, m.dump());
        try {
          if (is_set) {
            const InstanceSet s = readInstanceSetFile(scene, path);
            expectHarmless(scene, &s.instances[0], what);
          } else {
            const Instance i = readInstanceFile(scene, path);
            expectHarmless(scene, &i, what);
          }
        } catch (const UserError& e) {
          ++refused;
          EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << what;
          EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << what << ": " << e.what();
        }
      }
  }
  EXPECT_GT(refused, 60);
  // The checks the issue names: N against the file's name, count, format, a number too large.
  nlohmann::json m = set;
  writeFileAtomically(dir + "/n07.json", m.dump());
  testing_support::expectUserError([&] { readInstanceSetFile(scene, dir + "/n07.json"); },
                                   "named for N = 7 but holds N = 5");
  m["count"] = 3;
  writeFileAtomically(dir + "/set.json", m.dump());
  testing_support::expectUserError([&] { readInstanceSetFile(scene, dir + "/set.json"); },
                                   "'count' says 3 but the set holds 2 instances");
  m = set;
  m["format"] = "ortamp-instance-set/9";
  writeFileAtomically(dir + "/set.json", m.dump());
  testing_support::expectUserError([&] { readInstanceSetFile(scene, dir + "/set.json"); },
                                   "unknown format \"ortamp-instance-set/9\"");
  std::string text = instanceToJson(kept.instances[0]);
  const size_t x = text.find("\"x\": ") + 5;
  text.replace(x, text.find(',', x) - x, "1e999");
  writeFileAtomically(dir + "/big.json", text);
  testing_support::expectUserError([&] { readInstanceFile(scene, dir + "/big.json"); },
                                   "number overflow");
}

struct BadCase {
  const char* args;
  const char* needle;
};

TEST(Cli, BadInputGivesOneLineAndNonZeroExit) {
  const std::string dir = testing_support::tempDir("cli_bad");
  runCommand("echo '{\"objects\": [' > " + dir + "/broken.json");
  runCommand("echo '{\"arm\": 3}' > " + dir + "/scene.json");
  const BadCase cases[] = {
      {"frobnicate", "frobnicate"},
      {"render --objects 10 --bogus 1 --out x.png", "bogus"},
      {"render --objects ten --out x.png", "ten"},
      {"render --objects 10 --width -5 --out x.png", "width"},
      {"render --objects 10 --view side --out x.png", "side"},
      {"render --out x.png", "no instance"},
      {"render --instance /nonexistent.json --out x.png", "cannot open"},
      {"render --instance BROKEN --out x.png", "malformed JSON"},
      {"render --objects 200 --out x.png", "cannot fit"},
      {"render --objects 5 --width 4000 --height 100 --out x.png", "offscreen buffer"},
      {"render --objects 5 --scene SCENE --out x.png", "section 'arm'"},
      {"export --instance BENCH --index 99 --out x.xml", "--index 99"},
      {"instances --objects 5,x --out OUT", "'x' is not a positive integer"},
      {"instances --objects 5 --count 0 --out OUT", "count"},
      {"render --objects 5 --out /nonexistent/dir/x.png", "folder /nonexistent/dir does not exist"},
      {"bench --agents nope --out OUT", "unknown agent 'nope'"},
      {"bench --agents random --objects 7 --out OUT", "n07.json: cannot open"},
      {"bench --agents random --seed 4 --instances OUT --out OUT", "not both"},
      {"bench --agents random --episodes 0 --out OUT", "episodes"},
      {"render-episode --agent nope --objects 5 --out OUT", "unknown agent 'nope'"},
      // Ranges in words, not CLI11's 300 digits; no seed wraps to 2^64 - 1.
      {"instances --count -3 --out OUT", "--count: must be at least 1, got -3"},
      {"instances --episode-seeds 0 --out OUT", "--episode-seeds: must be at least 1, got 0"},
      {"bench --agents random --jobs 0 --out OUT", "--jobs: must be at least 1, got 0"},
      {"render --instance BENCH --index -1 --out x.png", "--index: must be at least 0, got -1"},
      {"render --objects 5 --distance -1 --out x.png", "--distance: must be greater than 0"},
      {"render --objects 5 --elevation 100 --out x.png", "--elevation: must be in [-90, 90]"},
      {"instances --seed -1 --out OUT", "--seed: must be an integer from 0 to"},
      {"bench --agents random --seed 18446744073709551616 --out OUT", "--seed: must be"},
      {"render-episode --agent random --objects 5 --episode-seed -5 --out OUT",
       "--episode-seed: must be"},
      {"bench --agents vfh_plus,vfh_plus --out OUT", "'vfh_plus' is given twice"},
      {"bench --agents random --objects 5,5 --out OUT", "--objects: 5 is given twice"},
      {"instances --objects 5,5 --out OUT", "--objects: 5 is given twice"},
      {"instances --objects 1 --seed 77 --out OUT", "--seed 77); give --allow-graspable"},
      {"bench --agents random --param random.speed=2 --out OUT", "no parameter 'speed'"},
      {"bench --agents random --param oracle.max_queries=9 --out OUT", "not among --agents"},
      {"bench --agents random --param oracle.max_queries --out OUT", "AGENT.NAME=VALUE"},
      {"bench --agents oracle --param oracle.max_queries=inf --out OUT", "not a finite number"},
      // Files and folders where the other is meant; the output's kind.
      {"render --instance DIR --out x.png", "is a folder, not a JSON file"},
      {"render --objects 5 --out DIR", "is a folder; give a file name ending in .png"},
      {"render --objects 5 --out x.jpg", "the file is PNG data; give a name ending in .png"},
      {"export --objects 5 --out DIR", "ending in .xml"},
      {"bench --agents random --out BROKEN", "is a file, not a folder"},
      {"render-episode --agent random --objects 5 --out BROKEN", "is a file, not a folder"},
      {"render-episode --agent random --objects 5 --param oracle.max_queries=1 --out OUT",
       "'oracle' is not the --agent"},
      {"play --instance ONE", "give --actions FILE, --certificate, or --journal FILE"},
      {"play --instance ONE --certificate", "the instance has no certified plan"},
      {"play --journal ONE --agent random --objects 5", "not a journal header"},
      {"play --journal ONE --actions ACTIONS --agent random --objects 5", "leave out --actions"},
      {"play --instance ONE --actions ACTIONS --trajectory /nonexistent/t.json",
       "--trajectory /nonexistent/t.json: folder /nonexistent does not exist"},
      // Training: what is not a learned agent, a parameter it lacks, a resume with nothing there.
      {"train --agent vfh_plus --objects 5 --steps 10 --seed 1 --out OUT", "not a learned agent"},
      {"train --agent hybrid_sac --objects 5 --steps 10 --seed 1 --param nope=1 --out OUT",
       "has no parameter 'nope'"},
      {"train --agent hybrid_sac --objects 5 --steps 10 --seed 1 --param oracle.x=1 --out OUT",
       "'oracle' is not the agent trained"},
      {"train --agent hybrid_sac --objects 5 --steps 10 --seed 1 --resume --out OUT",
       "no checkpoint to resume from"},
      {"train --agent hybrid_sac --objects 0 --steps 10 --seed 1 --out OUT", "--objects"},
      {"train --agent hybrid_sac --objects 5 --steps 10 --seed 1 --out BROKEN",
       "is a file, not a folder"},
      {"train --agent hybrid_sac --objects 5 --steps 10 --seed 1 --init-from BROKEN --out OUT",
       "broken.json: not a model or checkpoint file of ORTAMP-Bench"},
      {"train --agent dore --objects 5 --steps 10 --seed 1 --init-from DIR/none.pt --out OUT",
       "none.pt: no such file"},
      {"train --agent dore --objects 5 --steps 0 --seed 1 --out OUT", "0 only with --init-from"},
      {"train --agent dore --objects 5 --steps -1 --seed 1 --out OUT", "--steps"},
      {"bench --agents hybrid_sac --models DIR --out OUT", "hybrid_sac needs a model for N = 5"},
      {"render-episode --agent hybrid_sac --objects 5 --models DIR --out OUT",
       "hybrid_sac needs a model for N = 5"},
  };
  for (const BadCase& c : cases) {
    std::string args = c.args;
    const auto sub = [&](const std::string& key, const std::string& value) {
      const size_t at = args.find(key);
      if (at != std::string::npos) args.replace(at, key.size(), value);
    };
    sub("BROKEN", dir + "/broken.json");
    sub("SCENE", dir + "/scene.json");
    sub("BENCH", std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/n05.json");
    sub("OUT", dir + "/out");
    sub("DIR", dir);
    sub("ONE", std::string(ORTAMP_SOURCE_DIR) + "/tests/data/one_blocker_instance.json");
    sub("ACTIONS", std::string(ORTAMP_SOURCE_DIR) + "/tests/data/one_blocker_actions.json");
    const auto r = runCommand("cd " + dir + " && timeout 60 " + kCli + " " + args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_LT(r.status, 124) << args << ": a crash or a hang, not an error exit";
    EXPECT_EQ(lineCount(r.output), 1) << args << " -> " << r.output;
    EXPECT_THAT(r.output, ::testing::StartsWith("error: ")) << args;
    EXPECT_THAT(r.output, ::testing::HasSubstr(c.needle)) << args;
  }
}

}  // namespace
}  // namespace ortamp

namespace ortamp {
namespace {

TEST(Cli, CalibrateRefusesABadOutputBeforeMeasuring) {
  const std::string dir = testing_support::tempDir("cli_calibrate");
  for (const auto& [args, needle] : std::vector<std::pair<std::string, std::string>>{
           {"--out " + dir, "is a folder"},
           {"--out " + dir + "/c.txt", "ending in .json"},
           {"--out " + dir + "/missing/c.json", "does not exist"},
           {"--grid 0 --out " + dir + "/c.json", "--grid"},
           {"--grid 0.2 --base-step 0.2 --target-x 5 --out " + dir + "/c.json",
            "not on the board"}}) {
    const auto r = testing_support::runCommand("timeout 20 " + kCli + " calibrate " + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
    EXPECT_EQ(testing_support::lineCount(r.output), 1) << r.output;
  }
}

}  // namespace
}  // namespace ortamp
