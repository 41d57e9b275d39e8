add_library(simpnet_core
  src/robot.cpp
  src/urdf_structure.cpp
  src/srdf.cpp
  src/skip_cache.cpp
  src/ik.cpp
  src/scene.cpp
  src/shape.cpp
  src/mesh.cpp
  src/mesh_path.cpp
  src/mesh_cover.cpp
  src/collision_checker.cpp
  src/fcl_backend.cpp
  src/pair_tables.cpp
  src/separation.cpp
  src/sphere_model.cpp
  src/sphere_backend.cpp
  src/sphere_kernels.cpp
  src/sphere_dispatch.cpp
  src/motion.cpp
  src/motion_schedule.cpp
  src/resources.cpp
  src/fcl_shapes.cpp
  src/plan_result.cpp
  src/ompl_planner.cpp
  src/node_features.cpp
  src/path_ops.cpp
  src/neural_planner.cpp
  src/interrupt.cpp
  src/native_sampler.cpp
  src/native_kernels.cpp
  src/native_linear_avx2.cpp
  src/native_linear_avx512.cpp
  src/native_attention.cpp
  src/native_layers.cpp
  src/native_simpnet.cpp
  src/native_mpnet.cpp
  src/native_kg.cpp
)
add_library(simpnet::core ALIAS simpnet_core)
set_target_properties(simpnet_core PROPERTIES
  OUTPUT_NAME simpnet_core
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME core)
target_include_directories(simpnet_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(simpnet_core PUBLIC cxx_std_17)
target_link_libraries(simpnet_core
  PUBLIC Eigen3::Eigen Threads::Threads
  # OMPL first: liborocos-kdl exports its own instantiations of Eigen templates, and the
  # dynamic linker binds OMPL's calls to whichever library it finds first (the informed samplers
  # broke with KDL's copy; see ompl_planner.cpp).
  PRIVATE $<BUILD_INTERFACE:simpnet_deps::ompl> $<BUILD_INTERFACE:fcl>
          $<BUILD_INTERFACE:simpnet_deps::kdl> $<BUILD_INTERFACE:simpnet_deps::urdf>
          $<BUILD_INTERFACE:assimp::assimp> ${CMAKE_DL_LIBS})
target_compile_options(simpnet_core PRIVATE -Wall -Wextra)
# The spheres backend's kernels: the one file built for the build machine's CPU (AVX2 where it
# has it), as VAMP does. It uses no Eigen, so its flags cannot split Eigen's alignment across
# files. Wheels (SKBUILD) stay portable: SSE2 kernels, same results.
if(SKBUILD)
  set(_simpnet_native_default OFF)
else()
  set(_simpnet_native_default ON)
endif()
option(SIMPNET_NATIVE_ARCH "Build the spheres collision kernels with -march=native" ${_simpnet_native_default})
# -fno-math-errno: sqrtf without errno, so the cylinder loop vectorises; -fno-trapping-math:
# floor may vectorise (GCC 12 keeps it scalar otherwise: the kinematics' sin and cos ran one lane
# at a time); the kernels read no floating-point exception flags. -O3: GCC's vectoriser.
set(_simpnet_kernel_flags -O3 -fno-math-errno -fno-trapping-math -ffp-contract=off)
if(SIMPNET_NATIVE_ARCH)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native SIMPNET_HAS_MARCH_NATIVE)
  if(SIMPNET_HAS_MARCH_NATIVE)
    list(APPEND _simpnet_kernel_flags -march=native)
  endif()
endif()
set_source_files_properties(src/sphere_kernels.cpp PROPERTIES COMPILE_OPTIONS "${_simpnet_kernel_flags}")
# A portable build (a wheel) compiles the kernels a second time for x86-64-v3 (AVX2, FMA, BMI2;
# GCC's target pragma, sphere_kernels_v3.cpp) and runs that copy where the CPU has it
# (sphere_dispatch.cpp): a wheel's checks then run at the native build's speed on such CPUs.
if(SIMPNET_NATIVE_ARCH AND SIMPNET_HAS_MARCH_NATIVE)
  set_source_files_properties(src/sphere_dispatch.cpp PROPERTIES COMPILE_DEFINITIONS SIMPNET_SPHERE_KERNELS_NATIVE)
elseif(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(simpnet_core PRIVATE src/sphere_kernels_v3.cpp)
  set_source_files_properties(src/sphere_kernels_v3.cpp PROPERTIES COMPILE_OPTIONS "${_simpnet_kernel_flags}")
  set_source_files_properties(src/sphere_dispatch.cpp PROPERTIES COMPILE_DEFINITIONS SIMPNET_SPHERE_KERNELS_V3)
endif()
# The native sampler's dense kernels: multiply-adds may fuse (FMA) there; the rest of the core
# keeps ISO C++'s no-contraction rounding.
set_source_files_properties(src/native_kernels.cpp src/native_linear_avx2.cpp src/native_linear_avx512.cpp src/native_attention.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=fast")
# Where Robot::ur5e() looks for robots/*.urdf, besides SIMPNET_DATA_DIR and the paths next to
# the loaded library: the source tree (build-tree use) and the configured install prefix.
target_compile_definitions(simpnet_core PRIVATE
  SIMPNET_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/python/simpnet"
  SIMPNET_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/simpnet"
  SIMPNET_VERSION="${PROJECT_VERSION}")

# The libtorch sampler backend (simpnet_torch, never linked into the Python module).
option(SIMPNET_WITH_TORCH "Build simpnet_torch, the libtorch sampler backend (Torch from the torch wheel)" OFF)
if(SIMPNET_WITH_TORCH)
  if(SIMPNET_BUILD_TESTS)
    enable_testing()  # here, before the subdirectory, so that ctest sees its test
  endif()
  add_subdirectory(torch)
endif()
