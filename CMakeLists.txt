cmake_minimum_required(VERSION 3.20)
project(knuckle VERSION 0.16 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The static layers link into the Python module too (python/), so they are position-independent.
# -fno-semantic-interposition: position-independent code still inlines and calls its own
# functions directly (nothing here is meant to be interposed); without it the planner ran 10-20 %
# slower than the same code built without -fPIC.
if(NOT DEFINED CMAKE_POSITION_INDEPENDENT_CODE)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
if(CMAKE_POSITION_INDEPENDENT_CODE)
  add_compile_options(-fno-semantic-interposition)
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(KNUCKLE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The test targets and ctest's tests; setup.py's wheel build turns them off (it builds the Python
# module alone, and then needs no libgtest-dev).
option(KNUCKLE_TESTS "Build the tests and register them with ctest" ON)
if(KNUCKLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

# Debian packages only: libeigen3-dev, libyaml-cpp-dev, libcli11-dev, libgtest-dev (the tests').
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
if(KNUCKLE_TESTS)
  find_package(GTest REQUIRED)
endif()
find_package(nlohmann_json 3 REQUIRED)  # nlohmann-json3-dev
find_package(Threads REQUIRED)
include(GNUInstallDirs)

# One library per layer (docs/DESIGN.md §4), its sources the layer's folder src/<layer>/, its
# headers include/knuckle/<layer>/; each links the layers below it, in this order (bottom first):
#   io  mcts  scenario  model  problem  estimators  planners  worlds  loop  records   (the core: no MuJoCo)
#   sim  episodes  render  experiments                                                  (MuJoCo, OSMesa)
# tests/layering_test.py fails on an include of a layer above the including file's.
set(KNUCKLE_CORE_LAYERS io mcts scenario model problem estimators planners worlds loop records)
set(KNUCKLE_LAYERS ${KNUCKLE_CORE_LAYERS} sim episodes render experiments)
function(knuckle_layer layer)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${layer}/*.cc)
  if(sources)
    add_library(knuckle_${layer} STATIC ${sources})
    set(scope PUBLIC)
  else()  # header-only (the generic MCTS)
    add_library(knuckle_${layer} INTERFACE)
    set(scope INTERFACE)
  endif()
  target_link_libraries(knuckle_${layer} ${scope} ${ARGN})
endfunction()
knuckle_layer(io Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
# The headers from the source tree here, from <prefix>/include in an install; the headers need C++20.
target_include_directories(knuckle_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(knuckle_io PUBLIC cxx_std_20)
knuckle_layer(mcts knuckle_io)
knuckle_layer(scenario knuckle_mcts)
target_link_libraries(knuckle_scenario PRIVATE yaml-cpp)  # the only user of yaml-cpp
knuckle_layer(model knuckle_scenario)
knuckle_layer(problem knuckle_model)
knuckle_layer(estimators knuckle_problem)
knuckle_layer(planners knuckle_estimators)
knuckle_layer(worlds knuckle_planners)
knuckle_layer(loop knuckle_worlds)
knuckle_layer(records knuckle_loop)
# The core as one target, for what uses all of it (the CLI front, the tests, a consumer).
add_library(knuckle_core INTERFACE)
target_link_libraries(knuckle_core INTERFACE knuckle_records)

# The readers of user input, fuzzed (tests/fuzz/): each target is a libFuzzer binary in a clang
# build with -DKNUCKLE_FUZZ=ON (tools/fuzz.sh), and a replay of its seed corpus under ctest here.
set(KNUCKLE_FUZZ_TARGETS scenario run_folder trials marker paths)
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

# MuJoCo (libmujoco-dev) and OSMesa (libosmesa6-dev) by path, as imported targets knuckle::mujoco
# and knuckle::osmesa; the installed package config recreates them (the file says why).
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/knuckle_system_libraries.cmake)
if(knuckle_SYSTEM_LIBRARIES_MISSING)
  message(FATAL_ERROR "not found: ${knuckle_SYSTEM_LIBRARIES_MISSING} (install libmujoco-dev, libosmesa6-dev and libnlopt-cxx-dev)")
endif()

# The MuJoCo ground truth: with rendering, the only layer that links MuJoCo.
knuckle_layer(sim knuckle_core knuckle::mujoco)
knuckle_layer(episodes knuckle_sim)

# Headless rendering: OSMesa only (not EGL or GLX), so that MuJoCo's GL loader picks it; zlib
# for PNG stills; ffmpeg (a program, found at run time) for video.
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)
find_package(ZLIB REQUIRED)
knuckle_layer(render knuckle_episodes knuckle::osmesa ZLIB::ZLIB)
target_include_directories(knuckle_render SYSTEM PRIVATE ${OSMESA_INCLUDE_DIR})

# The experiments draw the paper's Fig. 5 (the goal poses) with the renderer; the design study
# optimises with NLopt.
knuckle_layer(experiments knuckle_render)
target_link_libraries(knuckle_experiments PRIVATE knuckle::nlopt)

# Installed as knuckle::core … knuckle::render (find_package(knuckle)); the same names work in a
# project that adds this one as a subfolder.
foreach(layer ${KNUCKLE_LAYERS} core)
  set_target_properties(knuckle_${layer} PROPERTIES EXPORT_NAME ${layer})
  add_library(knuckle::${layer} ALIAS knuckle_${layer})
endforeach()

# The command line, in two executables (tools/knuckle.cc): `knuckle`, the front, links only the
# core (no MuJoCo, OSMesa or Mesa's LLVM to load: `plan` and `optimal` start in milliseconds) and
# executes `knuckle-sim`, which has every command, for the commands that simulate or render.
add_library(knuckle_cli_common OBJECT tools/cli_core.cc)
target_link_libraries(knuckle_cli_common PUBLIC knuckle_core CLI11::CLI11)
add_executable(knuckle_sim_cli tools/knuckle.cc tools/cli_sim.cc tools/bench.cc tools/cli_calibrate.cc
               tools/cli_design.cc)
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
  # Beside the module: every python/knuckle/*.py (a new one is picked up at the next build) and the
  # models as knuckle/models/ (the scenarios and the MJCF they name relative to themselves), the
  # layout of the wheel setup.py builds; knuckle._paths.models_dir() finds them in either. Each is
  # copied again when it changes (configure_file makes it a dependency of the configuration).
  file(GLOB knuckle_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/knuckle/*.py)
  foreach(f ${knuckle_python_sources})
    get_filename_component(name ${f} NAME)
    configure_file(${f} ${CMAKE_BINARY_DIR}/python/knuckle/${name} COPYONLY)
  endforeach()
  file(GLOB knuckle_python_models CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/models/*.yaml
                                                    ${CMAKE_CURRENT_SOURCE_DIR}/models/*.xml)
  foreach(f ${knuckle_python_models})
    get_filename_component(name ${f} NAME)
    configure_file(${f} ${CMAKE_BINARY_DIR}/python/knuckle/models/${name} COPYONLY)
  endforeach()
endif()

# `cmake --install build --prefix P`: headers to P/include/knuckle, the static libraries to P/lib,
# the CLI to P/bin, the models and the plot script to P/share/knuckle (where the CLI looks for
# the script: bin/../share/knuckle/plot_sweep.py), a CMake package (find_package(knuckle CONFIG),
# targets knuckle::core … knuckle::render, knuckle_MODELS_DIR) and a pkg-config file. examples/cpp
# is a consumer; tests/install_test.sh builds it against a fresh prefix.
set(KNUCKLE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/knuckle)
set(KNUCKLE_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/knuckle)
set(KNUCKLE_INSTALL_MODELSDIR ${KNUCKLE_INSTALL_DATADIR}/models)
list(TRANSFORM KNUCKLE_LAYERS PREPEND knuckle_ OUTPUT_VARIABLE KNUCKLE_LAYER_TARGETS)
install(TARGETS ${KNUCKLE_LAYER_TARGETS} knuckle_core
        EXPORT knuckleTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# Both executables in bin/: the front executes the knuckle-sim beside it.
install(TARGETS knuckle_cli knuckle_sim_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The Python package (wheel-free): PYTHONPATH=P/lib/python3/dist-packages, Debian's layout.
if(KNUCKLE_PYTHON)
  install(DIRECTORY ${CMAKE_BINARY_DIR}/python/knuckle DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages
          PATTERN __pycache__ EXCLUDE)
endif()
install(DIRECTORY include/knuckle DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY models/ DESTINATION ${KNUCKLE_INSTALL_MODELSDIR})
install(PROGRAMS tools/plot_sweep.py tools/plot_calibration.py tools/plot_design.py DESTINATION ${KNUCKLE_INSTALL_DATADIR})
install(EXPORT knuckleTargets NAMESPACE knuckle:: DESTINATION ${KNUCKLE_INSTALL_CMAKEDIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/knuckleConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/knuckleConfig.cmake
                              INSTALL_DESTINATION ${KNUCKLE_INSTALL_CMAKEDIR}
                              PATH_VARS KNUCKLE_INSTALL_MODELSDIR)
# Before 1.0 a minor version may change the API.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/knuckleConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/knuckleConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/knuckleConfigVersion.cmake
              cmake/knuckle_system_libraries.cmake
        DESTINATION ${KNUCKLE_INSTALL_CMAKEDIR})
# A sanitized build's static libraries need the sanitizers' runtime in whatever links them, an
# installed consumer too (tools/test.sh --sanitize runs tests/install_test.sh).
if(KNUCKLE_SANITIZE)
  set(KNUCKLE_SANITIZE_LINK_FLAGS -fsanitize=address,undefined)
  target_link_options(knuckle_io INTERFACE ${KNUCKLE_SANITIZE_LINK_FLAGS})
endif()
# pkg-config: the prefix is found from the .pc file's own place (${pcfiledir}), so the file is
# right in whatever prefix `cmake --install --prefix` chose. The layers come in link order, then
# what they link: the libraries as this build found them.
file(RELATIVE_PATH KNUCKLE_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" KNUCKLE_PC_TO_PREFIX "${KNUCKLE_PC_TO_PREFIX}")
get_target_property(KNUCKLE_EIGEN_INCLUDE_DIRS Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
list(TRANSFORM KNUCKLE_EIGEN_INCLUDE_DIRS PREPEND -I)
list(JOIN KNUCKLE_EIGEN_INCLUDE_DIRS " " KNUCKLE_PC_EIGEN_CFLAGS)
set(KNUCKLE_PC_LAYERS ${KNUCKLE_LAYERS})
list(REMOVE_ITEM KNUCKLE_PC_LAYERS mcts)  # header-only
list(REVERSE KNUCKLE_PC_LAYERS)
list(TRANSFORM KNUCKLE_PC_LAYERS PREPEND -lknuckle_)
list(JOIN KNUCKLE_PC_LAYERS " " KNUCKLE_PC_LIBS)
configure_file(cmake/knuckle.pc.in ${CMAKE_CURRENT_BINARY_DIR}/knuckle.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/knuckle.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The rest of this file is the tests.
if(NOT KNUCKLE_TESTS)
  return()
endif()
enable_testing()
include(GoogleTest)
# The layering (docs/DESIGN.md §4): no file includes a header of a layer above its own.
add_test(NAME Layering.no_file_includes_a_layer_above_its_own
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tests/layering_test.py ${CMAKE_CURRENT_SOURCE_DIR} ${KNUCKLE_LAYERS})
# One test executable: its sources, the library it tests; it finds the CLI and the models. The tests
# mirror the tree: tests/<layer>/<concept>_test.cc specifies src/<layer>/'s code, in the folder of
# the highest layer it includes (tests/layering_test.py checks); a binary takes the folders of the
# layers given after LAYERS, and the files given after FILES.
function(knuckle_test name lib)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "LAYERS;FILES")
  set(sources ${arg_FILES})
  foreach(layer ${arg_LAYERS})
    file(GLOB layer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/${layer}/*_test.cc)
    list(APPEND sources ${layer_sources})
  endforeach()
  add_executable(${name} ${sources})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)  # fixture.h, <layer>/*_fixture.h
  target_link_libraries(${name} PRIVATE ${lib} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    KNUCKLE_CLI="$<TARGET_FILE:knuckle_cli>"
    KNUCKLE_MODELS="${CMAKE_CURRENT_SOURCE_DIR}/models")
  add_dependencies(${name} knuckle_cli)
  # A hang is a failure, not a stuck CI (the slowest test takes about 10 s).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# The core's layers (no MuJoCo), io up to records: Eq. 1 and 2, the problem, the generic MCTS, the
# planners against the exact optimum, the estimators, the loop, the run folder and the trials.
knuckle_test(knuckle_tests knuckle_core LAYERS ${KNUCKLE_CORE_LAYERS})
foreach(t ${KNUCKLE_FUZZ_TARGETS})
  add_executable(fuzz_${t}_replay tests/fuzz/fuzz_${t}.cc tests/fuzz/replay_main.cc)
  target_link_libraries(fuzz_${t}_replay PRIVATE knuckle_core)
  add_test(NAME Fuzz.${t}_corpus COMMAND fuzz_${t}_replay ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/corpus/${t})
endforeach()
# The CLI's tests (tests/cli/), one binary each, as a user meets the program:
# inputs and outputs: data loss, hangs and refusals found by probing it.
knuckle_test(knuckle_safety_tests knuckle_core FILES tests/cli/safety_test.cc)
# Inputs that were taken badly: the cut-off inside a search, cut-off traces, NaN flags, models that
# make MuJoCo allocate without bound, FIFOs; through the CLI and the readers and checks themselves.
knuckle_test(knuckle_input_tests knuckle_render FILES tests/cli/inputs_test.cc)
# Interrupts at any moment, a file-size limit, output names that look like options: through the
# CLI, with the real ffmpeg. Under the sanitizers the interrupt loop runs fewer rounds.
knuckle_test(knuckle_interrupt_tests knuckle_core FILES tests/cli/interrupts_test.cc)
if(KNUCKLE_SANITIZE)
  target_compile_definitions(knuckle_interrupt_tests PRIVATE KNUCKLE_SANITIZED)
endif()
# MuJoCo's layers: the plant against the closed forms of Eq. 1 (sim/), episodes and the gripper
# (episodes/), the sweep (experiments/).
knuckle_test(knuckle_plant_tests knuckle_experiments LAYERS sim episodes experiments)
# Rendering (render/): real frames from OSMesa, decoded by ffmpeg/ffprobe.
knuckle_test(knuckle_render_tests knuckle_render LAYERS render)
# The Python package: its API against the CLI (same costs for the same scenario and seed), the
# environment in both worlds, errors as exceptions (pytest, python3-pytest).
if(KNUCKLE_PYTHON)
  add_test(NAME Python.pytest COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/tests/python)
  set(python_test_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "KNUCKLE_CLI=$<TARGET_FILE:knuckle_cli>"
      "KNUCKLE_MODELS=${CMAKE_CURRENT_SOURCE_DIR}/models" "KNUCKLE_EXAMPLES=${CMAKE_CURRENT_SOURCE_DIR}/examples")
  if(KNUCKLE_SANITIZE)
    # The interpreter is not instrumented: the sanitizer's runtime must come first, and the C++
    # runtime with it (ASan's __cxa_throw interceptor needs the real one when the module throws).
    # Python keeps its objects to the end by design, so leaks are not checked here.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan_lib
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so OUTPUT_VARIABLE cxx_lib
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND python_test_env "LD_PRELOAD=${asan_lib}:${cxx_lib}" "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
    # Each determinism check over 3 seeds rather than 20 (tests/python/test_gymnasium_api.py): the
    # Release suite runs all 20; here the bindings' memory is what is checked.
    list(APPEND python_test_env "KNUCKLE_TEST_SEEDS=3")
  endif()
  # The timeout leaves room for the sanitized build, several times slower.
  set_tests_properties(Python.pytest PROPERTIES ENVIRONMENT "${python_test_env}" TIMEOUT 900)
  # The package as pip makes it (pyproject.toml, setup.py): the wheel, pip install into a venv,
  # import and plan, uninstall, on a copy of the tree. A packaging test, which builds the module
  # afresh in Release, so it runs in the Release suite alone, not again in the sanitized one.
  # Most of its time is the module's build; the timeout leaves room for a machine busy with the
  # rest of the suite.
  if(NOT KNUCKLE_SANITIZE)
    add_test(NAME Python.pip_install
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/python/pip_install_test.sh ${CMAKE_CURRENT_SOURCE_DIR})
    # COST (seconds, as ctest counts them): the long test starts first on a fresh clone, when ctest
    # has no timings of its own yet to order by.
    set_tests_properties(Python.pip_install PROPERTIES TIMEOUT 900 COST 130)
  endif()
endif()
# The install and the process-level recipes (GNU parallel over shards) run in the Release suite
# alone: they test packaging and the orchestration of processes, whose code the in-process tests
# (sweep_test.cc, design_study_test.cc) run under the sanitizers too. CI's time goes to those.
if(NOT KNUCKLE_SANITIZE)
  # The install: a consumer of examples/cpp built against a fresh prefix, by CMake and by pkg-config.
  add_test(NAME Install.consumer_builds_against_prefix
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(Install.consumer_builds_against_prefix PROPERTIES TIMEOUT 300)
  # Sharding as docs/results.md shows it: 4 shards under GNU parallel, merged, against one process.
  add_test(NAME Sweep.four_shards_with_gnu_parallel_equal_one_process
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/shards_test.sh $<TARGET_FILE:knuckle_cli> ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(Sweep.four_shards_with_gnu_parallel_equal_one_process PROPERTIES TIMEOUT 300)
  # A design study's shards the same way (docs/design.md).
  add_test(NAME Design.three_shards_with_gnu_parallel_equal_one_process
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/design_shards_test.sh $<TARGET_FILE:knuckle_cli> ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(Design.three_shards_with_gnu_parallel_equal_one_process PROPERTIES TIMEOUT 300)
endif()
# tools/setup.sh on a tiny project with apt-get faked: one line per step, the log, the failures.
add_test(NAME Setup.one_line_per_step_and_the_log_on_failure
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/setup_test.sh ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(Setup.one_line_per_step_and_the_log_on_failure PROPERTIES TIMEOUT 300)
