// The bench: deterministic across --jobs, resumable, and its OMPL log is read by OMPL's tools.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "bench/bench_runner.h"
#include "sim/errors.h"
#include "sim/json_io.h"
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
  // Keep two finished episodes and half a line, as an interrupted run leaves it.
  std::istringstream journal(readFile(dir + "/a/episodes.jsonl"));
  std::string l1, l2, l3;
  std::getline(journal, l1);
  std::getline(journal, l2);
  std::getline(journal, l3);
  runCommand("mkdir -p " + dir + "/b");
  {
    std::ofstream out(dir + "/b/episodes.jsonl");
    out << l1 << "\n" << l2 << "\n" << l3.substr(0, l3.size() / 2);
  }
  BenchOptions o = smallBench(dir + "/b", 1);
  o.resume = true;
  const auto resumed = runBench(o);
  EXPECT_EQ(withoutTimes(resumed), withoutTimes(full));
  // The two kept episodes were not rerun: their lines (timings included) are unchanged.
  const std::string after = readFile(dir + "/b/episodes.jsonl");
  EXPECT_NE(after.find(l1), std::string::npos);
  EXPECT_NE(after.find(l2), std::string::npos);
  EXPECT_EQ(testing_support::lineCount(after), 6);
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
}

}  // namespace
}  // namespace ortamp
