# A project that uses an installed knuckle: configure it with the install prefix on the search path,
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-example && build-example/plan_pinch
cmake_minimum_required(VERSION 3.20)
project(knuckle_example LANGUAGES CXX)

find_package(knuckle 0.16 CONFIG REQUIRED)

# The MCTS on the quasi-static model: knuckle::core alone, no MuJoCo.
add_executable(plan_pinch plan_pinch.cc)
target_link_libraries(plan_pinch PRIVATE knuckle::core)
target_compile_definitions(plan_pinch PRIVATE KNUCKLE_MODELS_DIR="${knuckle_MODELS_DIR}")

# The closed loop in MuJoCo and a still of its final pose through OSMesa: the other layers.
add_executable(episode_pinch episode_pinch.cc)
target_link_libraries(episode_pinch PRIVATE knuckle::experiments knuckle::render)
target_compile_definitions(episode_pinch PRIVATE KNUCKLE_MODELS_DIR="${knuckle_MODELS_DIR}")
