# libFuzzer harnesses for the C++ loaders (issue 8). Clang only:
#   cmake -S . -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DSIMPNET_SANITIZE=address \
#         -DSIMPNET_BUILD_FUZZERS=ON -DSIMPNET_BUILD_TESTS=OFF -DSIMPNET_BUILD_BENCHMARKS=OFF
#   ninja -C build/fuzz fuzz_urdf fuzz_scene
#   build/fuzz/fuzz/fuzz_urdf -max_total_time=600 fuzz/corpus/urdf   (see fuzz/README.md)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SIMPNET_BUILD_FUZZERS needs clang++ (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}: "
                      "configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# Coverage instrumentation of the library under test (the harness links libFuzzer's main).
target_compile_options(simpnet_core PRIVATE -fsanitize=fuzzer-no-link)

foreach(harness fuzz_urdf fuzz_scene)
  add_executable(${harness} ${harness}.cpp)
  target_link_libraries(${harness} PRIVATE simpnet::core)
  target_compile_options(${harness} PRIVATE -fsanitize=fuzzer -Wall -Wextra)
  target_link_options(${harness} PRIVATE -fsanitize=fuzzer)
endforeach()

# Short seeded runs as tests (ctest --test-dir <build>/fuzz): a crash, a sanitizer report, an
# escaped exception or a 20 s input fails them. Longer runs by hand: fuzz/README.md.
enable_testing()
set(SIMPNET_FUZZ_RUNS_URDF 20000 CACHE STRING "Inputs fuzz_urdf_short tries (about 5 s)")
set(SIMPNET_FUZZ_RUNS_SCENE 5000 CACHE STRING "Inputs fuzz_scene_short tries (about 50 s: both backends)")
foreach(harness urdf scene)
  string(TOUPPER ${harness} upper)
  set(scratch "${CMAKE_CURRENT_BINARY_DIR}/corpus-${harness}")
  file(MAKE_DIRECTORY "${scratch}")
  add_test(NAME fuzz_${harness}_short
           COMMAND fuzz_${harness} -runs=${SIMPNET_FUZZ_RUNS_${upper}} -seed=1 -timeout=20 -rss_limit_mb=4096
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/ "${scratch}" "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${harness}")
  set_tests_properties(fuzz_${harness}_short PROPERTIES LABELS fuzz TIMEOUT 900 ENVIRONMENT
                       "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
endforeach()
