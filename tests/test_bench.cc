// The bench: deterministic across --jobs, resumable, and its OMPL log is read by OMPL's tools.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <opencv2/imgproc.hpp>

#include <fstream>
#include <set>
#include <sstream>

#include <opencv2/core.hpp>

#include "agents/agent.h"
#include "agents/learning/learning_agent.h"
#include "bench/bench_runner.h"
#include "bench/snapshot.h"
#include "sim/common/errors.h"
#include "sim/common/json_io.h"
#include "sim/model/instance.h"
#include "sim/physics/renderer.h"
#include "sim/physics/world.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::runCommand;

BenchOptions smallBench(const std::string& out, int jobs) {
  BenchOptions o;
  o.agents = {"random", "nearest_first"};
  o.objects = {5};
  o.episodes = 3;
  o.jobs = jobs;
  o.out = out;
  o.progress = false;
  o.plots = false;
  return o;
}

std::string withoutTimes(const std::vector<EpisodeRecord>& rs) {
  std::string s;
  for (EpisodeRecord r : rs) {
    r.planning_ms = r.env_ms = 0;
    s += episodeToJsonLine(r) + "\n";
  }
  return s;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Bench, JobsDoNotChangeTheResults) {
  const std::string dir = testing_support::tempDir("bench_jobs");
  const auto one = runBench(smallBench(dir + "/one", 1));
  const auto two = runBench(smallBench(dir + "/two", 2));
  ASSERT_EQ(one.size(), 6u);
  EXPECT_EQ(withoutTimes(one), withoutTimes(two));
  for (const char* f : {"table1.md", "table2.md", "ompl_n05.log"})
    EXPECT_FALSE(readFile(dir + "/one/" + f).empty()) << f;
  EXPECT_NE(readFile(dir + "/one/table1.md").find("Success rate (%)"), std::string::npos);
  // One CSV row per episode under a header; the summary counts 3 episodes per agent at N = 5,
  // with the successes the records show; every episode has its own seed.
  const std::string csv = readFile(dir + "/one/episodes.csv");
  EXPECT_EQ(testing_support::lineCount(csv), 7) << csv;
  EXPECT_EQ(csv.rfind("agent,N,index,", 0), 0u) << csv;
  const nlohmann::json summary = readJsonFile(dir + "/one/summary.json");
  std::set<uint64_t> seeds;
  for (const char* agent : {"random", "nearest_first"}) {
    const nlohmann::json& cell = summary.at("agents").at(agent).at("5");
    EXPECT_EQ(cell.at("episodes").get<int>(), 3) << agent;
    int successes = 0;
    for (const EpisodeRecord& r : one)
      if (r.agent == agent) successes += r.success;
    EXPECT_EQ(cell.at("successes").get<int>(), successes) << agent;
  }
  for (const EpisodeRecord& r : one) seeds.insert(r.episode_seed);
  EXPECT_EQ(seeds.size(), 3u) << "one seed per instance, shared by the agents";
}

TEST(Bench, ResumeSkipsFinishedEpisodesAndSurvivesACutOffLine) {
  const std::string dir = testing_support::tempDir("bench_resume");
  const auto full = runBench(smallBench(dir + "/a", 1));
  // Keep the header, two finished episodes and half a line, as an interrupted run leaves it.
  std::istringstream journal(readFile(dir + "/a/episodes.jsonl"));
  std::string l0, l1, l2, l3;
  std::getline(journal, l0);
  std::getline(journal, l1);
  std::getline(journal, l2);
  std::getline(journal, l3);
  runCommand("mkdir -p " + dir + "/b");
  {
    std::ofstream out(dir + "/b/episodes.jsonl");
    out << l0 << "\n" << l1 << "\n" << l2 << "\n" << l3.substr(0, l3.size() / 2);
  }
  BenchOptions o = smallBench(dir + "/b", 1);
  o.resume = true;
  testing::internal::CaptureStderr();
  const auto resumed = runBench(o);
  const std::string said = testing::internal::GetCapturedStderr();
  EXPECT_NE(said.find("line 4 is cut short"), std::string::npos) << said;
  EXPECT_EQ(withoutTimes(resumed), withoutTimes(full));
  // The two kept episodes were not rerun: their lines (timings included) are unchanged.
  const std::string after = readFile(dir + "/b/episodes.jsonl");
  EXPECT_NE(after.find(l1), std::string::npos);
  EXPECT_NE(after.find(l2), std::string::npos);
  EXPECT_EQ(testing_support::lineCount(after), 7) << "the header and six episodes";
  EXPECT_EQ(after.rfind(l0 + "\n", 0), 0u) << "the header stays first";
}

