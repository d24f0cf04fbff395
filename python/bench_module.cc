// ortamp._bench: the bench runner open to Python agents. A Python class (reset(seed), act(obs) ->
// action dict) is registered under a name and then runs in `runBench` like any C++ agent: same
// instances, seeds and reports, planning time measured around act() as for every agent (the
// Python call and the conversions included). Loaded only by ortamp.bench, so that `import ortamp`
// does not load LibTorch with the learned agents.
//
// Thread rules: the bench calls agents from its worker threads; a Python agent takes the GIL for
// each call, so with --jobs above 1 its episodes wait for each other (and its planning times
// include that wait): bench Python agents with jobs = 1. run_bench releases the GIL while it runs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <mutex>

#include "agents/agent.h"
#include "bench/bench_runner.h"
#include "python/conversions.h"

namespace py = pybind11;

namespace ortamp::python {
namespace {

// The Python classes registered so far, by agent name (a name registered again is replaced: a
// notebook may redefine its class).
std::mutex classes_mutex;
std::map<std::string, py::object>& pythonClasses() {
  static auto* classes = new std::map<std::string, py::object>();  // never destroyed: outlives
  return *classes;                                                 // the interpreter's exit
}

class PythonAgent : public Agent {
 public:
  PythonAgent(std::string name, py::object instance)
      : name_(std::move(name)), instance_(std::move(instance)) {}
  ~PythonAgent() override {
    py::gil_scoped_acquire gil;
    instance_ = py::object();
  }

  std::string name() const override { return name_; }

  void reset(uint64_t seed) override {
    py::gil_scoped_acquire gil;
    try {
      if (py::hasattr(instance_, "reset")) instance_.attr("reset")(seed);
    } catch (py::error_already_set& e) {
      throw UserError(name_ + ".reset raised " + std::string(e.what()));
    }
  }

  Action act(const Observation& o) override {
    py::gil_scoped_acquire gil;
    try {
      return actionFromPython(instance_.attr("act")(stateArray(o)));
    } catch (py::error_already_set& e) {
      // The agent's own exception becomes the episode's error line in the bench's records.
      throw UserError(name_ + ".act raised " + std::string(e.what()));
    }
  }

 private:
  std::string name_;
  py::object instance_;
};

void registerPythonAgent(const std::string& name, py::object cls, const std::string& summary) {
  if (name.empty() || name.find_first_of(",.= \t") != std::string::npos)
    throw UserError("a Python agent's name must be non-empty without ',', '.', '=' or spaces: '" +
                    name + "'");
  std::lock_guard<std::mutex> lock(classes_mutex);
  std::map<std::string, py::object>& classes = pythonClasses();
  if (!classes.count(name)) {
    if (AgentRegistry::instance().contains(name))
      throw UserError("an agent named '" + name + "' exists already (see ortamp agents)");
    AgentRegistry::instance().add(
        {name, summary,
         [name] {
           py::gil_scoped_acquire gil;
           py::object c;
           {
             std::lock_guard<std::mutex> inner(classes_mutex);
             c = pythonClasses().at(name);
           }
           try {
             return std::unique_ptr<Agent>(std::make_unique<PythonAgent>(name, c()));
           } catch (py::error_already_set& e) {
             throw UserError("making the Python agent '" + name + "' raised " + e.what());
           }
         },
         "python"});
  }
  classes[name] = std::move(cls);
}

std::vector<std::string> agentNames() {
  std::vector<std::string> out;
  for (const AgentInfo& info : AgentRegistry::instance().all()) out.push_back(info.name);
  return out;
}

void runBenchFromPython(const std::vector<std::string>& agents, const std::vector<int>& objects,
                        int episodes, const std::string& out, int jobs,
                        const std::string& instances_dir, std::optional<uint64_t> seed, bool resume,
                        bool overwrite, const std::vector<std::string>& params,
                        const std::string& models_dir, const std::string& scene, bool plots) {
  BenchOptions b;
  b.agents = agents;
  b.objects = objects;
  b.episodes = episodes;
  b.out = out;
  b.jobs = jobs;
  b.instances_dir = instances_dir;
  if (seed && !instances_dir.empty()) throw UserError("give either instances or seed, not both");
  b.fresh = seed.has_value();
  if (seed) b.seed = *seed;
  b.resume = resume;
  b.overwrite = overwrite;
  for (const std::string& p : params) parseParamAssignment(p, "param", &b.params);
  b.models_dir = models_dir;
  b.scene_path = scene;
  b.plots = plots;
  AgentRegistry::instance().check();
  py::gil_scoped_release nogil;
  runBench(b);
}

}  // namespace
}  // namespace ortamp::python

PYBIND11_MODULE(_bench, m) {
  using namespace ortamp::python;
  m.doc() = "ORTAMP-Bench's bench runner with Python agents (use ortamp.bench)";
  // The same exception class as ortamp._core's, so callers catch one ortamp.OrtampError.
  static py::handle error =
      py::object(py::module_::import("ortamp._core").attr("OrtampError")).release();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ortamp::UserError& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });
  m.def("register_agent", &registerPythonAgent, py::arg("name"), py::arg("cls"),
        py::arg("summary") = "a Python agent");
  m.def("agent_names", &agentNames);
  m.def("run_bench", &runBenchFromPython, py::arg("agents"), py::arg("objects"),
        py::arg("episodes"), py::arg("out"), py::arg("jobs") = 1, py::arg("instances") = "",
        py::arg("seed") = py::none(), py::arg("resume") = false, py::arg("overwrite") = false,
        py::arg("params") = std::vector<std::string>{}, py::arg("models") = "",
        py::arg("scene") = "", py::arg("plots") = true);
}
