// n environments stepped together on C++ threads, with automatic reset: the engine of
// ortamp.VectorEnv (python/ortamp/vector.py arranges its results in Gymnasium's vector layout).
//
// Every env shares one World (the compiled MuJoCo model); each has its own Env (mjData,
// checker). A step checks all n actions first, so a bad one raises before any env moves; then
// `workers` threads take envs from a shared counter (the cheap steps of one env do not wait for a
// slow one of another). An env whose episode ended is reset at once with its next seed,
// splitmix64(previous seed), as a single env resets without a seed.
//
// Thread rules: call from one Python thread at a time; the GIL is released while envs step.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <climits>
#include <exception>
#include <memory>
#include <thread>
#include <vector>

#include "python/conversions.h"
#include "python/single_env.h"
#include "sim/common/random.h"
#include "sim/task/env.h"

namespace ortamp::python {

class VectorEnv {
 public:
  VectorEnv(int num_envs, int num_objects, const std::string& scene_path, int workers) {
    if (num_envs < 1)
      throw UserError("num_envs must be at least 1, got " + std::to_string(num_envs));
    if (workers < 1) throw UserError("workers must be at least 1, got " + std::to_string(workers));
    workers_ = std::min(workers, num_envs);
    world_ = makeWorld(num_objects, scene_path);
    for (int i = 0; i < num_envs; ++i) envs_.push_back(std::make_unique<Env>(world_));
    seeds_.assign(num_envs, 0);
  }

  int numEnvs() const { return static_cast<int>(envs_.size()); }
  int numObjects() const { return world_->numObjects(); }
  int workers() const { return workers_; }

  // Starts env i's episode with seeds[i] (its instance generated from that seed).
  py::tuple reset(const std::vector<uint64_t>& seeds) {
    if (seeds.size() != envs_.size())
      throw UserError("reset needs " + std::to_string(envs_.size()) + " seeds, got " +
                      std::to_string(seeds.size()));
    std::vector<Observation> obs(envs_.size());
    {
      py::gil_scoped_release nogil;
      seeds_ = seeds;
      parallel([&](size_t i) { obs[i] = envs_[i]->reset(seeds_[i]); });
    }
    py::list infos;
    for (const Observation& o : obs) infos.append(resetInfo(o));
    return py::make_tuple(stateBatch(obs), infos);
  }

  // actions: {"object": n integers, "continuous": n x 4 floats}. Returns (obs, rewards,
  // terminated, truncated, step_infos, final_observations, reset_infos): for an env whose
  // episode ended, obs holds its new episode's first observation, final_observations[i] the last
  // one of the ended episode and reset_infos[i] the new episode's info (None for the others).
  py::tuple step(py::handle actions) {
    const std::vector<Action> a = batchFromPython(actions);
    for (size_t i = 0; i < envs_.size(); ++i) {
      try {
        envs_[i]->checkAction(a[i]);
      } catch (const UserError& e) {
        throw UserError("env " + std::to_string(i) + ": " + e.what());
      }
    }
    const size_t n = envs_.size();
    std::vector<StepResult> results(n);
    std::vector<Observation> next(n);
    std::vector<char> ended(n, 0);
    {
      py::gil_scoped_release nogil;
      parallel([&](size_t i) {
        results[i] = envs_[i]->step(a[i]);
        if (results[i].terminated || results[i].truncated) {
          ended[i] = 1;
          seeds_[i] = splitmix64(seeds_[i]);
          next[i] = envs_[i]->reset(seeds_[i]);
        } else {
          next[i] = results[i].observation;
        }
      });
    }
    py::array_t<double> rewards(static_cast<py::ssize_t>(n));
    py::array_t<bool> terminated(static_cast<py::ssize_t>(n)),
        truncated(static_cast<py::ssize_t>(n));
    py::list infos, finals, reset_infos;
    for (size_t i = 0; i < n; ++i) {
      rewards.mutable_data()[i] = results[i].reward;
      terminated.mutable_data()[i] = results[i].terminated;
      truncated.mutable_data()[i] = results[i].truncated;
      infos.append(stepInfo(results[i]));
      finals.append(ended[i] ? py::object(stateArray(results[i].observation)) : py::none());
      reset_infos.append(ended[i] ? py::object(resetInfo(next[i])) : py::none());
    }
    return py::make_tuple(stateBatch(next), rewards, terminated, truncated, infos, finals,
                          reset_infos);
  }