TEST(Bench, ACorruptMiddleLineIsReportedAndItsEpisodeRunsAgain) {
  const std::string dir = testing_support::tempDir("bench_corrupt");
  const auto full = runBench(smallBench(dir, 1));
  std::string text = readFile(dir + "/episodes.jsonl");
  const size_t second = text.find('\n', text.find('\n') + 1) + 1;  // line 3: the 2nd episode
  text.replace(second, 10, "##garbage#");
  writeFileAtomically(dir + "/episodes.jsonl", text);
  BenchOptions o = smallBench(dir, 1);
  o.resume = true;
  testing::internal::CaptureStderr();
  const auto resumed = runBench(o);
  const std::string said = testing::internal::GetCapturedStderr();
  EXPECT_THAT(said, ::testing::HasSubstr(
                        "episodes.jsonl line 3 is corrupt: dropped, its episode runs again"));
  EXPECT_EQ(withoutTimes(resumed), withoutTimes(full));
  // Only the damaged episode ran again: the others' lines, timings included, are unchanged.
  const std::string after = readFile(dir + "/episodes.jsonl");
  std::istringstream lines(text);
  std::string line;
  for (int k = 0; std::getline(lines, line); ++k) {
    if (k == 2) continue;
    EXPECT_NE(after.find(line + "\n"), std::string::npos) << "line " << k + 1;
  }
}

TEST(Bench, ResumeRefusesAJournalMadeFromAnotherRun) {
  const std::string dir = testing_support::tempDir("bench_mismatch");
  runBench(smallBench(dir, 1));
  const std::string before = readFile(dir + "/episodes.jsonl");
  const auto refuse = [&](BenchOptions o, const std::string& needle) {
    o.resume = true;
    testing_support::expectUserError([&] { runBench(o); }, needle);
    EXPECT_EQ(readFile(dir + "/episodes.jsonl"), before) << needle << ": the journal was touched";
  };
  BenchOptions o = smallBench(dir, 1);
  o.fresh = true;
  o.seed = 99;  // other instances than the kept set the journal was made from
  refuse(o, "was made with other instances");
  o = smallBench(dir, 1);
  o.agents = {"random", "oracle"};
  refuse(o, "was made with other agents");
  o = smallBench(dir, 1);
  o.episodes = 2;
  refuse(o, "was made with other episodes");
  o = smallBench(dir, 1);
  o.agents = {"random", "oracle"};
  o.params["oracle"]["max_queries"] = 10;
  refuse(o, "agents");
  o = smallBench(dir, 1);
  o.agents = {"nearest_first", "random"};
  refuse(o, "agents");
  // A scene file that differs in one value is another scene.
  nlohmann::json scene =
      readJsonFile(std::string(ORTAMP_SOURCE_DIR) + "/scenes/default_scene.json");
  scene["object"]["obstacle_rgba"][0] = 0.5;
  writeFileAtomically(dir + "/../scene_mismatch.json", scene.dump());
  o = smallBench(dir, 1);
  o.scene_path = dir + "/../scene_mismatch.json";
  refuse(o, "was made with other scene");
  // A journal without a header is not resumed either.
  const std::string no_header = before.substr(before.find('\n') + 1);
  writeFileAtomically(dir + "/episodes.jsonl", no_header);
  o = smallBench(dir, 1);
  o.resume = true;
  testing_support::expectUserError([&] { runBench(o); }, "not a journal header");
  // The same run resumes (nothing left to do).
  writeFileAtomically(dir + "/episodes.jsonl", before);
  o = smallBench(dir, 1);
  o.resume = true;
  EXPECT_EQ(runBench(o).size(), 6u);
}

