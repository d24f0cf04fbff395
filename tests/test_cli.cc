// The `ortamp` executable end to end: subcommands work, bad input is one line and a non-zero exit.
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "sim/env.h"
#include "sim/instance.h"
#include "sim/json_io.h"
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
  EXPECT_EQ(m->nmocap, 10);
  EXPECT_GE(mj_name2id(m, mjOBJ_BODY, "object_9"), 0);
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
  for (const auto& seg : t["segments"]) {
    for (const char* key : {"step", "sub_action", "object", "held", "waypoints"})
      EXPECT_TRUE(seg.contains(key)) << key;
    EXPECT_EQ(seg["waypoints"][0].size(), 8u);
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

TEST(Cli, RenderEpisodeRemovesAnEarlierEpisodesFrames) {
  const std::string dir = testing_support::tempDir("cli_render_episode");
  // What a longer earlier episode left: its last frames; a file of the user's stays.
  for (const char* f : {"frame_37.png", "frame_99.png", "steps.jsonl", "frame_notes.txt"})
    writeFileAtomically(dir + "/" + f, "old");
  const std::string set = std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/n05.json";
  const auto r = runCommand("timeout 300 " + kCli + " render-episode --agent nearest_first " +
                            "--instance " + set + " --index 0 --width 96 --height 72 --out " + dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(::access((dir + "/frame_37.png").c_str(), F_OK), 0) << "a stale frame stayed";
  EXPECT_NE(::access((dir + "/frame_99.png").c_str(), F_OK), 0) << "a stale frame stayed";
  EXPECT_EQ(::access((dir + "/frame_00.png").c_str(), F_OK), 0);
  EXPECT_EQ(::access((dir + "/contact_sheet.png").c_str(), F_OK), 0);
  EXPECT_EQ(::access((dir + "/frame_notes.txt").c_str(), F_OK), 0) << "not ours to remove";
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
      {"render --objects 5 --out /nonexistent/dir/x.png", "cannot write"},
      {"bench --agents nope --out OUT", "unknown agent 'nope'"},
      {"bench --agents random --objects 7 --out OUT", "n07.json: cannot open"},
      {"bench --agents random --seed 4 --instances OUT --out OUT", "not both"},
      {"bench --agents random --episodes 0 --out OUT", "episodes"},
      {"render-episode --agent nope --objects 5 --out OUT", "unknown agent 'nope'"},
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
    const auto r = runCommand("cd " + dir + " && timeout 60 " + kCli + " " + args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_LT(r.status, 124) << args << ": a crash or a hang, not an error exit";
    EXPECT_EQ(lineCount(r.output), 1) << args << " -> " << r.output;
    EXPECT_NE(r.output.find("error"), std::string::npos) << args << " -> " << r.output;
    EXPECT_NE(r.output.find(c.needle), std::string::npos) << args << " -> " << r.output;
  }
}

}  // namespace
}  // namespace ortamp
