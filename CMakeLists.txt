cmake_minimum_required(VERSION 3.20)
project(knuckle VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The static layers link into the Python module too (python/), so they are position-independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(KNUCKLE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(KNUCKLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

# Debian packages only: libeigen3-dev, libyaml-cpp-dev, libcli11-dev, libgtest-dev.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # nlohmann-json3-dev
find_package(Threads REQUIRED)

# The libraries are named for the layers they hold (docs/DESIGN.md §4):
#   knuckle_core         io, scenario, model, problem, planner, the loop and its estimators (no MuJoCo)
#   knuckle_sim          the MuJoCo plant and replay
#   knuckle_episodes     the closed loop in MuJoCo: episodes and the gripper
#   knuckle_experiments  the paper's experiments: sweep, grasp test
#   knuckle_render       OSMesa, ffmpeg, PNG
add_library(knuckle_core STATIC
  src/errors.cc
  src/files.cc
  src/cleanup.cc
  src/child_process.cc
  src/csv.cc
  src/scenario.cc
  src/belief.cc
  src/estimators/estimator.cc
  src/estimators/offset_filter.cc
  src/estimators/stiffness_fit.cc
  src/run_folder.cc
  src/trials.cc
  src/quasi_static.cc
  src/finger_problem.cc
  src/planner.cc
  src/lattice_search.cc
  src/loop.cc
  src/trace.cc
  src/progress.cc)
target_include_directories(knuckle_core PUBLIC include)
target_link_libraries(knuckle_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads PRIVATE yaml-cpp)

# The readers of user input, fuzzed (tests/fuzz/): each target is a libFuzzer binary in a clang
# build with -DKNUCKLE_FUZZ=ON (tools/fuzz.sh), and a replay of its seed corpus under ctest here.
set(KNUCKLE_FUZZ_TARGETS scenario run_folder trials)
option(KNUCKLE_FUZZ "Build only the libFuzzer targets (needs clang)" OFF)
if(KNUCKLE_FUZZ)
  foreach(t ${KNUCKLE_FUZZ_TARGETS})
    add_executable(fuzz_${t} tests/fuzz/fuzz_${t}.cc)
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${t} PRIVATE knuckle_core)
  endforeach()
  return()
endif()

# The MuJoCo ground truth: the only library besides rendering that links MuJoCo (libmujoco-dev).
# Debian's mujocoConfig.cmake (2.2.2-3) lists /usr/include/libqhull_r/ among its include folders
# without depending on the package that provides it, so CMake refuses the imported target on a
# machine without libqhull-dev. The library and its headers are all we need: find them directly.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
add_library(knuckle_sim STATIC src/plant.cc src/replay.cc)
target_include_directories(knuckle_sim SYSTEM PUBLIC ${MUJOCO_INCLUDE_DIR})
target_link_libraries(knuckle_sim PUBLIC knuckle_core ${MUJOCO_LIBRARY})
add_library(knuckle_episodes STATIC src/episode.cc src/grasp.cc)
target_link_libraries(knuckle_episodes PUBLIC knuckle_sim)
add_library(knuckle_experiments STATIC src/sweep.cc)
target_link_libraries(knuckle_experiments PUBLIC knuckle_episodes)

# Headless rendering: OSMesa only (not EGL or GLX), so that MuJoCo's GL loader picks it; zlib
# for PNG stills; ffmpeg (a program, found at run time) for video.
find_library(OSMESA_LIBRARY OSMesa REQUIRED)
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)
find_package(ZLIB REQUIRED)
add_library(knuckle_render STATIC src/renderer.cc src/video.cc src/render_episode.cc)
target_include_directories(knuckle_render SYSTEM PRIVATE ${OSMESA_INCLUDE_DIR})
target_link_libraries(knuckle_render PUBLIC knuckle_episodes ${OSMESA_LIBRARY} ZLIB::ZLIB)

# The command line, in two executables (tools/knuckle.cc): `knuckle`, the front, links only the
# core (no MuJoCo, OSMesa or Mesa's LLVM to load: `plan` and `optimal` start in milliseconds) and
# executes `knuckle-sim`, which has every command, for the commands that simulate or render.
add_library(knuckle_cli_common OBJECT tools/cli_core.cc)
target_link_libraries(knuckle_cli_common PUBLIC knuckle_core CLI11::CLI11)
add_executable(knuckle_sim_cli tools/knuckle.cc tools/cli_sim.cc tools/bench.cc)
set_target_properties(knuckle_sim_cli PROPERTIES OUTPUT_NAME knuckle-sim)
# Where the plot script is when the executable is not beside the source tree's tools/ folder.
target_compile_definitions(knuckle_sim_cli PRIVATE KNUCKLE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                                                  KNUCKLE_VERSION="${PROJECT_VERSION}")
target_link_libraries(knuckle_sim_cli PRIVATE knuckle_cli_common knuckle_experiments knuckle_render)
add_executable(knuckle_cli tools/knuckle.cc)
set_target_properties(knuckle_cli PROPERTIES OUTPUT_NAME knuckle)
target_compile_definitions(knuckle_cli PRIVATE KNUCKLE_FRONT KNUCKLE_VERSION="${PROJECT_VERSION}")
target_link_libraries(knuckle_cli PRIVATE knuckle_cli_common)
add_dependencies(knuckle_cli knuckle_sim_cli)  # the front is useless without it

# The Python bindings (pybind11-dev, python3-dev): the package knuckle in build/python/, used
# with PYTHONPATH=build/python. Debian's interpreter is the one: its numpy, pytest and pybind11
# are what apt installs (a python3 earlier on PATH, e.g. a pyenv one, has none of them).
option(KNUCKLE_PYTHON "Build the Python bindings" ON)
if(KNUCKLE_PYTHON)
  if(NOT PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(PYTHON_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(knuckle_python MODULE NO_EXTRAS src/python/bindings.cc)
  set_target_properties(knuckle_python PROPERTIES OUTPUT_NAME _knuckle
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/knuckle)
  target_link_libraries(knuckle_python PRIVATE knuckle_render)
  foreach(f __init__.py env.py spaces.py)
    configure_file(python/knuckle/${f} ${CMAKE_BINARY_DIR}/python/knuckle/${f} COPYONLY)
  endforeach()
endif()

enable_testing()
include(GoogleTest)
# One test executable: its sources, the library it tests; it finds the CLI and the models.
function(knuckle_test name lib)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${lib} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    KNUCKLE_CLI="$<TARGET_FILE:knuckle_cli>"
    KNUCKLE_MODELS="${CMAKE_CURRENT_SOURCE_DIR}/models")
  add_dependencies(${name} knuckle_cli)
  # A hang is a failure, not a stuck CI (the slowest test takes about 10 s).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# The planner: model, Eq. 2, problem, toy MCTS and the finger against the exact optimum, bad input.
knuckle_test(knuckle_tests knuckle_core
  tests/test_model.cc tests/test_cost.cc tests/test_problem.cc tests/test_mcts_toy.cc
  tests/test_planner.cc tests/test_scenario.cc tests/test_io.cc tests/test_estimators.cc)
foreach(t ${KNUCKLE_FUZZ_TARGETS})
  add_executable(fuzz_${t}_replay tests/fuzz/fuzz_${t}.cc tests/fuzz/replay_main.cc)
  target_link_libraries(fuzz_${t}_replay PRIVATE knuckle_core)
  add_test(NAME Fuzz.${t}_corpus COMMAND fuzz_${t}_replay ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/corpus/${t})
endforeach()
# Inputs and outputs as a user meets them (issue 9's reproducers), through the CLI.
knuckle_test(knuckle_safety_tests knuckle_core tests/test_safety.cc)
# Physics: MuJoCo against the closed forms of Eq. 1; episodes, sweeps, the gripper.
knuckle_test(knuckle_plant_tests knuckle_experiments tests/test_plant.cc tests/test_episode.cc tests/test_grasp.cc)
# Rendering: real frames from OSMesa, decoded by ffmpeg/ffprobe.
knuckle_test(knuckle_render_tests knuckle_render tests/test_render.cc)
# The Python package: its API against the CLI (same costs for the same scenario and seed), the
# environment in both worlds, errors as exceptions (pytest, python3-pytest).
if(KNUCKLE_PYTHON)
  add_test(NAME Python.pytest COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/tests/python)
  set(python_test_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "KNUCKLE_CLI=$<TARGET_FILE:knuckle_cli>"
      "KNUCKLE_MODELS=${CMAKE_CURRENT_SOURCE_DIR}/models" "KNUCKLE_EXAMPLES=${CMAKE_CURRENT_SOURCE_DIR}/examples")
  if(KNUCKLE_SANITIZE)
    # The interpreter is not instrumented: the sanitizer's runtime must come first. Python keeps
    # its objects to the end by design, so leaks are not checked here.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan_lib
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND python_test_env "LD_PRELOAD=${asan_lib}" "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  set_tests_properties(Python.pytest PROPERTIES ENVIRONMENT "${python_test_env}" TIMEOUT 300)
endif()
