# Micro-benchmarks of the per-state work (Google Benchmark); `ctest -L bench` runs them and
# writes bench_core.json in the build directory.
find_package(benchmark REQUIRED)
# Fixtures shared with the tests (tests/support: the complex workspace).
include_directories("${PROJECT_SOURCE_DIR}/tests/support")

# The commit the benchmarks are built from (bench_commit.h: SIMPNET_GIT_COMMIT), read at every
# build; the header changes, and the benchmarks recompile, only when the commit does.
set(SIMPNET_BENCH_GENERATED "${CMAKE_CURRENT_BINARY_DIR}/generated")
add_custom_target(simpnet_bench_commit
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                          -DOUT=${SIMPNET_BENCH_GENERATED}/bench_commit.h
                          -P ${PROJECT_SOURCE_DIR}/cmake/bench_commit.cmake
                  BYPRODUCTS ${SIMPNET_BENCH_GENERATED}/bench_commit.h
                  VERBATIM)
function(simpnet_bench_uses_commit name)
  add_dependencies(${name} simpnet_bench_commit)
  target_include_directories(${name} PRIVATE ${SIMPNET_BENCH_GENERATED})
endfunction()

# A Google Benchmark program bench/<name>.cpp, run by `ctest -L bench`, writing <name>.json
# in the build directory. libbenchmark 1.7.1 reads --benchmark_min_time as plain seconds (the
# "0.2s" form is 1.8+).
function(simpnet_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE simpnet::core benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE SIMPNET_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  simpnet_bench_uses_commit(${name})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  add_test(NAME ${name}
           COMMAND ${name} --benchmark_out=${CMAKE_BINARY_DIR}/${name}.json
                   --benchmark_out_format=json --benchmark_min_time=0.2)
  set_tests_properties(${name} PROPERTIES LABELS bench TIMEOUT 300)
endfunction()

simpnet_add_benchmark(bench_core)
simpnet_add_benchmark(bench_neural)
simpnet_add_benchmark(bench_native)
# bench_native also times the engine's private kernels (cpp/src/native_kernels.h).
target_include_directories(bench_native PRIVATE "${PROJECT_SOURCE_DIR}/cpp/src")

# A Python benchmark script bench/<name>.py run by `ctest -L bench` (CI size: its ARGN), writing
# <name>.json in the build directory; only when the build knows the Python that has simpnet
# installed (scripts/test.sh passes the venv's).
function(simpnet_add_python_benchmark name)
  if(Python_EXECUTABLE)
    add_test(NAME ${name}
             COMMAND ${Python_EXECUTABLE} bench/${name}.py ${ARGN} --out ${CMAKE_BINARY_DIR}/${name}.json
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(${name} PROPERTIES LABELS bench TIMEOUT 600)
  endif()
endfunction()

# The Python backend's sampler call (TorchSampler on the shipped models).
simpnet_add_python_benchmark(bench_sampler --calls 200)

# The two collision backends side by side (bench_spheres.json) and RRTConnect on each
# (bench_spheres_planners.json: complex workspace and MotionBenchMaker-like scenes).
simpnet_add_benchmark(bench_spheres)

add_executable(bench_spheres_planners bench_spheres_planners.cpp)
target_link_libraries(bench_spheres_planners PRIVATE simpnet::core)
target_compile_options(bench_spheres_planners PRIVATE -Wall -Wextra)
add_test(NAME bench_spheres_planners
         COMMAND bench_spheres_planners --queries 40 --out ${CMAKE_BINARY_DIR}/bench_spheres_planners.json)
set_tests_properties(bench_spheres_planners PROPERTIES LABELS bench TIMEOUT 600)

# Fixed motion-check workloads (free, short, long random motions) for timings and, under
# callgrind, instruction counts (bench_motion_workloads.json).
add_executable(bench_motion_workloads bench_motion_workloads.cpp)
target_link_libraries(bench_motion_workloads PRIVATE simpnet::core)
simpnet_bench_uses_commit(bench_motion_workloads)
target_compile_options(bench_motion_workloads PRIVATE -Wall -Wextra)
add_test(NAME bench_motion_workloads
         COMMAND bench_motion_workloads --motions 16 --repeats 2 --out ${CMAKE_BINARY_DIR}/bench_motion_workloads.json)
set_tests_properties(bench_motion_workloads PROPERTIES LABELS bench TIMEOUT 300)

# The spheres backend's safety sweep against FCL, small in CI (the full 1,000,000 states:
# python bench/bench_spheres_safety.py --states 1000000).
simpnet_add_python_benchmark(bench_spheres_safety --states 30000)
# IK on reachable poses and the robot load time with and without the disk cache (the full
# 1,000 poses: python bench/bench_ik.py --poses 1000).
simpnet_add_python_benchmark(bench_ik --poses 100)
# Mesh links (the UR5e's cylinders as prism STLs) under both backends against their primitives:
# no state valid under the spheres may collide under FCL (python bench/bench_mesh.py --states 20000).
simpnet_add_python_benchmark(bench_mesh --states 4000)
# SIMPNet paper mode vs anytime mode (and RRTConnect) on hard unseen complex queries, with and
# without corner cutting; a few in CI (the measured runs: README, "anytime" and "Corner cutting").
simpnet_add_python_benchmark(bench_anytime --queries 3 --per-workspace 0 --time-limit 1 --corner-cuts 0 --cut-rrt
                             --repeats 2)
# RRTConnect with and without OMPL's simplifier on hard complex-unseen queries: plan time, the
# simplifier's share, checks per plan (the measured run: OMP_NUM_THREADS=1 python
# bench/bench_classical_plans.py, defaults).
simpnet_add_python_benchmark(bench_classical_plans --queries 5)

# Two builds or two backends timed in alternating windows in one process (bench_interleaved.json):
# the workloads are a module loaded once per side, each bound by dlmopen to its own build (in
# ctest: A the module's own library, B the same build loaded from its folder, as --b DIR does).
add_library(interleaved_workloads MODULE interleaved_workloads.cpp)
target_link_libraries(interleaved_workloads PRIVATE simpnet::core)
target_compile_options(interleaved_workloads PRIVATE -Wall -Wextra)
add_executable(bench_interleaved bench_interleaved.cpp)
target_link_libraries(bench_interleaved PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(bench_interleaved PRIVATE SIMPNET_INTERLEAVED_MODULE="$<TARGET_FILE:interleaved_workloads>"
                                                     SIMPNET_CORE_SONAME="$<TARGET_SONAME_FILE_NAME:simpnet_core>")
add_dependencies(bench_interleaved interleaved_workloads)
simpnet_bench_uses_commit(bench_interleaved)
target_compile_options(bench_interleaved PRIVATE -Wall -Wextra)
add_test(NAME bench_interleaved
         COMMAND bench_interleaved --backend-a cover --backend-b fcl --b $<TARGET_FILE_DIR:simpnet_core> --rounds 4
                 --out ${CMAKE_BINARY_DIR}/bench_interleaved.json)
set_tests_properties(bench_interleaved PROPERTIES LABELS bench TIMEOUT 300)
