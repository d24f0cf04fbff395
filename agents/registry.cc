#include <algorithm>
#include <cmath>
#include <sstream>

#include "agents/agent.h"

namespace ortamp {

void Agent::setParam(const std::string& name, double value) {
  const auto it = index_.find(name);
  if (it == index_.end()) {
    std::string known;
    for (const AgentParam& p : params_) known += (known.empty() ? "" : ", ") + p.name;
    throw UserError("agent '" + this->name() + "' has no parameter '" + name +
                    "' (it has: " + (known.empty() ? "none" : known) + ")");
  }
  AgentParam& p = params_[it->second];
  if (p.range) {
    const ParamRange& r = *p.range;
    if (!(value >= r.lo && value <= r.hi) || (r.integer && value != std::floor(value))) {
      std::ostringstream v;
      v << value;
      throw UserError("agent '" + this->name() + "': " + name + " must be " + r.text() + ", got " +
                      v.str());
    }
  }
  p.value = value;
}

std::string ParamRange::text() const {
  std::ostringstream s;
  s << (integer ? "an integer in [" : "in [") << lo << ", " << hi << "]";
  return s.str();
}

double Agent::param(const std::string& name) const {
  const auto it = index_.find(name);
  if (it == index_.end())
    throw UserError("agent '" + this->name() + "' has no parameter '" + name + "'");
  return params_[it->second].value;
}

double& Agent::declareParam(const std::string& name, double value, const std::string& doc) {
  index_[name] = params_.size();
  params_.push_back({name, value, doc, std::nullopt});
  return params_.back().value;
}

double& Agent::declareParam(const std::string& name, double value, const std::string& doc,
                            const ParamRange& range) {
  double& v = declareParam(name, value, doc);
  params_.back().range = range;
  setParam(name, value);  // a default outside its own range is refused like any value
  return v;
}

AgentRegistry& AgentRegistry::instance() {
  static AgentRegistry registry;
  return registry;
}

void AgentRegistry::add(AgentInfo info) {
  const std::string name = info.name;
  const auto it = agents_.find(name);
  if (it != agents_.end()) {
    problems_.push_back("agent '" + name + "' is registered twice: in " + it->second.source +
                        " and in " + info.source + " (give each agent its own name)");
    return;
  }
  agents_[name] = std::move(info);
}

void AgentRegistry::check() const {
  if (!problems_.empty()) throw RegistryError(problems_.front());
}

std::vector<AgentInfo> AgentRegistry::all() const {
  check();
  std::vector<AgentInfo> out;
  for (const auto& [name, info] : agents_) out.push_back(info);
  return out;
}

std::unique_ptr<Agent> AgentRegistry::make(const std::string& name) const {
  const auto it = agents_.find(name);
  if (it == agents_.end()) {
    std::string known;
    for (const auto& [n, info] : agents_) known += (known.empty() ? "" : ", ") + n;
    throw UserError("unknown agent '" + name + "' (known: " + known + ")");
  }
  check();
  std::unique_ptr<Agent> agent = it->second.make();
  if (agent->name() != name)
    throw RegistryError("agent registered as '" + name + "' in " + it->second.source +
                        " says its name() is '" + agent->name() + "': make the two the same");
  return agent;
}

}  // namespace ortamp