TEST(Bench, AUsedOutputFolderIsRefusedUnlessResumedOrOverwritten) {
  const std::string dir = testing_support::tempDir("bench_used");
  runBench(smallBench(dir, 1));
  const std::string before = readFile(dir + "/episodes.jsonl");
  testing_support::expectUserError([&] { runBench(smallBench(dir, 1)); },
                                   "is not empty: give --resume");
  EXPECT_EQ(readFile(dir + "/episodes.jsonl"), before);
  // --overwrite removes the bench's own files (a stale plot included), not the user's.
  writeFileAtomically(dir + "/planning_time.png", "stale");
  writeFileAtomically(dir + "/notes.txt", "mine");
  BenchOptions o = smallBench(dir, 1);
  o.overwrite = true;
  o.agents = {"random"};
  runBench(o);
  EXPECT_NE(::access((dir + "/planning_time.png").c_str(), F_OK), 0) << "a stale plot stayed";
  EXPECT_EQ(readFile(dir + "/notes.txt"), "mine");
  EXPECT_EQ(testing_support::lineCount(readFile(dir + "/episodes.jsonl")), 4);
  EXPECT_EQ(readFile(dir + "/table1.md").find("nearest_first"), std::string::npos);
  o.resume = true;
  testing_support::expectUserError([&] { runBench(o); }, "either --resume or --overwrite");
  // A folder of other things, without a journal, is not resumed into either.
  const std::string other = testing_support::tempDir("bench_other");
  writeFileAtomically(other + "/notes.txt", "mine");
  o = smallBench(other, 1);
  o.resume = true;
  testing_support::expectUserError([&] { runBench(o); }, "holds no episodes.jsonl");
  o = smallBench(other + "/notes.txt", 1);
  testing_support::expectUserError([&] { runBench(o); }, "is a file, not a folder");
}

TEST(Bench, TheJournalHeaderSaysWhatTheRunWasMadeFrom) {
  const std::string dir = testing_support::tempDir("bench_header");
  BenchOptions o = smallBench(dir, 1);
  o.params["nearest_first"] = {};
  runBench(o);
  std::istringstream journal(readFile(dir + "/episodes.jsonl"));
  std::string line;
  std::getline(journal, line);
  const nlohmann::json h = parseJournalHeader(line, "journal");
  EXPECT_EQ(h.at("agents"), nlohmann::json({"random", "nearest_first"}));
  EXPECT_EQ(h.at("objects"), nlohmann::json({5}));
  EXPECT_EQ(h.at("episodes"), 3);
  EXPECT_EQ(h.at("instances").at("hashes").at("5").get<std::string>().rfind("fnv1a64:", 0), 0u);
  EXPECT_TRUE(h.at("params").at("random").is_object());
  EXPECT_EQ(h.at("scene").at("hash").get<std::string>().size(), 24u);
  const nlohmann::json summary = readJsonFile(dir + "/summary.json");
  EXPECT_EQ(summary.at("params"), h.at("params"));
  EXPECT_EQ(summary.at("instance_hashes"), h.at("instances").at("hashes"));
}

TEST(Bench, PlotsThatCannotBeDrawnAreSkippedInOneLine) {
  const std::string dir = testing_support::tempDir("bench_plots");
  // No successful episode: planning time has nothing for its log axis; attempts can be drawn.
  writeFileAtomically(dir + "/episodes.csv",
                      "agent,N,index,instance_seed,episode_seed,success,attempts,relocated,"
                      "planning_ms,env_ms,queries,failures,last_cause,error\n"
                      "random,5,0,1,2,0,5,0,1.5,2.0,0,\"i\",\"x\",\"\"\n"
                      "random,5,1,1,2,0,4,0,1.5,2.0,0,\"i\",\"x\",\"\"\n");
  writeFileAtomically(dir + "/planning_time.png", "stale");
  const auto r = runCommand("/usr/bin/python3 " + std::string(ORTAMP_SOURCE_DIR) +
                            "/scripts/plot_bench.py " + dir);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
  EXPECT_EQ(r.output, "plot_bench: planning_time.png not drawn: no successful episode to plot\n");
  EXPECT_NE(::access((dir + "/planning_time.png").c_str(), F_OK), 0) << "the stale plot stayed";
  EXPECT_EQ(::access((dir + "/attempts.png").c_str(), F_OK), 0);
  const auto missing = runCommand("/usr/bin/python3 " + std::string(ORTAMP_SOURCE_DIR) +
                                  "/scripts/plot_bench.py " + dir + "/nowhere");
  EXPECT_EQ(missing.status, 2) << missing.output;
  EXPECT_EQ(testing_support::lineCount(missing.output), 1) << missing.output;
}

