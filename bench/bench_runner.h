// The bench: every agent on the same fixed instances, one episode per (agent, N, instance), each
// with its own seed, so episodes can run in any order, on any number of threads, and be merged.
//
// Output folder: episodes.jsonl (the journal: a header line saying what the run was made from,
// then one line per finished episode, appended and flushed as each ends: --resume continues from
// it), episodes.csv, summary.json, table1.md, table2.md, ompl_nNN.log (OMPL's benchmark log
// format), planning_time.png, attempts.png.
//
// Nothing is lost or mixed silently: a non-empty output folder is refused unless the run resumes
// (and then the journal's header must match this run: instances, agents, parameters, scene) or
// overwrites (which removes the bench's own files first, so no stale plot stays beside new tables).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/model/instance.h"

namespace ortamp {

// Agent settings given on the command line: agent -> parameter -> value.
using AgentParams = std::map<std::string, std::map<std::string, double>>;

// "oracle.max_queries=3000" -> params["oracle"]["max_queries"] = 3000. Throws UserError (naming
// `option`) for a malformed assignment, a non-finite value or the same name given twice.
void parseParamAssignment(const std::string& text, const std::string& option, AgentParams* params);

class Agent;
// Sets the parameters given for `agent.name()`; throws UserError for an unknown parameter name.
void applyParams(Agent& agent, const AgentParams& params);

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
  bool overwrite = false;  // replace the bench's files in a used --out
  AgentParams params;      // --param agent.name=value
  std::string scene_path;  // empty: the default scene
  // Learned agents load DIR/<agent>/nNN/model.pt (default: results/models of the source tree).
  std::string models_dir;
  bool progress = true;  // progress with an ETA on stderr
  bool plots = true;
};

// One step of an episode as the journal keeps it: enough to replay it exactly.
struct StepRecord {
  int object = 0;                     // a_d
  std::array<double, 2> base{0, 0};   // a_c1
  std::array<double, 2> place{0, 0};  // a_c2
  std::string failure;                // "" on success, else "i" .. "iv"
  std::string cause;                  // why it failed
};

struct EpisodeRecord {
  std::string agent;
  int num_objects = 0;
  int index = 0;  // instance index within its set
  uint64_t instance_seed = 0;
  uint64_t episode_seed = 0;
  bool success = false;
  int attempts = 0;                // actions taken until the episode ended
  int relocated = 0;               // successful relocations
  double planning_ms = 0;          // wall time inside act(), feasibility queries included
  double env_ms = 0;               // the environment's own checks (excluded from planning time)
  int queries = 0;                 // feasibility queries the agent made
  std::string failures;            // failure codes of the steps, e.g. "ii,ii,-,-" ("-" = success)
  std::string last_cause;          // the cause of the last failed step
  std::string error;               // an exception or invalid action from the agent, if any
  std::vector<StepRecord> steps;   // every action and its outcome
  std::vector<ObjectXY> instance;  // the instance's objects (target first), for replay
  std::string certificate;  // the instance's certificate status ("certified", "uncertified", "")
};

// The journal's first line: what the run was made from. --resume refuses a journal whose header
// differs from the run's (the first differing field named).
// Reads a journal header line; throws UserError naming `path` if it is not one.
nlohmann::json parseJournalHeader(const std::string& line, const std::string& path);

// A short, stable content hash ("fnv1a64:<16 hex digits>") for the journal header.
std::string contentHash(const std::string& text);

// The model a learned agent loads for N objects: DIR/AGENT/nNN/model.pt, or DIR/AGENT/model.pt
// for an agent whose one model acts at any N.
std::string modelPath(const BenchOptions& options, const std::string& agent, int num_objects,
                      bool any_number_of_objects = false);

// The agent `name` with options.params applied; a learned agent with its model for N loaded
// (UserError when the model is missing, damaged or made for another N).
std::unique_ptr<Agent> makeAgentFor(const BenchOptions& options, const std::string& name, int n);

// Runs the bench and writes the output folder. Throws UserError for bad options (a learned agent
// whose model is missing, damaged or for another N among them).
std::vector<EpisodeRecord> runBench(const BenchOptions& options);

// Writers, from a complete list of records (ordered as the bench orders them).
// `run` is the journal header (instances, agents, their parameters, scene): summary.json repeats
// it.
void writeBenchReports(const BenchOptions& options, const std::vector<EpisodeRecord>& records,
                       double wall_seconds, const nlohmann::json& run);

std::string episodeToJsonLine(const EpisodeRecord& r);
bool episodeFromJsonLine(const std::string& line, EpisodeRecord* r);  // false if malformed

}  // namespace ortamp
