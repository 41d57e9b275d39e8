# simpnet_torch: the libtorch sampler backend (SIMPNET_WITH_TORCH). A separate library that C++
# programs link next to simpnet::core; the Python extension never links it.
if(NOT Torch_DIR AND NOT DEFINED CACHE{Torch_DIR})
  find_package(Python 3.9 COMPONENTS Interpreter)
  if(Python_Interpreter_FOUND)
    execute_process(COMMAND "${Python_EXECUTABLE}" -c "import torch; print(torch.utils.cmake_prefix_path)"
                    OUTPUT_VARIABLE SIMPNET_TORCH_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE
                    RESULT_VARIABLE SIMPNET_TORCH_FOUND_RC ERROR_QUIET)
    if(SIMPNET_TORCH_FOUND_RC EQUAL 0)
      list(APPEND CMAKE_PREFIX_PATH "${SIMPNET_TORCH_PREFIX}")
    endif()
  endif()
endif()
find_package(Torch REQUIRED)

add_library(simpnet_torch ../src/torch_sampler.cpp)
add_library(simpnet::torch ALIAS simpnet_torch)
target_link_libraries(simpnet_torch PUBLIC simpnet::core PRIVATE ${TORCH_LIBRARIES})
target_include_directories(simpnet_torch SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_compile_options(simpnet_torch PRIVATE -Wall -Wextra)
# The torch wheel's libraries live in site-packages: keep that rpath in the build tree.
set_target_properties(simpnet_torch PROPERTIES BUILD_RPATH "${TORCH_INSTALL_PREFIX}/lib")

if(SIMPNET_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_executable(simpnet_torch_tests "${PROJECT_SOURCE_DIR}/tests/torch/test_torch_sampler.cpp")
  target_link_libraries(simpnet_torch_tests PRIVATE simpnet::torch simpnet::core GTest::gtest)
  target_compile_options(simpnet_torch_tests PRIVATE -Wall -Wextra)
  set_target_properties(simpnet_torch_tests PROPERTIES BUILD_RPATH "${TORCH_INSTALL_PREFIX}/lib")
  add_test(NAME torch_sampler
           COMMAND simpnet_torch_tests "${PROJECT_SOURCE_DIR}/tests/torch/fixtures")
  set_tests_properties(torch_sampler PROPERTIES LABELS torch TIMEOUT 120)
endif()
