# A standalone application using an installed SIMPNet:
#   cmake -S examples/check_motion -B build-example -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.22)
project(simpnet_check_motion LANGUAGES CXX)

find_package(simpnet REQUIRED)

add_executable(check_motion main.cpp)
target_link_libraries(check_motion PRIVATE simpnet::core)
