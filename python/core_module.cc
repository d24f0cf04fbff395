// ortamp._core: the C++ environment as a Python extension (pybind11). The package around it
// (python/ortamp/) gives it Gymnasium's API; this file only declares the bindings.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "python/single_env.h"
#include "python/vector_env.h"
#include "sim/common/random.h"

namespace py = pybind11;
using ortamp::python::InstanceChoice;
using ortamp::python::SingleEnv;
using ortamp::python::VectorEnv;

PYBIND11_MODULE(_core, m) {
  m.doc() = "ORTAMP-Bench's C++ environment (use ortamp.OrtampEnv and ortamp.VectorEnv)";
  // Bad input from Python (an action, an instance, a scene file) raises this, a ValueError that
  // carries the C++ message.
  py::register_exception<ortamp::UserError>(m, "OrtampError", PyExc_ValueError);

  m.def("next_seed", &ortamp::splitmix64, py::arg("seed"),
        "the episode seed an environment resets with when reset() is given no seed");

  py::class_<SingleEnv>(m, "Env")
      .def(py::init<int, const std::string&>(), py::arg("num_objects"), py::arg("scene") = "")
      .def(
          "reset",
          [](SingleEnv& env, uint64_t seed, std::optional<std::string> json,
             std::optional<std::string> set_path, int index) {
            return env.reset(seed, InstanceChoice{std::move(json), std::move(set_path), index});
          },
          py::arg("seed"), py::arg("instance_json") = py::none(), py::arg("set_path") = py::none(),
          py::arg("index") = 0)
      .def("step", &SingleEnv::step, py::arg("action"))
      .def("render", &SingleEnv::render, py::arg("view") = "front", py::arg("width") = 640,
           py::arg("height") = 480)
      .def_property_readonly("num_objects", &SingleEnv::numObjects)
      .def_property_readonly("max_actions", &SingleEnv::maxActions)
      .def_property_readonly("done", &SingleEnv::done);

  py::class_<VectorEnv>(m, "VectorEnv")
      .def(py::init<int, int, const std::string&, int>(), py::arg("num_envs"),
           py::arg("num_objects"), py::arg("scene") = "", py::arg("workers") = 1)
      .def("reset", &VectorEnv::reset, py::arg("seeds"))
      .def("step", &VectorEnv::step, py::arg("actions"))
      .def_property_readonly("num_envs", &VectorEnv::numEnvs)
      .def_property_readonly("num_objects", &VectorEnv::numObjects)
      .def_property_readonly("workers", &VectorEnv::workers);
}
