// Writers of the bench's output: CSV, summary JSON, the paper's two tables, OMPL's benchmark
// log, and the plots (by scripts/plot_bench.py). Every file is written atomically.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bench/bench_runner.h"
#include "sim/common/json_io.h"

namespace ortamp {
namespace {

using nlohmann::json;

struct Stats {
  double mean = 0, std = 0, median = 0, p90 = 0;
  int count = 0;
};

Stats stats(std::vector<double> v) {
  Stats s;
  s.count = static_cast<int>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / v.size();
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(ss / (v.size() - 1)) : 0.0;
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  s.p90 = v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(0.9 * v.size())) - 1)];
  return s;
}

std::string csvField(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string num(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// "Action attempts" as the paper's Table 1 counts them (its six cells fit this to the printed
// digits): a successful episode counts its relocations, the final grasp not counted; a failed
// one counts M_a. Ours (`attempts`) counts every action, the final grasp and failed ones too.
double paperAttempts(const EpisodeRecord& r, int max_actions) {
  return r.success ? r.relocated : max_actions;
}

// One agent at one N: its episodes, and the statistics both the summary and the tables show.
struct Cell {
  std::vector<const EpisodeRecord*> all, ok;
  Stats planning_ms, attempts, relocated;  // over successful, all, successful episodes
  Stats paper_attempts;                    // the paper's count, over all episodes
  int agent_errors = 0;
  double successRate() const {
    return all.empty() ? 0.0 : static_cast<double>(ok.size()) / all.size();
  }
  int certified() const {
    int k = 0;
    for (const EpisodeRecord* r : all) k += r->certificate == "certified";
    return k;
  }
  int certifiedSuccesses() const {
    int k = 0;
    for (const EpisodeRecord* r : ok) k += r->certificate == "certified";
    return k;
  }
  // max_actions: M_a at this N.
  void summarise(int max_actions) {
    std::vector<double> plan, att, rel, paper;
    for (const EpisodeRecord* r : ok) {
      plan.push_back(r->planning_ms);
      rel.push_back(r->relocated);
    }
    for (const EpisodeRecord* r : all) {
      att.push_back(r->attempts);
      paper.push_back(paperAttempts(*r, max_actions));
      agent_errors += !r->error.empty();
    }
    planning_ms = stats(plan);
    attempts = stats(att);
    relocated = stats(rel);
    paper_attempts = stats(paper);
  }
};

// "mean (std)", as the paper's tables; a dash when there is nothing to average.
std::string meanStd(const Stats& s, int digits) {
  if (s.count == 0) return "–";
  return num(s.mean, digits) + " (" + num(s.std, digits) + ")";
}

}  // namespace

void writeBenchReports(const BenchOptions& opt, const std::vector<EpisodeRecord>& records,
                       double wall_seconds, const json& run) {
  std::map<std::string, std::map<int, Cell>> cells;
  for (const EpisodeRecord& r : records) {
    Cell& c = cells[r.agent][r.num_objects];
    c.all.push_back(&r);
    if (r.success) c.ok.push_back(&r);
  }
  for (auto& [agent, by_n] : cells)
    for (auto& [n, c] : by_n) c.summarise(run.at("max_actions").at(std::to_string(n)).get<int>());

  // episodes.csv
  std::ostringstream csv;
  csv << "agent,N,index,instance_seed,episode_seed,success,attempts,relocated,planning_ms,env_ms,"
         "queries,failures,last_cause,error\n";
  for (const EpisodeRecord& r : records)
    csv << r.agent << ',' << r.num_objects << ',' << r.index << ',' << r.instance_seed << ','
        << r.episode_seed << ',' << (r.success ? 1 : 0) << ',' << r.attempts << ',' << r.relocated
        << ',' << num(r.planning_ms, 3) << ',' << num(r.env_ms, 3) << ',' << r.queries << ','
        << csvField(r.failures) << ',' << csvField(r.last_cause) << ',' << csvField(r.error)
        << '\n';
  writeFileAtomically(opt.out + "/episodes.csv", csv.str());

  // summary.json
  json agents = json::object();
  for (const auto& [agent, by_n] : cells)
    for (const auto& [n, c] : by_n) {
      const Stats &p = c.planning_ms, &a = c.attempts, &l = c.relocated;
      agents[agent][std::to_string(n)] = {
          {"episodes", c.all.size()},
          {"successes", c.ok.size()},
          {"success_rate", c.successRate()},
          // Over the instances whose certificate search found a replayed plan.
          {"certified_episodes", c.certified()},
          {"success_rate_certified",
           c.certified() ? json(static_cast<double>(c.certifiedSuccesses()) / c.certified())
                         : json(nullptr)},
          {"planning_time_ms",
           {{"mean", p.mean}, {"std", p.std}, {"median", p.median}, {"p90", p.p90}}},
          {"attempts", {{"mean", a.mean}, {"std", a.std}}},
          {"attempts_paper", {{"mean", c.paper_attempts.mean}, {"std", c.paper_attempts.std}}},
          {"max_actions", run.at("max_actions").at(std::to_string(n))},
          {"relocated", {{"mean", l.mean}, {"std", l.std}}},
          {"agent_errors", c.agent_errors}};
    }
  const json summary = {
      {"agents", agents},
      {"notes",
       {{"planning_time_ms",
         "wall time inside act(), feasibility queries included; over successful episodes"},
        {"attempts",
         "every action until the episode ended, the final grasp and failed ones "
         "included; over all episodes"},
        {"attempts_paper",
         "the paper's Table 1 count: a successful episode counts its relocations (the final "
         "grasp not counted), a failed one counts M_a (max_actions); over all episodes"},
        {"relocated", "successful relocations; over successful episodes"}}},
      {"wall_seconds", wall_seconds},
      {"jobs", opt.jobs},
      {"instances", opt.fresh ? "generated from seed " + std::to_string(opt.seed)
                              : (opt.instances_dir.empty() ? std::string("bench/instances")
                                                           : opt.instances_dir)},
      {"instance_hashes", run.at("instances").at("hashes")},
      {"params", run.at("params")},
      {"scene", run.at("scene")}};
  writeFileAtomically(opt.out + "/summary.json", summary.dump(2) + "\n");

  // table1.md and table2.md, laid out as the paper's tables: one column per agent per N.
  std::ostringstream t1, t2;
  std::string head = "| Measure |", rule = "|---|";
  for (int n : opt.objects)
    for (const std::string& a : opt.agents) {
      head += " N=" + std::to_string(n) + " " + a + " |";
      rule += "---|";
    }
  const auto row = [&](const std::string& label, auto cellText) {
    std::string line = "| " + label + " |";
    for (int n : opt.objects)
      for (const std::string& a : opt.agents) line += " " + cellText(cells[a][n]) + " |";
    return line + "\n";
  };
  t1 << "Table 1: success rate, planning time and action attempts; " << opt.episodes
     << " instances per N. Mean (standard deviation); planning time over successful episodes. "
        "Action attempts, the paper's count: a successful episode counts its relocations (the "
        "final grasp not counted), a failed one counts M_a; every action: all actions taken, the "
        "final grasp and failed ones included.\n\n"
     << head << "\n"
     << rule << "\n";
  t1 << row("Success rate (%)", [](const Cell& c) { return num(100.0 * c.successRate(), 0); });
  t1 << row("Planning time (ms)", [](const Cell& c) { return meanStd(c.planning_ms, 2); });
  t1 << row("Number of action attempts (paper's count)",
            [](const Cell& c) { return meanStd(c.paper_attempts, 2); });
  t1 << row("Number of action attempts (every action)",
            [](const Cell& c) { return meanStd(c.attempts, 2); });
  t2 << "Table 2: obstacles relocated in successful episodes. Mean (standard deviation).\n\n"
     << head << "\n"
     << rule << "\n";
  t2 << row("# of relocated obstacles", [](const Cell& c) { return meanStd(c.relocated, 2); });
  writeFileAtomically(opt.out + "/table1.md", t1.str());
  writeFileAtomically(opt.out + "/table2.md", t2.str());

  // OMPL's benchmark log, one experiment (file) per N, agents as planners.
  char host[256] = "localhost";
  ::gethostname(host, sizeof host - 1);
  char date[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
  for (int n : opt.objects) {
    std::ostringstream log;
    log << "ORTAMP-Bench version 0.1.0\n"
        << "Experiment ortamp_n" << n << "\n"
        << "0 experiment properties\n"
        << "Running on " << host << "\n"
        << "Starting at " << date << "\n"
        << "<<<|\nOR-TAMP on the shelf, N = " << n << " objects, " << opt.episodes
        << " instances\n|>>>\n"
        << "<<<|\n|>>>\n"
        << opt.seed << " is the random seed\n"
        << "0 seconds per run\n"
        << "0 MB per run\n"
        << opt.episodes << " runs per planner\n"
        << wall_seconds << " seconds spent to collect the data\n"
        << "0 enum types\n"
        << opt.agents.size() << " planners\n";
    for (const std::string& a : opt.agents) {
      log << a << "\n0 common properties\n"
          << "8 properties for each run\n"
          << "time REAL\nsolved BOOLEAN\nattempts INTEGER\nrelocated INTEGER\n"
          << "env_time REAL\nqueries INTEGER\ninstance INTEGER\nepisode_seed VARCHAR(24)\n";
      const Cell& c = cells[a][n];
      log << c.all.size() << " runs\n";
      for (const EpisodeRecord* r : c.all)
        log << num(r->planning_ms / 1000.0, 6) << "; " << (r->success ? 1 : 0) << "; "
            << r->attempts << "; " << r->relocated << "; " << num(r->env_ms / 1000.0, 6) << "; "
            << r->queries << "; " << r->index << "; " << r->episode_seed << "; \n";
      log << ".\n";
    }
    char name[32];
    std::snprintf(name, sizeof name, "/ompl_n%02d.log", n);
    writeFileAtomically(opt.out + name, log.str());
  }

  // The plots: last run's PNGs go first, so a plot that cannot be drawn now never shows old
  // data beside the new tables. The script says itself what it skipped and why.
  for (const char* png : {"/planning_time.png", "/attempts.png"})
    std::remove((opt.out + png).c_str());
  if (opt.plots) {
    const std::string cmd = "/usr/bin/python3 '" + std::string(ORTAMP_SOURCE_DIR) +
                            "/scripts/plot_bench.py' '" + opt.out + "'";
    const int status = std::system(cmd.c_str());
    if (status != 0)
      std::fprintf(stderr, "warning: plots not written (scripts/plot_bench.py exited with %d)\n",
                   WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  }
}

}  // namespace ortamp
