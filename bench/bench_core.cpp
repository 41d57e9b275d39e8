// Per-state costs on the SPEC's complex workspace: forward kinematics, a state check and the
// check of a 1 rad collision-free segment at the default 0.05 rad resolution.
#include <benchmark/benchmark.h>

#include <simpnet/simpnet.h>

#include <random>
#include <vector>

#include "bench_commit.h"  // SIMPNET_GIT_COMMIT, the commit this binary was built from
#include "complex_workspace.h"
#include "random_config.h"

namespace {

using simpnet::Config;

const simpnet::Robot& robot() {
  static const simpnet::Robot r = simpnet::Robot::ur5e();
  return r;
}

const simpnet::CollisionChecker& checker() {
  static const simpnet::CollisionChecker c(robot(), simpnet::bench::complex_workspace());
  return c;
}


constexpr int kSetSize = 256;

/// Fixed (seeded) sets of valid and invalid configurations in the complex workspace.
struct StateSets {
  std::vector<Config> valid, invalid, mixed;
  StateSets() {
    std::mt19937 rng(2025);
    while (static_cast<int>(valid.size()) < kSetSize || static_cast<int>(invalid.size()) < kSetSize) {
      Config q = simpnet::bench::random_config(rng, robot());
      auto& set = checker().is_valid(q) ? valid : invalid;
      if (static_cast<int>(set.size()) < kSetSize) set.push_back(q);
      if (static_cast<int>(mixed.size()) < kSetSize) mixed.push_back(q);  // natural proportion
    }
  }
};

const StateSets& states() {
  static const StateSets s;
  return s;
}

/// Collision-free 1 rad segments (random valid start, random direction).
const std::vector<std::pair<Config, Config>>& free_segments() {
  static const std::vector<std::pair<Config, Config>> segments = [] {
    std::vector<std::pair<Config, Config>> out;
    std::mt19937 rng(7);
    std::normal_distribution<double> normal;
    for (const Config& a : states().valid) {
      if (out.size() >= 64) break;
      for (int attempt = 0; attempt < 20; ++attempt) {
        Config direction(a.size());
        for (int j = 0; j < a.size(); ++j) direction[j] = normal(rng);
        const Config b = a + direction.normalized();
        if (checker().check_motion(a, b, 0.05)) {
          out.emplace_back(a, b);
          break;
        }
      }
    }
    return out;
  }();
  return segments;
}

void BM_JointPositions(benchmark::State& state) {
  const auto& qs = states().mixed;
  double out[3 * 6];
  std::size_t i = 0;
  for (auto _ : state) {
    robot().joint_positions(qs[i].data(), out);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
    i = (i + 1) % qs.size();
  }
}
BENCHMARK(BM_JointPositions)->Unit(benchmark::kMicrosecond);

void run_is_valid(benchmark::State& state, const std::vector<Config>& qs) {
  std::size_t i = 0, valid = 0;
  for (auto _ : state) {
    const bool ok = checker().is_valid(qs[i]);
    benchmark::DoNotOptimize(ok);
    valid += ok;
    i = (i + 1) % qs.size();
  }
  state.counters["valid_fraction"] =
      static_cast<double>(valid) / static_cast<double>(state.iterations());
}

void BM_IsValid_Valid(benchmark::State& state) { run_is_valid(state, states().valid); }
void BM_IsValid_Invalid(benchmark::State& state) { run_is_valid(state, states().invalid); }
void BM_IsValid_Mixed(benchmark::State& state) { run_is_valid(state, states().mixed); }
BENCHMARK(BM_IsValid_Valid)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IsValid_Invalid)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IsValid_Mixed)->Unit(benchmark::kMicrosecond);

void BM_CheckMotion_1rad_Free(benchmark::State& state) {
  const auto& segments = free_segments();
  if (segments.empty()) {
    state.SkipWithError("no collision-free 1 rad segment found");
    return;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const bool ok = checker().check_motion(segments[i].first, segments[i].second, 0.05);
    benchmark::DoNotOptimize(ok);
    i = (i + 1) % segments.size();
  }
  state.counters["states_per_call"] = simpnet::segment_steps(1.0, 0.05) + 1;
  state.counters["segments"] = static_cast<double>(segments.size());
}
BENCHMARK(BM_CheckMotion_1rad_Free)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("simpnet_version", simpnet::version());
  benchmark::AddCustomContext("git_commit", SIMPNET_GIT_COMMIT);
  benchmark::AddCustomContext("workspace", "complex (SPEC.md section 2, unseen table layout)");
  benchmark::AddCustomContext("obstacles", std::to_string(checker().scene().size()));
  // Build the fixed sets outside the timed loops.
  benchmark::AddCustomContext("free_segments", std::to_string(free_segments().size()));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
