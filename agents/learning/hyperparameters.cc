#include "agents/learning/hyperparameters.h"

#include <cmath>
#include <fstream>

#include "sim/common/errors.h"

namespace ortamp::learning {

nlohmann::json readHyperparameterFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UserError(path + ": cannot read the hyperparameter file");
  nlohmann::json file;
  try {
    file = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw UserError(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!file.is_object()) throw UserError(path + ": not a JSON object of settings");
  return file;
}

double hyperparameter(const nlohmann::json& file, const std::string& path, const std::string& key) {
  if (!file.contains(key) || !file[key].is_number())
    throw UserError(path + ": missing the number '" + key + "'");
  return file[key].get<double>();
}

void refuseUnknownKeys(const Agent& agent, const nlohmann::json& file, const std::string& path) {
  for (const auto& [key, v] : file.items())
    if (!agent.hasParam(key)) throw UserError(path + ": unknown parameter '" + key + "'");
}

std::string paramsToJson(const Agent& agent) {
  nlohmann::json j = nlohmann::json::object();
  for (const AgentParam& p : agent.params()) j[p.name] = p.value;
  return j.dump();
}

void paramsFromJson(Agent& agent, const std::string& text, const std::string& path,
                    const std::set<std::string>& keep, MissingParams missing,
                    const std::map<std::string, double>& absent_means) {
  const auto fail = [&](const std::string& what) {
    throw UserError(path + ": not a usable file of this agent (" + what + ")");
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    fail("its parameters are not JSON");
  }
  if (!j.is_object()) fail("its parameters are not a JSON object");
  for (const auto& [key, v] : j.items()) {
    if (!agent.hasParam(key) || !v.is_number()) fail("unknown parameter '" + key + "'");
    if (keep.count(key)) continue;
    agent.setParam(key, v.get<double>());
  }
  for (const auto& [key, value] : absent_means)
    if (!j.contains(key) && agent.hasParam(key)) agent.setParam(key, value);
  if (missing == MissingParams::kRefuse)
    for (const AgentParam& p : agent.params())
      if (!j.contains(p.name) && !absent_means.count(p.name))
        fail("it has no parameter '" + p.name +
             "': written by an older version; resume it with that version or start afresh");
}

void requireSameParams(const std::string& text, const std::string& path,
                       const std::vector<std::pair<std::string, double>>& same,
                       const std::string& what) {
  const nlohmann::json params = nlohmann::json::parse(text, nullptr, false);
  for (const auto& [key, mine] : same) {
    if (!params.is_object() || !params.contains(key) || !params[key].is_number())
      throw UserError(path + ": not a usable file of this agent (no " + key + ")");
    if (params[key].get<double>() != mine)
      throw UserError(path + ": learned with " + key + " = " + params[key].dump() +
                      ", this run has " + nlohmann::json(mine).dump() +
                      " (--init-from needs the same " + what + ")");
  }
}

int positiveInt(double value, const std::string& agent, const std::string& what) {
  if (!(value >= 1) || value != std::floor(value) || value > 1e9)
    throw UserError(agent + ": " + what + " must be a positive integer");
  return static_cast<int>(value);
}

}  // namespace ortamp::learning
