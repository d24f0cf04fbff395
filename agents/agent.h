// The one interface every agent implements, learned or not (after OMPL's Planner: a small
// virtual surface, settings as named parameters, registered by name).
//
//   reset(seed)   at the start of every episode; an agent must not carry state across episodes
//                 beyond what it learned (training, load);
//   act(obs)      the next action; continuous values in [-1, 1]. Non-learned agents may call
//                 obs.query (the environment's ground-truth checks); that time is planning time.
//
// Thread rules: one Agent instance per thread; the bench makes one per worker by the factory.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/common/errors.h"
#include "sim/task/env.h"

namespace ortamp {

// A named, documented numeric setting of an agent (like OMPL's ParamSet). A setting declared
// with a range (OMPL's declareParam with a range string) refuses a value outside it, or a
// fractional one where it counts something, when it is set: before any episode runs.
struct ParamRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool integer = false;
  std::string text() const;  // "[lo, hi]", "an integer in [lo, hi]"
};
struct AgentParam {
  std::string name;
  double value;
  std::string doc;
  std::optional<ParamRange> range;  // none: any number (checked where it is used)
};

class Agent {
 public:
  virtual ~Agent() = default;
  virtual std::string name() const = 0;
  virtual void reset(uint64_t seed) = 0;
  virtual Action act(const Observation& observation) = 0;

  // Settings, by name; setParam throws UserError for an unknown name and, for a ranged setting,
  // a value outside its range ("agent 'A': P must be in [lo, hi], got v").
  const std::deque<AgentParam>& params() const { return params_; }
  void setParam(const std::string& name, double value);
  double param(const std::string& name) const;  // throws UserError for an unknown name
  bool hasParam(const std::string& name) const { return index_.count(name) > 0; }

  // Learned agents (agents/learning/learning_agent.h: the hooks the shared training loop drives)
  // override these; the others say they are not learned. save/load: the model `act` needs.
  virtual bool learned() const { return false; }
  virtual void save(const std::string& /*path*/) const { notLearned("save"); }
  virtual void load(const std::string& /*path*/) { notLearned("load"); }

 protected:
  // Declares a setting with its default; returns a reference that stays valid. With a range,
  // the default must lie in it (a programming error otherwise).
  double& declareParam(const std::string& name, double value, const std::string& doc);
  double& declareParam(const std::string& name, double value, const std::string& doc,
                       const ParamRange& range);

 private:
  [[noreturn]] void notLearned(const char* what) const {
    throw UserError("agent '" + name() + "' is not a learned agent: nothing to " + what);
  }
  std::deque<AgentParam> params_;  // a deque: declareParam references stay valid
  std::map<std::string, size_t> index_;
};

using AgentFactory = std::function<std::unique_ptr<Agent>()>;

struct AgentInfo {
  std::string name;
  std::string summary;
  AgentFactory make;
  std::string source;  // the file that registered it (__FILE__)
};

// All agents, by name. Registration happens at static initialisation (ORTAMP_REGISTER_AGENT),
// where nothing can be reported: a name registered twice is kept as a problem, and check(),
// all() and make() throw it (`ortamp` calls check() at start-up), naming both files.
class AgentRegistry {
 public:
  static AgentRegistry& instance();
  void add(AgentInfo info);
  // Throws RegistryError naming both files when a name was registered twice.
  void check() const;
  std::vector<AgentInfo> all() const;  // sorted by name
  // Throws UserError naming the known agents when `name` is not one of them, and RegistryError
  // when the agent's name() is not the name it was registered under.
  std::unique_ptr<Agent> make(const std::string& name) const;
  bool contains(const std::string& name) const { return agents_.count(name) > 0; }

 private:
  std::map<std::string, AgentInfo> agents_;
  std::vector<std::string> problems_;
};

// A mistake in the agents' registrations (a programming error, reported before any episode runs).
class RegistryError : public std::logic_error {
 public:
  explicit RegistryError(const std::string& what) : std::logic_error(what) {}
};

struct AgentRegistrar {
  AgentRegistrar(const char* name, const char* summary, AgentFactory make, const char* source) {
    AgentRegistry::instance().add({name, summary, std::move(make), source});
  }
};

// The one line that makes an agent known to `ortamp agents`, the bench and the conformance tests.
// Put the class in an anonymous namespace: two files with the same class name otherwise share
// one implementation without a word (the One Definition Rule is broken silently).
#define ORTAMP_REGISTER_AGENT(Class, name, summary)               \
  static const ::ortamp::AgentRegistrar ortamp_registrar_##Class( \
      name, summary, [] { return std::make_unique<Class>(); }, __FILE__)

}  // namespace ortamp