// The paper's "action attempts" beside ours: a success counts its relocations (not the final
// grasp), a failure counts M_a; ours counts every action.
TEST(Bench, TableOneShowsThePapersAttemptsBesideOurs) {
  const std::string dir = testing_support::tempDir("bench_paper_attempts");
  BenchOptions o = smallBench(dir, 1);
  o.agents = {"a"};
  std::vector<EpisodeRecord> rs(3);
  for (int i = 0; i < 3; ++i) {
    rs[i].agent = "a";
    rs[i].num_objects = 5;
    rs[i].index = i;
  }
  rs[0].success = true, rs[0].relocated = 1, rs[0].attempts = 2;   // paper: 1
  rs[1].success = true, rs[1].relocated = 2, rs[1].attempts = 4;   // paper: 2 (a failed step)
  rs[2].success = false, rs[2].relocated = 3, rs[2].attempts = 5;  // paper: M_a = 5
  const nlohmann::json run = {{"instances", {{"hashes", {{"5", "h"}}}}},
                              {"params", nlohmann::json::object()},
                              {"max_actions", {{"5", 5}}},
                              {"scene", {{"path", "s"}, {"hash", "h"}}}};
  writeBenchReports(o, rs, 1.0, run);
  const std::string t1 = readFile(dir + "/table1.md");
  // (1 + 2 + 5) / 3 = 2.67, sample std 2.08; ours (2 + 4 + 5) / 3 = 3.67, std 1.53.
  EXPECT_NE(t1.find("| Number of action attempts (paper's count) | 2.67 (2.08) |"),
            std::string::npos)
      << t1;
  EXPECT_NE(t1.find("| Number of action attempts (every action) | 3.67 (1.53) |"),
            std::string::npos)
      << t1;
  const nlohmann::json summary = readJsonFile(dir + "/summary.json");
  const nlohmann::json& cell = summary.at("agents").at("a").at("5");
  EXPECT_NEAR(cell.at("attempts_paper").at("mean").get<double>(), 8.0 / 3, 1e-12);
  EXPECT_NEAR(cell.at("attempts").at("mean").get<double>(), 11.0 / 3, 1e-12);
  EXPECT_EQ(cell.at("max_actions"), 5);
  EXPECT_TRUE(summary.at("notes").contains("attempts_paper"));
}

TEST(Bench, OmplBenchmarkStatisticsReadsTheLog) {
  const std::string dir = testing_support::tempDir("bench_ompl");
  runBench(smallBench(dir, 1));
  const auto r = runCommand("cd " + dir + " && ompl_benchmark_statistics ompl_n05.log -d bench.db");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto q = runCommand("sqlite3 " + dir + "/bench.db 'SELECT COUNT(*) FROM runs;'");
  EXPECT_EQ(q.output, "6\n") << q.output;
  const auto names =
      runCommand("sqlite3 " + dir + "/bench.db 'SELECT name FROM plannerConfigs ORDER BY name;'");
  EXPECT_EQ(names.output, "nearest_first\nrandom\n");
}

TEST(Bench, BadOptionsAreUserErrors) {
  BenchOptions o = smallBench(testing_support::tempDir("bench_bad"), 1);
  o.agents = {"nope"};
  EXPECT_THROW(runBench(o), UserError);
  o = smallBench(testing_support::tempDir("bench_bad2"), 1);
  o.episodes = 51;
  EXPECT_THROW(runBench(o), UserError) << "more episodes than the kept set holds";
  o.episodes = 0;
  EXPECT_THROW(runBench(o), UserError);
  o = smallBench(testing_support::tempDir("bench_bad3"), 1);
  o.agents = {"random", "random"};
  testing_support::expectUserError([&] { runBench(o); }, "--agents: 'random' is given twice");
  o = smallBench(testing_support::tempDir("bench_bad4"), 1);
  o.objects = {5, 5};
  testing_support::expectUserError([&] { runBench(o); }, "--objects: 5 is given twice");
}

