// The bench: every agent on the same fixed instances, one episode per (agent, N, instance), each
// with its own seed, so episodes can run in any order, on any number of threads, and be merged.
//
// Output folder: episodes.jsonl (the journal, one line per finished episode, appended and
// flushed as each ends: --resume continues from it), episodes.csv, summary.json, table1.md,
// table2.md, ompl_nNN.log (OMPL's benchmark log format), planning_time.png, attempts.png.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ortamp {

struct BenchOptions {
  std::vector<std::string> agents;
  std::vector<int> objects{5, 10, 15};
  int episodes = 50;
  std::string instances_dir;  // default: bench/instances of the source tree
  bool fresh = false;         // generate the sets from `seed` instead of reading them
  uint64_t seed = 2023;
  int jobs = 1;
  std::string out;
  bool resume = false;
  std::string scene_path;  // empty: the default scene
  bool progress = true;    // progress with an ETA on stderr
  bool plots = true;
};

struct EpisodeRecord {
  std::string agent;
  int num_objects = 0;
  int index = 0;  // instance index within its set
  uint64_t instance_seed = 0;
  uint64_t episode_seed = 0;
  bool success = false;
  int attempts = 0;        // actions taken until the episode ended
  int relocated = 0;       // successful relocations
  double planning_ms = 0;  // wall time inside act(), feasibility queries included
  double env_ms = 0;       // the environment's own checks (excluded from planning time)
  int queries = 0;         // feasibility queries the agent made
  std::string failures;    // failure codes of the steps, e.g. "ii,ii,-,-" ("-" = success)
  std::string last_cause;  // the cause of the last failed step
  std::string error;       // an exception or invalid action from the agent, if any
};

// Runs the bench and writes the output folder. Throws UserError for bad options.
std::vector<EpisodeRecord> runBench(const BenchOptions& options);

// Writers, from a complete list of records (ordered as the bench orders them).
void writeBenchReports(const BenchOptions& options, const std::vector<EpisodeRecord>& records,
                       double wall_seconds);

std::string episodeToJsonLine(const EpisodeRecord& r);
bool episodeFromJsonLine(const std::string& line, EpisodeRecord* r);  // false if malformed

}  // namespace ortamp
