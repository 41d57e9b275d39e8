// Fixed motion-check workloads on a sphere backend (--backend spheres, the default, or cover; SPEC
// complex workspace, UR5e): free 1 rad
// motions, short 0.3 rad motions, long random motions (mostly colliding), at 0.01 rad, and
// is_valid of uniform random states (states_uniform). Prints
// JSON (per workload: motions, valid, states decided, states certified, wall time per motion or state)
// and writes it to --out; --only NAME runs one workload. Built for instruction counts, which this box's CPU steal does not
// blur: each workload runs in a function of its own, so
//   valgrind --tool=callgrind --toggle-collect='*run_workload*' build/bench/bench_motion_workloads
// ('*run_states*' for states_uniform)
// counts the motion checks alone (a build without -march=native: valgrind has no AVX-512;
// cmake -DSIMPNET_NATIVE_ARCH=OFF).
#include <simpnet/simpnet.h>

#include "bench_commit.h"  // SIMPNET_GIT_COMMIT, the commit this binary was built from

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "complex_workspace.h"
#include "random_config.h"

namespace {

using simpnet::Config;
using Motions = std::vector<std::pair<Config, Config>>;

const simpnet::Robot& robot() {
  static const simpnet::Robot r = simpnet::Robot::ur5e();
  return r;
}


Config random_direction(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Config d(robot().dof());
  for (int j = 0; j < robot().dof(); ++j) d[j] = normal(rng);
  return d.normalized();
}

/// Checks every motion `repeats` times; returns how many were valid.
__attribute__((noinline)) int run_workload(const simpnet::CollisionChecker& c, const Motions& motions, int repeats) {
  int valid = 0;
  for (int r = 0; r < repeats; ++r)
    for (const auto& [a, b] : motions) valid += c.check_motion(a, b, 0.01);
  return valid;
}

/// is_valid of every state `repeats` times; returns how many were valid.
__attribute__((noinline)) int run_states(const simpnet::CollisionChecker& c, const std::vector<Config>& states, int repeats) {
  int valid = 0;
  for (int r = 0; r < repeats; ++r)
    for (const auto& q : states) valid += c.is_valid(q.data());
  return valid;
}

}  // namespace

int main(int argc, char** argv) {
  int count = 64, repeats = 5;
  std::string out_path, only, backend = "spheres";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--motions") count = std::stoi(argv[i + 1]);
    else if (key == "--repeats") repeats = std::stoi(argv[i + 1]);
    else if (key == "--out") out_path = argv[i + 1];
    else if (key == "--only") only = argv[i + 1];
    else if (key == "--backend") backend = argv[i + 1];
    else {
      std::fprintf(stderr, "unknown option %s (expected --motions N, --repeats N, --out FILE, --only WORKLOAD, --backend NAME)\n", argv[i]);
      return 2;
    }
  }
  if (count < 1 || repeats < 1) {
    std::fprintf(stderr, "--motions and --repeats: expected >= 1\n");
    return 2;
  }
  if (backend != "spheres" && backend != "cover") {
    std::fprintf(stderr, "--backend: expected spheres or cover, got %s\n", backend.c_str());
    return 2;
  }
  const simpnet::CollisionChecker c(robot(), simpnet::bench::complex_workspace(), backend);
  std::mt19937 rng(7);
  Motions free_motions, short_motions, long_motions;
  while (static_cast<int>(free_motions.size()) < count) {
    const Config a = simpnet::bench::random_config(rng, robot());
    if (!c.is_valid(a)) continue;
    const Config b = a + random_direction(rng);
    if (c.check_motion(a, b, 0.01)) free_motions.emplace_back(a, b);
  }
  while (static_cast<int>(short_motions.size()) < count) {
    const Config a = simpnet::bench::random_config(rng, robot());
    if (c.is_valid(a)) short_motions.emplace_back(a, a + 0.3 * random_direction(rng));
  }
  while (static_cast<int>(long_motions.size()) < count) {
    const Config a = simpnet::bench::random_config(rng, robot());
    if (c.is_valid(a)) long_motions.emplace_back(a, simpnet::bench::random_config(rng, robot()));
  }
  std::string json = "{\"commit\": \"" SIMPNET_GIT_COMMIT "\", \"backend\": \"" + backend + "\", \"workloads\": [";
  const std::pair<const char*, const Motions*> workloads[] = {
      {"free_1rad", &free_motions}, {"short_0.3rad", &short_motions}, {"long_random", &long_motions}};
  bool first = true;
  // Runs one workload with the counters reset: how many calls were valid, and the seconds.
  const auto timed = [&c](auto run) {
    const_cast<simpnet::CollisionChecker&>(c).reset_counters();
    const auto t0 = std::chrono::steady_clock::now();
    const int valid = run();
    return std::pair{valid, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
  };
  for (const auto& [name, motions] : workloads) {
    if (!only.empty() && only != name) continue;
    const auto [valid, seconds] = timed([&, m = motions] { return run_workload(c, *m, repeats); });
    const auto k = c.counters();
    const double calls = static_cast<double>(motions->size()) * repeats;
    char line[512];
    std::snprintf(line, sizeof line,
                  "%s\n  {\"workload\": \"%s\", \"motions\": %zu, \"repeats\": %d, \"valid_fraction\": %.4f, "
                  "\"states_per_motion\": %.1f, \"certified_per_motion\": %.1f, \"us_per_motion\": %.2f}",
                  first ? "" : ",", name, motions->size(), repeats, valid / calls,
                  k.state_checks / calls, k.certified_states / calls, 1e6 * seconds / calls);
    json += line;
    first = false;
  }
  // Single states: uniform random ones (most collide in this workspace), one is_valid each.
  if (only.empty() || only == "states_uniform") {
    std::vector<Config> states;
    for (int i = 0; i < 16 * count; ++i) states.push_back(simpnet::bench::random_config(rng, robot()));
    const auto [valid, seconds] = timed([&] { return run_states(c, states, repeats); });
    const double calls = static_cast<double>(states.size()) * repeats;
    char line[512];
    std::snprintf(line, sizeof line,
                  "%s\n  {\"workload\": \"states_uniform\", \"states\": %zu, \"repeats\": %d, \"valid_fraction\": %.4f, "
                  "\"us_per_state\": %.3f}",
                  first ? "" : ",", states.size(), repeats, valid / calls, 1e6 * seconds / calls);
    json += line;
  }
  json += "\n]}\n";
  std::fputs(json.c_str(), stdout);
  if (!out_path.empty()) std::ofstream(out_path) << json;
  return 0;
}
