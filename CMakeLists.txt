cmake_minimum_required(VERSION 3.22)

# The version lives here only; pyproject.toml reads it through scikit-build-core's regex provider.
project(simpnet VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# scikit-build-core defines SKBUILD (as 2, which option() does not read as ON): a wheel build
# always builds the module.
if(SKBUILD)
  set(SIMPNET_BUILD_PYTHON ON CACHE BOOL "Build the pybind11 module simpnet._core" FORCE)
else()
  option(SIMPNET_BUILD_PYTHON "Build the pybind11 module simpnet._core" OFF)
endif()
option(SIMPNET_BUILD_TESTS "Build the C++ unit tests (GoogleTest)" ON)
option(SIMPNET_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
set(SIMPNET_SANITIZE "" CACHE STRING "Build with a sanitizer: address or thread (empty = none)")
option(SIMPNET_BUILD_FUZZERS "Build the libFuzzer harnesses in fuzz/ (clang++ only)" OFF)

if(SKBUILD)
  # The wheel carries the core inside the extension: no shared library, no rpath to manage.
  set(SIMPNET_BUILD_TESTS OFF)
  set(SIMPNET_BUILD_BENCHMARKS OFF)
  set(BUILD_SHARED_LIBS OFF)
else()
  option(BUILD_SHARED_LIBS "Build libsimpnet_core as a shared library" ON)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(SimpnetSanitizers)
include(SimpnetDependencies)
include(GNUInstallDirs)

add_subdirectory(cpp)

if(SIMPNET_BUILD_PYTHON)
  add_subdirectory(cpp/bindings)
endif()

if(SIMPNET_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(SIMPNET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(SIMPNET_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(bench)
endif()

if(NOT SKBUILD)
  include(SimpnetInstall)
endif()

if(SKBUILD)
  # The shipped samplers and their cards travel inside the package: simpnet/models/.
  install(DIRECTORY models/ DESTINATION simpnet/models FILES_MATCHING PATTERN "*.pt" PATTERN "*.simpnet" PATTERN "*.md")
endif()