 private:
  std::vector<Action> batchFromPython(py::handle h) const {
    const size_t n = envs_.size();
    if (!py::isinstance<py::dict>(h))
      throw UserError("a batch of actions is a dict {'object': " + std::to_string(n) +
                      " ints, 'continuous': " + std::to_string(n) + " x 4 floats}, got " +
                      typeName(h));
    const py::dict d = py::reinterpret_borrow<py::dict>(h);
    if (!d.contains("object") || !d.contains("continuous"))
      throw UserError("a batch of actions needs the keys 'object' and 'continuous'");
    const py::array objects = py::array::ensure(d["object"]);
    if (!objects || (objects.dtype().kind() != 'i' && objects.dtype().kind() != 'u'))
      throw UserError("actions 'object' must be an array of integers");
    using Values = py::array_t<double, py::array::c_style | py::array::forcecast>;
    const Values values = Values::ensure(d["continuous"]);
    if (!values) {
      PyErr_Clear();
      throw UserError("actions 'continuous' must be an array of numbers");
    }
    if (objects.ndim() != 1 || static_cast<size_t>(objects.size()) != n)
      throw UserError("actions 'object' must have shape (" + std::to_string(n) + ",)");
    if (values.ndim() != 2 || static_cast<size_t>(values.shape(0)) != n || values.shape(1) != 4)
      throw UserError("actions 'continuous' must have shape (" + std::to_string(n) + ", 4)");
    const py::array_t<long long, py::array::c_style | py::array::forcecast> ids(objects);
    std::vector<Action> out(n);
    for (size_t i = 0; i < n; ++i) {
      const long long k = ids.data()[i];
      if (k < INT_MIN || k > INT_MAX)
        throw UserError("env " + std::to_string(i) + ": action object " + std::to_string(k) +
                        " is out of range");
      out[i].object = static_cast<int>(k);
      const double* v = values.data(static_cast<py::ssize_t>(i), 0);
      out[i].base = {v[0], v[1]};
      out[i].place = {v[2], v[3]};
    }
    return out;
  }

  py::array_t<float> stateBatch(const std::vector<Observation>& obs) const {
    const py::ssize_t width = 2 * world_->numObjects();
    py::array_t<float> out({static_cast<py::ssize_t>(obs.size()), width});
    for (size_t i = 0; i < obs.size(); ++i)
      std::copy(obs[i].state.begin(), obs[i].state.end(),
                out.mutable_data(static_cast<py::ssize_t>(i), 0));
    return out;
  }

  // Runs job(i) for every env on `workers_` threads (the calling thread is one of them).
  template <typename Job>
  void parallel(const Job& job) {
    std::atomic<size_t> next{0};
    std::vector<std::exception_ptr> errors(envs_.size());
    const auto work = [&] {
      for (size_t i; (i = next.fetch_add(1)) < envs_.size();) {
        try {
          job(i);
        } catch (...) {
          errors[i] = std::current_exception();
        }
      }
    };
    std::vector<std::thread> threads;
    for (int t = 1; t < workers_; ++t) threads.emplace_back(work);
    work();
    for (std::thread& t : threads) t.join();
    for (const std::exception_ptr& e : errors)
      if (e) std::rethrow_exception(e);
  }

  std::shared_ptr<const World> world_;
  std::vector<std::unique_ptr<Env>> envs_;
  std::vector<uint64_t> seeds_;
  int workers_ = 1;
};

}  // namespace ortamp::python
