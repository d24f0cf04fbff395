cmake_minimum_required(VERSION 3.22)
project(ortamp_bench LANGUAGES C CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The Python extension modules link the same static libraries, so everything is position
# independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(ORTAMP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ORTAMP_WERROR "Treat warnings in our own code as errors" OFF)
# The Python module (python/): off under the sanitizers, whose runtime Python does not load first.
if(ORTAMP_SANITIZE)
  set(ORTAMP_PYTHON_DEFAULT OFF)
else()
  set(ORTAMP_PYTHON_DEFAULT ON)
endif()
option(ORTAMP_PYTHON "Build the Python module ortamp into build/python" ${ORTAMP_PYTHON_DEFAULT})

# Every dependency comes from a Debian 12 package (scripts/setup.sh installs them).
find_package(mujoco REQUIRED)
find_package(ompl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Ceres REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Torch QUIET PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_library(OSMESA_LIBRARY OSMesa REQUIRED)
if(NOT Torch_FOUND)
  message(FATAL_ERROR "LibTorch not found: run scripts/setup.sh (package libtorch-dev)")
endif()

set(ORTAMP_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Wunused -Woverloaded-virtual -Wdouble-promotion)
if(ORTAMP_WERROR)
  list(APPEND ORTAMP_WARNINGS -Werror)
endif()
if(ORTAMP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Our own targets get the warnings; third-party headers are included as SYSTEM.
function(ortamp_target_defaults target)
  target_compile_options(${target} PRIVATE ${ORTAMP_WARNINGS})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()

# ---- sim/: the world, kinematics, IK, collision, rendering (no LibTorch here) ----
add_library(ortamp_sim STATIC
  sim/json_io.cc
  sim/scene_config.cc
  sim/instance.cc
  sim/scene_builder.cc
  sim/mujoco_guard.cc
  sim/world.cc
  sim/renderer.cc
  sim/robot_chain.cc
  sim/robot_urdf.cc
  sim/arm_kinematics.cc
  sim/ik.cc
  sim/grasp_seed_table.cc
  sim/arm_planner.cc
  sim/clear_spot.cc
  sim/grasp_sweep.cc
  sim/feasibility.cc
  sim/relocation_search.cc
  sim/instance_certificate.cc
  sim/env.cc
  sim/scene_calibration.cc
)
ortamp_target_defaults(ortamp_sim)
target_compile_definitions(ortamp_sim PRIVATE ORTAMP_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
# OpenBLAS first on every link line: Ceres pulls in ATLAS's libf77blas, which otherwise comes
# before LibTorch's libblas.so.3 and so answers LibTorch's sgemm_; ATLAS made a training run about
# 1.7x slower (36.5 s against 21.0 s for 6000 hybrid_sac steps at N = 5). Nothing in sim/ calls
# BLAS (Ceres solves the IK with DENSE_QR on Eigen); the order only decides whose sgemm_ wins.
find_library(ORTAMP_OPENBLAS NAMES libopenblas.so.0 openblas
  PATHS /usr/lib/x86_64-linux-gnu/openblas-pthread)
if(NOT ORTAMP_OPENBLAS)
  message(FATAL_ERROR "OpenBLAS not found: run scripts/setup.sh (package libopenblas0-pthread)")
endif()
target_link_libraries(ortamp_sim PUBLIC ${ORTAMP_OPENBLAS}
  mujoco::mujoco nlohmann_json::nlohmann_json Eigen3::Eigen
  ${OpenCV_LIBS} ${OSMESA_LIBRARY} Ceres::ceres
  ${OMPL_LIBRARIES} ${urdfdom_LIBRARIES})
target_include_directories(ortamp_sim SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
target_include_directories(ortamp_sim SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_include_directories(ortamp_sim SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# ---- agents/ and baselines/: one source file per agent, registered by ORTAMP_REGISTER_AGENT.
# An OBJECT library, so the static registrations are never dropped by the linker.
# The learned agents and their shared training code (agents/learning/) are the only LibTorch users.
file(GLOB ORTAMP_AGENT_SOURCES CONFIGURE_DEPENDS agents/*.cc agents/learning/*.cc baselines/*.cc)
add_library(ortamp_agents OBJECT ${ORTAMP_AGENT_SOURCES})
ortamp_target_defaults(ortamp_agents)
target_include_directories(ortamp_agents SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
target_compile_definitions(ortamp_agents PRIVATE ORTAMP_AGENTS_DIR="${PROJECT_SOURCE_DIR}/agents"
  ORTAMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(ortamp_agents PUBLIC ortamp_sim ${TORCH_LIBRARIES})

# ---- bench/: the runner and its reports ----
add_library(ortamp_bench STATIC bench/bench_runner.cc bench/bench_report.cc bench/snapshot.cc)
ortamp_target_defaults(ortamp_bench)
target_compile_definitions(ortamp_bench PRIVATE ORTAMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Links the agents' objects only where an executable is made (they must not sit in an archive,
# where the linker would drop the unreferenced registrations).
target_link_libraries(ortamp_bench PUBLIC ortamp_sim Threads::Threads)

# ---- the `ortamp` executable ----
add_executable(ortamp
  bench/cli/main.cc
  bench/cli/instance_source.cc
  bench/cli/cmd_scene.cc
  bench/cli/cmd_play.cc
  bench/cli/cmd_bench.cc
  bench/cli/cmd_render_episode.cc
  bench/cli/cmd_urdf.cc
  bench/cli/cmd_calibrate.cc
  bench/cli/cmd_train.cc
)
ortamp_target_defaults(ortamp)
target_link_libraries(ortamp PRIVATE ortamp_bench ortamp_agents CLI11::CLI11)

# ---- tests ----
enable_testing()
include(GoogleTest)
add_library(ortamp_test_main STATIC tests/test_main.cc)
ortamp_target_defaults(ortamp_test_main)
target_link_libraries(ortamp_test_main PUBLIC ortamp_sim GTest::gtest)
target_compile_definitions(ortamp_test_main PUBLIC ORTAMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

function(ortamp_test name)
  add_executable(${name} tests/${name}.cc)
  ortamp_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ortamp_test_main ${ARGN})
  target_compile_definitions(${name} PRIVATE
    ORTAMP_CLI="$<TARGET_FILE:ortamp>")
  add_dependencies(${name} ortamp)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

ortamp_test(test_scene)
ortamp_test(test_urdf)
ortamp_test(test_instance)
ortamp_test(test_render)
ortamp_test(test_cli GTest::gmock)
ortamp_test(test_ik)
ortamp_test(test_feasibility)
ortamp_test(test_clear_spot)
ortamp_test(test_grasp_sweep)
ortamp_test(test_motion_certificate)
ortamp_test(test_env)
ortamp_test(test_agents ortamp_bench ortamp_agents)
ortamp_test(test_bench ortamp_bench ortamp_agents GTest::gmock)
ortamp_test(test_replay ortamp_agents)
ortamp_test(test_learning ortamp_agents)
ortamp_test(test_dore ortamp_agents)

# ---- python/: `import ortamp` (pybind11), built into build/python ----
if(ORTAMP_PYTHON)
  # Debian's interpreter, which has numpy (python3-numpy); another python3 on PATH may not.
  set(ORTAMP_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the module is built for")
  set(PYTHON_EXECUTABLE ${ORTAMP_PYTHON_EXECUTABLE})
  find_package(pybind11 CONFIG REQUIRED)
  set(ORTAMP_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/ortamp)
  pybind11_add_module(ortamp_py_core MODULE NO_EXTRAS python/core_module.cc)
  pybind11_add_module(ortamp_py_bench MODULE NO_EXTRAS python/bench_module.cc)
  set_target_properties(ortamp_py_core PROPERTIES OUTPUT_NAME _core)
  set_target_properties(ortamp_py_bench PROPERTIES OUTPUT_NAME _bench)
  foreach(t ortamp_py_core ortamp_py_bench)
    ortamp_target_defaults(${t})
    set_target_properties(${t} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ORTAMP_PYTHON_DIR})
  endforeach()
  target_link_libraries(ortamp_py_core PRIVATE ortamp_sim)
  target_link_libraries(ortamp_py_bench PRIVATE ortamp_bench ortamp_agents)
  file(GLOB ORTAMP_PY_SOURCES CONFIGURE_DEPENDS python/ortamp/*.py)
  set(ORTAMP_PY_COPIES)
  foreach(f ${ORTAMP_PY_SOURCES})
    get_filename_component(base ${f} NAME)
    add_custom_command(OUTPUT ${ORTAMP_PYTHON_DIR}/${base}
      COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${ORTAMP_PYTHON_DIR}/${base}
      DEPENDS ${f})
    list(APPEND ORTAMP_PY_COPIES ${ORTAMP_PYTHON_DIR}/${base})
  endforeach()
  add_custom_target(ortamp_python ALL DEPENDS ${ORTAMP_PY_COPIES} ortamp_py_core ortamp_py_bench)
  add_test(NAME python_module
    COMMAND ${ORTAMP_PYTHON_EXECUTABLE} -m unittest discover -s ${PROJECT_SOURCE_DIR}/tests/python -v)
  set_tests_properties(python_module PROPERTIES TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;ORTAMP_CLI=$<TARGET_FILE:ortamp>;ORTAMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# ---- micro benchmarks ----
add_executable(bench_micro bench/micro/bench_micro.cc)
ortamp_target_defaults(bench_micro)
target_link_libraries(bench_micro PRIVATE ortamp_sim ortamp_agents benchmark::benchmark)
target_compile_definitions(bench_micro PRIVATE ORTAMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
