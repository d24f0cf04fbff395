// One environment for Python: the Env, the instance sources reset() accepts, and an RGB render.
// ortamp.OrtampEnv (python/ortamp/env.py) gives it Gymnasium's names and seeding.
//
// Thread rules: use an instance from one Python thread at a time (the OSMesa context of render()
// belongs to the thread that first renders). The GIL is released while C++ resets, steps and
// renders.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstring>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/imgproc.hpp>

#include "python/conversions.h"
#include "sim/model/instance.h"
#include "sim/model/scene_config.h"
#include "sim/physics/renderer.h"
#include "sim/task/env.h"

namespace ortamp::python {

inline SceneConfig loadScene(const std::string& path) {
  try {
    return path.empty() ? loadDefaultSceneConfig() : loadSceneConfig(path);
  } catch (const UserError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw UserError(e.what());  // a bad scene file is the caller's input
  }
}

inline std::shared_ptr<const World> makeWorld(int num_objects, const std::string& scene_path) {
  if (num_objects < 1 || num_objects > 64)
    throw UserError("num_objects must be from 1 to 64, got " + std::to_string(num_objects));
  return std::make_shared<const World>(loadScene(scene_path), num_objects);
}

// The instance an episode starts from: given as JSON text (an instance file's content), as
// index `index` of an instance-set file, or generated from the episode seed (neither given).
struct InstanceChoice {
  std::optional<std::string> json;
  std::optional<std::string> set_path;
  int index = 0;
};

class InstanceLoader {
 public:
  // nullopt: generate from the seed.
  std::optional<Instance> load(const SceneConfig& scene, const InstanceChoice& c) {
    if (c.json) return instanceFromJsonText(scene, *c.json, "options['instance']");
    if (!c.set_path) return std::nullopt;
    if (!set_ || *c.set_path != set_path_) {  // one set kept: a training loop resets often
      set_ = std::make_unique<InstanceSet>(readInstanceSetFile(scene, *c.set_path));
      set_path_ = *c.set_path;
    }
    const int count = static_cast<int>(set_->instances.size());
    if (c.index < 0 || c.index >= count)
      throw UserError("options['instance']: index " + std::to_string(c.index) +
                      " is out of range 0.." + std::to_string(count - 1) + " of " + *c.set_path);
    return set_->instances[c.index];
  }

 private:
  std::unique_ptr<InstanceSet> set_;
  std::string set_path_;
};

class SingleEnv {
 public:
  SingleEnv(int num_objects, const std::string& scene_path)
      : world_(makeWorld(num_objects, scene_path)), env_(world_) {}

  py::tuple reset(uint64_t seed, const InstanceChoice& choice) {
    Observation o;
    {
      py::gil_scoped_release nogil;
      const std::optional<Instance> inst = loader_.load(world_->scene(), choice);
      o = inst ? env_.reset(*inst, seed) : env_.reset(seed);
    }
    return py::make_tuple(stateArray(o), resetInfo(o));
  }

  py::tuple step(py::handle action) {
    const Action a = actionFromPython(action);
    StepResult r;
    {
      py::gil_scoped_release nogil;
      r = env_.step(a);
    }
    return py::make_tuple(stateArray(r.observation), r.reward, r.terminated, r.truncated,
                          stepInfo(r));
  }

  // The current state as an RGB image (height, width, 3), from a named camera ("front", "top").
  py::array_t<uint8_t> render(const std::string& view, int width_px, int height_px) {
    const View v = parseView(view);
    if (env_.objects().empty()) throw UserError("render before reset: there is no board to show");
    if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192)
      throw UserError("render size must be 16..8192 pixels a side, got " +
                      std::to_string(width_px) + " x " + std::to_string(height_px));
    cv::Mat rgb;
    {
      py::gil_scoped_release nogil;
      if (!renderer_ || width_px != width_ || height_px != height_) {
        renderer_.reset();
        renderer_ = std::make_unique<OffscreenRenderer>(*world_, width_px, height_px);
        width_ = width_px;
        height_ = height_px;
      }
      if (!data_) data_ = world_->makeData();
      world_->setObjects(data_.get(), env_.objects());
      world_->setBase(data_.get(), env_.baseX());
      cv::cvtColor(renderer_->render(data_.get(), defaultCamera(world_->scene(), v)), rgb,
                   cv::COLOR_BGR2RGB);
    }
    py::array_t<uint8_t> out({rgb.rows, rgb.cols, 3});
    for (int y = 0; y < rgb.rows; ++y)
      std::memcpy(out.mutable_data(y), rgb.ptr(y), static_cast<size_t>(rgb.cols) * 3);
    return out;
  }

  int numObjects() const { return world_->numObjects(); }
  int maxActions() const { return env_.maxActions(); }
  bool done() const { return env_.done(); }

 private:
  std::shared_ptr<const World> world_;
  Env env_;
  InstanceLoader loader_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  MjDataPtr data_;
  int width_ = 0, height_ = 0;
};

}  // namespace ortamp::python
