# A standalone application planning with a shipped SIMPNet model through the core's native
# sampler engine: no Python, no libtorch.
#   cmake -S examples/plan_native -B build-plan -DCMAKE_PREFIX_PATH=<install prefix>
#   build-plan/plan_native models/simpnet.simpnet
cmake_minimum_required(VERSION 3.22)
project(simpnet_plan_native LANGUAGES CXX)

find_package(simpnet REQUIRED)

add_executable(plan_native main.cpp)
target_link_libraries(plan_native PRIVATE simpnet::core)
