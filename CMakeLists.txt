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

# ---- sim/: the world by stage, one static library each (no LibTorch here) ----
# common < model < physics < motion < task: a stage links only the one below it, and
# cmake/check_layers.cmake (the ortamp_layers target, built before any library) refuses a source
# that includes a header of a higher stage.
file(GLOB_RECURSE ORTAMP_LAYERED_SOURCES CONFIGURE_DEPENDS
  sim/*.h sim/*.cc agents/*.h agents/*.cc baselines/*.h baselines/*.cc bench/*.h bench/*.cc)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/ortamp_layers.stamp
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DSTAMP=${CMAKE_BINARY_DIR}/ortamp_layers.stamp
          -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  DEPENDS ${ORTAMP_LAYERED_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  COMMENT "Checking that includes point one way (cmake/check_layers.cmake)")
add_custom_target(ortamp_layers ALL DEPENDS ${CMAKE_BINARY_DIR}/ortamp_layers.stamp)

# ortamp_sim_stage(STAGE BELOW SOURCES...): the library of sim/STAGE, linking BELOW publicly.
function(ortamp_sim_stage stage below)
  add_library(ortamp_sim_${stage} STATIC ${ARGN})
  ortamp_target_defaults(ortamp_sim_${stage})
  add_dependencies(ortamp_sim_${stage} ortamp_layers)
  if(below)
    target_link_libraries(ortamp_sim_${stage} PUBLIC ortamp_sim_${below})
  endif()
endfunction()

# OpenBLAS first on every link line: Ceres pulls in ATLAS's libf77blas, which otherwise comes
# before LibTorch's libblas.so.3 and so answers LibTorch's sgemm_ (a training step is then much
# slower, docs/experiments.md). Nothing in sim/ calls BLAS (Ceres solves the IK with DENSE_QR on
# Eigen); the order only decides whose sgemm_ wins.
find_library(ORTAMP_OPENBLAS NAMES libopenblas.so.0 openblas
  PATHS /usr/lib/x86_64-linux-gnu/openblas-pthread)
if(NOT ORTAMP_OPENBLAS)
  message(FATAL_ERROR "OpenBLAS not found: run scripts/setup.sh (package libopenblas0-pthread)")
endif()

# common: errors, JSON reading, the seeded generator.
ortamp_sim_stage(common "" sim/common/json_io.cc)
target_link_libraries(ortamp_sim_common PUBLIC ${ORTAMP_OPENBLAS} nlohmann_json::nlohmann_json
  Eigen3::Eigen)

# model: the scene configuration, instances, the robot's chain, URDF and the MJCF builder.
ortamp_sim_stage(model common
  sim/model/scene_config.cc
  sim/model/instance.cc
  sim/model/robot_names.cc
  sim/model/robot_chain.cc
  sim/model/robot_urdf.cc
  sim/model/scene_builder.cc)
target_compile_definitions(ortamp_sim_model PRIVATE ORTAMP_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
target_link_libraries(ortamp_sim_model PUBLIC ${urdfdom_LIBRARIES})
target_include_directories(ortamp_sim_model SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})

# physics: MuJoCo's model and data (World), collision, the OSMesa renderer.
ortamp_sim_stage(physics model sim/physics/mujoco_guard.cc sim/physics/world.cc
  sim/physics/renderer.cc)
target_link_libraries(ortamp_sim_physics PUBLIC mujoco::mujoco ${OpenCV_LIBS} ${OSMESA_LIBRARY})
target_include_directories(ortamp_sim_physics SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# motion: the arm's kinematics, Ceres IK, the grasp seed table, the OMPL arm planner.
ortamp_sim_stage(motion physics sim/motion/arm_kinematics.cc sim/motion/ik.cc
  sim/motion/grasp_seed_table.cc sim/motion/arm_planner.cc)
target_link_libraries(ortamp_sim_motion PUBLIC Ceres::ceres ${OMPL_LIBRARIES})
target_include_directories(ortamp_sim_motion SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})

# task: feasibility, the Env, spots and footprints, the relocation search, certificates.
ortamp_sim_stage(task motion
  sim/task/clear_spot.cc
  sim/task/grasp_sweep.cc
  sim/task/feasibility.cc
  sim/task/relocation_search.cc
  sim/task/instance_certificate.cc
  sim/task/env.cc
  sim/task/scene_calibration.cc)

# ortamp_sim: the whole of sim/, for what sits above it.
add_library(ortamp_sim INTERFACE)
target_link_libraries(ortamp_sim INTERFACE ortamp_sim_task)

# ---- agents/ and baselines/: one source file per agent, registered by ORTAMP_REGISTER_AGENT.
# An OBJECT library, so the static registrations are never dropped by the linker.
# The learned agents and their shared training code (agents/learning/) are the only LibTorch users.
file(GLOB ORTAMP_AGENT_SOURCES CONFIGURE_DEPENDS agents/*.cc agents/learning/*.cc
  agents/object_sac/*.cc baselines/*.cc)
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

# ortamp_test(DIR NAME LIBS...): the GoogleTest suite DIR/NAME.cc, one CTest test per case.
function(ortamp_test dir name)
  add_executable(${name} ${dir}/${name}.cc)
  ortamp_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ortamp_test_main ${ARGN})
  target_compile_definitions(${name} PRIVATE
    ORTAMP_CLI="$<TARGET_FILE:ortamp>")
  add_dependencies(${name} ortamp)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

ortamp_test(sim/model/test test_scene)
ortamp_test(sim/model/test test_urdf)
ortamp_test(sim/model/test test_instance)
ortamp_test(sim/physics/test test_render)
ortamp_test(sim/motion/test test_ik)
ortamp_test(sim/motion/test test_motion_certificate)
ortamp_test(sim/task/test test_feasibility)
ortamp_test(sim/task/test test_clear_spot)
ortamp_test(sim/task/test test_grasp_sweep)
ortamp_test(sim/task/test test_env)
ortamp_test(tests test_cli GTest::gmock)
ortamp_test(tests test_agents ortamp_bench ortamp_agents)
ortamp_test(tests test_bench ortamp_bench ortamp_agents GTest::gmock)
ortamp_test(tests test_replay ortamp_agents)
ortamp_test(tests test_learning ortamp_agents)
ortamp_test(tests test_dore ortamp_agents)
ortamp_test(tests test_object_sac ortamp_agents)

# The layer check refuses an upward include (a fixture tree with one) and passes the real tree.
add_test(NAME layers_refuse_an_upward_include
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/tests/data/layers_upward
          -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(layers_refuse_an_upward_include PROPERTIES PASS_REGULAR_EXPRESSION
  "sim/model/scene_names.h: includes sim/task/env.h \\(sim/model sits below physics, motion, task\\)")
add_test(NAME layers_hold_in_the_source_tree
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)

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

# ---- the pages: every command of README.md, docs/ and results/README.md, run as a reader would
# (tests/docs/test_doc_commands.py; not under the sanitizers, whose tree has no Python module).
if(ORTAMP_PYTHON)
  foreach(page README.md docs/cli.md docs/environment.md docs/agents.md results/README.md)
    string(MAKE_C_IDENTIFIER ${page} page_id)
    add_test(NAME doc_commands_${page_id}
      COMMAND ${ORTAMP_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/docs/test_doc_commands.py ${page})
    set_tests_properties(doc_commands_${page_id} PROPERTIES TIMEOUT 1200
      ENVIRONMENT "ORTAMP_SOURCE_DIR=${PROJECT_SOURCE_DIR};ORTAMP_BUILD_DIR=${CMAKE_BINARY_DIR}")
  endforeach()
  # The runner itself: a failing command fails its page, with the page's line named.
  add_test(NAME doc_commands_fail_on_a_failing_command
    COMMAND ${ORTAMP_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/docs/test_doc_commands.py
            tests/data/doc_page_failing.md)
  set_tests_properties(doc_commands_fail_on_a_failing_command PROPERTIES
    ENVIRONMENT "ORTAMP_SOURCE_DIR=${PROJECT_SOURCE_DIR};ORTAMP_BUILD_DIR=${CMAKE_BINARY_DIR}"
    PASS_REGULAR_EXPRESSION "FAIL tests/data/doc_page_failing.md:10: expected exit 0, got 3: exit 3")
endif()

# ---- micro benchmarks ----
add_executable(bench_micro bench/micro/bench_micro.cc)
ortamp_target_defaults(bench_micro)
target_link_libraries(bench_micro PRIVATE ortamp_sim ortamp_agents benchmark::benchmark)
target_compile_definitions(bench_micro PRIVATE ORTAMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
