# One GoogleTest executable from every tests/cpp/test_*.cpp: drop a file in and it is built.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB SIMPNET_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
add_executable(simpnet_tests ${SIMPNET_TEST_SOURCES})
# fcl: test_collision_checker.cpp checks the checker against brute-force FCL calls.
target_link_libraries(simpnet_tests PRIVATE simpnet::core GTest::gtest_main Threads::Threads fcl)
# Fixtures shared with the benchmarks (tests/support: the complex workspace).
target_include_directories(simpnet_tests PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
# test_srdf.cpp tests the skip-pair disk cache through its private header (cpp/src/skip_cache.h).
target_include_directories(simpnet_tests PRIVATE "${PROJECT_SOURCE_DIR}/cpp/src")
target_compile_options(simpnet_tests PRIVATE -Wall -Wextra)
target_compile_definitions(simpnet_tests PRIVATE SIMPNET_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
target_compile_definitions(simpnet_tests PRIVATE SIMPNET_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
# Discovered when ctest runs, so a new TEST() needs no re-configure.
gtest_discover_tests(simpnet_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "SIMPNET_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/skip_cache")

# cmake --install into a temporary prefix, then build and run examples/check_motion against it.
add_test(NAME install_find_package
         COMMAND bash "${PROJECT_SOURCE_DIR}/tests/install/test_find_package.sh"
                 "${CMAKE_BINARY_DIR}" "${PROJECT_SOURCE_DIR}/examples/check_motion"
                 "${CMAKE_COMMAND}" "${CMAKE_GENERATOR}")
set_tests_properties(install_find_package PROPERTIES LABELS install TIMEOUT 600)
