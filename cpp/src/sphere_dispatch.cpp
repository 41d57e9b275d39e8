// Which copy of the spheres kernels runs (sphere_kernels.h): the build's own (baseline x86-64,
// or -march=native), or in a portable build the x86-64-v3 copy where the CPU has AVX2, FMA and
// BMI2. The choice is made once, at the first check: SIMPNET_SPHERE_KERNELS=baseline in the
// environment keeps the baseline copy (to compare the two, or for a tool without AVX2); any other
// value is named in a warning on stderr and ignored.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "sphere_kernels.h"

namespace simpnet::detail::spheres {
namespace {

[[maybe_unused]] bool run_v3() {
#if defined(SIMPNET_SPHERE_KERNELS_V3)
  static const bool v3 = [] {
    const char* asked = std::getenv("SIMPNET_SPHERE_KERNELS");
    if (asked && std::strcmp(asked, "baseline") == 0) return false;
    if (asked && *asked)  // not dropped silently: said once, on stderr, and the CPU decides
      std::fprintf(stderr, "simpnet: SIMPNET_SPHERE_KERNELS: expected 'baseline' or unset, got '%s'; ignored\n", asked);
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2") &&
           __builtin_cpu_supports("bmi") && __builtin_cpu_supports("popcnt") && __builtin_cpu_supports("f16c") &&
           __builtin_cpu_supports("movbe") && __builtin_cpu_supports("lzcnt");
  }();
  return v3;
#else
  return false;
#endif
}

}  // namespace

#if defined(SIMPNET_SPHERE_KERNELS_V3)
#define SIMPNET_KERNEL(name, ...) (run_v3() ? v3::name(__VA_ARGS__) : baseline::name(__VA_ARGS__))
#else
#define SIMPNET_KERNEL(name, ...) baseline::name(__VA_ARGS__)
#endif

void pose(const Model& m, const double* states, int count, Posed& out) {
  SIMPNET_KERNEL(pose, m, states, count, out);
}
void link_frame(const Posed& p, int i, int l, double* frame) { SIMPNET_KERNEL(link_frame, p, i, l, frame); }
bool scene_free(const Model& m, const Obstacles& o, Posed& p, int i, const Confirm& confirm) {
  return SIMPNET_KERNEL(scene_free, m, o, p, i, confirm);
}
bool pose_scene_free(const Model& m, const Obstacles& o, const double* state, Posed& out, const Confirm& confirm) {
  return SIMPNET_KERNEL(pose_scene_free, m, o, state, out, confirm);
}
bool self_free(const Model& m, Posed& p, int i, const Confirm& confirm) {
  return SIMPNET_KERNEL(self_free, m, p, i, confirm);
}
unsigned suspects(const Model& m, const Obstacles& o, Posed& p, int count, const Confirm& confirm,
                  unsigned* invalid) {
  return SIMPNET_KERNEL(suspects, m, o, p, count, confirm, invalid);
}
void certify(const Model& m, const Obstacles& o, Posed& p, int count, const double* delta, double* tau) {
  SIMPNET_KERNEL(certify, m, o, p, count, delta, tau);
}
unsigned table_free(const Model& m, Posed& p, int n) { return SIMPNET_KERNEL(table_free, m, p, n); }

#undef SIMPNET_KERNEL

const char* kernels_in_use() {
#if defined(SIMPNET_SPHERE_KERNELS_NATIVE)
  return "native";
#else
  return run_v3() ? "x86-64-v3" : "baseline";
#endif
}

}  // namespace simpnet::detail::spheres
