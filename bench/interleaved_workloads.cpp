// The workloads bench_interleaved times, built as a module that bench_interleaved loads once per
// library build (each copy in a linker namespace of its own, bound to that build's
// libsimpnet_core). C functions only, so the two copies share no C++ symbol.
#include <simpnet/simpnet.h>

#include <cstdio>
#include <ctime>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "complex_workspace.h"
#include "random_config.h"

namespace {

struct Workloads {
  simpnet::Robot robot = simpnet::Robot::ur5e();
  std::unique_ptr<simpnet::CollisionChecker> checker;
  /// 0: 1024 uniform random states; 1, 2: 1024 that this checker finds valid, invalid;
  /// 3: 64 free 1 rad motions (a, b in turn).
  std::vector<std::vector<simpnet::Config>> sets;
};

double thread_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

extern "C" {

/// The SPEC's complex workspace (UR5e, the unseen table layout) on `backend`, and the workloads.
/// nullptr when the backend is refused (the message goes to stderr).
void* simpnet_interleaved_make(const char* backend) try {
  auto w = std::make_unique<Workloads>();
  w->checker = std::make_unique<simpnet::CollisionChecker>(w->robot, simpnet::bench::complex_workspace(), backend);
  std::mt19937 rng(2025);  // bench_spheres' mixed states
  const auto random_state = [&] { return simpnet::bench::random_config(rng, w->robot); };
  std::vector<simpnet::Config> uniform, valid, invalid, motions;
  while (uniform.size() < 1024 || valid.size() < 1024 || invalid.size() < 1024) {
    const simpnet::Config q = random_state();
    if (uniform.size() < 1024) uniform.push_back(q);
    auto& side = w->checker->is_valid(q) ? valid : invalid;
    if (side.size() < 1024) side.push_back(q);
  }
  std::normal_distribution<double> normal;
  while (motions.size() < 128) {
    const simpnet::Config a = random_state();
    if (!w->checker->is_valid(a)) continue;
    simpnet::Config d(a.size());
    for (int j = 0; j < d.size(); ++j) d[j] = normal(rng);
    const simpnet::Config b = a + d.normalized();
    if (!w->checker->check_motion(a, b, 0.01)) continue;
    motions.push_back(a), motions.push_back(b);
  }
  w->sets = {uniform, valid, invalid, motions};
  return w.release();
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_interleaved: %s\n", e.what());
  return nullptr;
}

/// Thread CPU time per call (microseconds) of `passes` passes over workload `set` (0..3).
double simpnet_interleaved_time(void* handle, int set, int passes) {
  auto& w = *static_cast<Workloads*>(handle);
  const auto& qs = w.sets.at(static_cast<std::size_t>(set));
  int valid = 0;
  const double t0 = thread_seconds();
  if (set == 3) {
    for (int r = 0; r < passes; ++r)
      for (std::size_t i = 0; i < qs.size(); i += 2) valid += w.checker->check_motion(qs[i], qs[i + 1], 0.01);
  } else {
    for (int r = 0; r < passes; ++r)
      for (const auto& q : qs) valid += w.checker->is_valid(q.data());
  }
  const double calls = static_cast<double>(passes) * static_cast<double>(set == 3 ? qs.size() / 2 : qs.size());
  const double us = (thread_seconds() - t0) * 1e6 / calls;
  return valid >= 0 ? us : -1;  // `valid` read, so the calls are not optimised away
}

}  // extern "C"