// The snapshots' marks land on the objects: the projection agrees with MuJoCo's own camera.
TEST(Snapshot, ProjectionPutsEachObjectUnderItsPixel) {
  const SceneConfig scene = testing_support::defaultScene();
  const InstanceSet set =
      readInstanceSetFile(scene, std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/n05.json");
  const Instance& inst = set.instances[0];
  World world(scene, 5);
  MjDataPtr d = world.makeData();
  world.setObjects(d.get(), inst.objects);
  for (View view : {View::kTop, View::kFront}) {
    const CameraSpec cam = defaultCamera(scene, view);
    OffscreenRenderer renderer(world, 320, 240);
    const cv::Mat img = renderer.render(d.get(), cam);
    int seen = 0;
    for (int i = 0; i < 5; ++i) {
      if (view == View::kFront && i > 0) break;  // the arm may hide obstacles from the front
      // The top of the cylinder, where the top view looks.
      cv::Point2d px;
      ASSERT_TRUE(projectToImage(cam, world.model()->vis.global.fovy, img.size(),
                                 {inst.objects[i].x_m, inst.objects[i].y_m,
                                  scene.shelf.board_top_z_m + scene.object.height_m},
                                 &px));
      ASSERT_GE(px.x, 0);
      ASSERT_LT(px.x, img.cols);
      ASSERT_GE(px.y, 0);
      ASSERT_LT(px.y, img.rows);
      const cv::Vec3b bgr = img.at<cv::Vec3b>(static_cast<int>(px.y), static_cast<int>(px.x));
      if (i == 0) {
        EXPECT_GT(bgr[2], bgr[0] + 40) << "the target is red; view " << static_cast<int>(view);
      } else {
        EXPECT_GT(bgr[0], bgr[2] + 40) << "obstacle " << i << " is blue";
      }
      ++seen;
    }
    EXPECT_GE(seen, 1);
  }
  // Behind the camera: no pixel.
  cv::Point2d px;
  const CameraSpec top = defaultCamera(scene, View::kTop);
  EXPECT_FALSE(projectToImage(top, 45, {320, 240}, {0.7, 0, 10.0}, &px));
}

TEST(Snapshot, CaptionsWrapInsteadOfBeingCut) {
  const std::string text =
      "step 3, obstacle 4: failed (ii): no collision-free approach at any yaw: the gripper hits "
      "object 2 at yaw -15 deg and the side wall at yaw 30 deg";
  const std::vector<std::string> lines = wrapText(text, 0.6, 300);
  ASSERT_GE(lines.size(), 3u);
  std::string joined;
  int baseline = 0;
  for (const std::string& l : lines) {
    EXPECT_LE(cv::getTextSize(l, cv::FONT_HERSHEY_SIMPLEX, 0.6, 1, &baseline).width, 300) << l;
    joined += (joined.empty() ? "" : " ") + l;
  }
  EXPECT_EQ(joined, text) << "every word kept, in order";
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  const int band = drawCaption(img, text);
  EXPECT_GT(band, 3 * 240 / 26) << "the band grows with the lines";
}

}  // namespace
}  // namespace ortamp

namespace ortamp {
namespace {

// A learned agent runs with the model for each N from --models, and is refused before any
// episode when that model is missing or made for another N.
TEST(Bench, LearnedAgentsLoadTheirModelPerNAndAreRefusedWithoutOne) {
  for (const std::string name : {"hybrid_sac", "dore"}) {
    SCOPED_TRACE(name);
    const std::string dir = testing_support::tempDir("bench_learned_" + name);
    const auto modelFor = [&](int n, const std::string& folder, uint64_t seed) {
      std::unique_ptr<Agent> agent = AgentRegistry::instance().make(name);
      dynamic_cast<LearningAgent&>(*agent).initialize(n, seed);
      makeDirectories(dir + "/models/" + name + "/" + folder);
      agent->save(dir + "/models/" + name + "/" + folder + "/model.pt");
    };
    BenchOptions o = smallBench(dir + "/out", 1);
    o.agents = {name};
    o.models_dir = dir + "/models";
    testing_support::expectUserError(
        [&] { runBench(o); },
        name + " needs a model for N = 5: " + dir + "/models/" + name + "/n05/model.pt is missing");
    modelFor(10, "n05", 1);  // a model in the wrong place
    testing_support::expectUserError([&] { runBench(o); }, "a model for N = 10, not for N = 5");
    modelFor(5, "n05", 1);
    const std::vector<EpisodeRecord> records = runBench(o);
    ASSERT_EQ(records.size(), 3u);
    for (const EpisodeRecord& r : records) {
      EXPECT_EQ(r.error, "") << "an untrained model still acts within the contract";
      EXPECT_GE(r.attempts, 1);
    }
    // The model's hash is in the journal header: a changed model is not resumed silently.
    modelFor(5, "n05", 2);
    o.resume = true;
    testing_support::expectUserError([&] { runBench(o); }, "other learned models");
  }
}

}  // namespace
}  // namespace ortamp
