// A learned agent's settings: read from its hyperparameter file (agents/<agent>.json, the same for
// every N), declared as the agent's named parameters, stored in its model and checkpoint files
// as JSON and restored from them.
//
// Thread rules: none (plain functions over the caller's objects).
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "agents/agent.h"

namespace ortamp::learning {

// The file's JSON object; UserError naming the file when it is missing or not JSON.
nlohmann::json readHyperparameterFile(const std::string& path);
// The number under `key`; UserError naming the file when it is missing or not a number.
double hyperparameter(const nlohmann::json& file, const std::string& path, const std::string& key);
// UserError naming the file for a key the agent does not declare (a typo must not pass unseen).
void refuseUnknownKeys(const Agent& agent, const nlohmann::json& file, const std::string& path);

// The agent's parameters as a JSON object (text), for its files.
std::string paramsToJson(const Agent& agent);
// What a file that lacks one of the agent's parameters (written before it existed) means.
enum class MissingParams {
  kKeepCurrent,  // a model: the current value (the agent's default or --param) stands
  kRefuse,       // a checkpoint: UserError, since resuming under a new rule is not the same run
};
// Sets the parameters stored in a file (UserError naming `path` for text that is not a JSON
// object of known numbers), except those named in `keep`. A parameter named in `absent_means`
// that the file lacks takes that value (with kKeepCurrent instead of keeping the current one,
// with kRefuse instead of refusing the file): a setting whose meaning before it existed is known.
void paramsFromJson(Agent& agent, const std::string& text, const std::string& path,
                    const std::set<std::string>& keep = {},
                    MissingParams missing = MissingParams::kKeepCurrent,
                    const std::map<std::string, double>& absent_means = {});

// For a run started from a saved file (--init-from): each setting in `same` must have the value
// the file was learned with (its stored parameters, `text`). UserError naming `path` and the
// setting otherwise, ending with "(--init-from needs the same <what>)".
void requireSameParams(const std::string& text, const std::string& path,
                       const std::vector<std::pair<std::string, double>>& same,
                       const std::string& what);

// A setting that must be a positive integer (sizes, counts); UserError naming agent and setting.
int positiveInt(double value, const std::string& agent, const std::string& what);

}  // namespace ortamp::learning
