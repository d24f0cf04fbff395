// Conversions between the C++ environment's values and Python's, shared by the extension modules
// ortamp._core (the environments) and ortamp._bench (Python agents in the bench).
//
// An action is the dict Gymnasium's Dict space samples: {"object": int, "continuous": 4 floats
// (base_grasp, base_place, place_x, place_y)}. A malformed one raises UserError (ValueError in
// Python) naming the problem; ranges are the Env's to check (Env::checkAction).
//
// Thread rules: every function here touches Python objects; call it holding the GIL.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <climits>
#include <string>

#include "sim/common/errors.h"
#include "sim/task/env.h"

namespace ortamp::python {

namespace py = pybind11;

inline std::string typeName(py::handle h) { return py::str(py::type::of(h).attr("__name__")); }

inline int objectFromPython(py::handle h) {
  // bool is an int in Python; an object number given as True is a mistake, not 1.
  if (PyBool_Check(h.ptr()) || !PyIndex_Check(h.ptr()))
    throw UserError("action 'object' must be an integer, got " + typeName(h));
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(h.ptr()));
  if (!index) {  // an __index__ that raised
    PyErr_Clear();
    throw UserError("action 'object' must be an integer, got " + typeName(h));
  }
  const long long v = PyLong_AsLongLong(index.ptr());
  if (PyErr_Occurred()) {
    PyErr_Clear();
    throw UserError("action 'object' does not fit an integer");
  }
  if (v < INT_MIN || v > INT_MAX)
    throw UserError("action object " + std::to_string(v) + " is out of range");
  return static_cast<int>(v);
}

inline Action actionFromPython(py::handle h) {
  if (!py::isinstance<py::dict>(h))
    throw UserError("an action is a dict {'object': int, 'continuous': 4 floats}, got " +
                    typeName(h));
  const py::dict d = py::reinterpret_borrow<py::dict>(h);
  for (const auto& item : d) {
    const std::string key = py::str(item.first);
    if (key != "object" && key != "continuous")
      throw UserError("action has an unknown key '" + key + "' (expected 'object', 'continuous')");
  }
  if (!d.contains("object")) throw UserError("action is missing 'object'");
  if (!d.contains("continuous")) throw UserError("action is missing 'continuous'");
  Action a;
  a.object = objectFromPython(d["object"]);
  using Values = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const py::object raw = d["continuous"];
  Values c = Values::ensure(raw);
  if (!c) {
    PyErr_Clear();
    throw UserError("action 'continuous' must be 4 numbers, got " + typeName(raw));
  }
  if (c.ndim() != 1 || c.size() != 4)
    throw UserError(
        "action 'continuous' must hold 4 values (base_grasp, base_place, place_x, "
        "place_y), got " +
        std::to_string(c.size()) + " in " + std::to_string(c.ndim()) + " dimension(s)");
  const double* v = c.data();
  a.base = {v[0], v[1]};
  a.place = {v[2], v[3]};
  return a;
}

inline py::array_t<float> stateArray(const Observation& o) {
  py::array_t<float> out(static_cast<py::ssize_t>(o.state.size()));
  std::copy(o.state.begin(), o.state.end(), out.mutable_data());
  return out;
}

// The structured view (the same order as the state: target first, then the numbering).
inline void addView(const Observation& o, py::dict& info) {
  py::array_t<double> positions({static_cast<py::ssize_t>(o.positions.size()), py::ssize_t{2}});
  double* p = positions.mutable_data();
  for (const ObjectXY& q : o.positions) {
    *p++ = q.x_m;
    *p++ = q.y_m;
  }
  py::list ids(o.ids.size());
  for (size_t i = 0; i < o.ids.size(); ++i) ids[i] = o.ids[i];
  info["ids"] = std::move(ids);
  info["positions_m"] = std::move(positions);
  info["base_x_m"] = o.base_x_m;
  info["actions_taken"] = o.actions_taken;
  info["max_actions"] = o.max_actions;
}

inline py::dict resetInfo(const Observation& o) {
  py::dict info;
  addView(o, info);
  return info;
}

inline py::dict stepInfo(const StepResult& r) {
  py::dict info;
  const char* code = failureCode(r.info.failure);
  info["failure"] = *code ? py::object(py::str(code)) : py::object(py::none());
  info["cause"] = r.info.cause;
  py::tuple subs(4);
  for (size_t i = 0; i < 4; ++i) subs[i] = py::str(outcomeName(r.info.sub_actions[i]));
  info["sub_actions"] = std::move(subs);
  info["object_id"] = r.info.object_id;
  info["relocated"] = r.info.relocated;
  info["env_seconds"] = r.info.env_seconds;
  addView(r.observation, info);
  return info;
}

}  // namespace ortamp::python
