// The spheres kernels again, for x86-64-v3 CPUs (AVX2, FMA, BMI2), in a portable build (a wheel:
// SIMPNET_NATIVE_ARCH off): sphere_kernels.cpp compiled a second time into namespace spheres::v3,
// every function of it under GCC's target pragma, which sphere_dispatch.cpp calls on a CPU that
// has these instructions. The headers come first, outside the pragma, so that no inline function
// or template they define (the standard library's, Eigen's) is compiled for v3 here: the linker
// may keep any one copy of those, and it must run on every x86-64 CPU.
#include <algorithm>
#include <cmath>
#include <immintrin.h>
#include <type_traits>

#include "sphere_kernels.h"

#pragma GCC target("avx,avx2,fma,bmi,bmi2,lzcnt,popcnt,f16c,movbe")
#define SIMPNET_SPHERE_KERNELS_ISA v3
#include "sphere_kernels.cpp"
