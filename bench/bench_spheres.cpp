// The collision backends (spheres, cover, fcl) side by side on the SPEC's complex workspace: is_valid per state,
// is_valid_batch per state, check_motion of free 1 rad segments at 0.01 rad. `ctest -L bench`
// writes bench_spheres.json.
#include <benchmark/benchmark.h>

#include <simpnet/simpnet.h>

#include <map>
#include <random>
#include <string>
#include <vector>

#include "complex_workspace.h"
#include "random_config.h"

namespace {

using simpnet::Config;

const simpnet::Robot& robot() {
  static const simpnet::Robot r = simpnet::Robot::ur5e();
  return r;
}

const simpnet::CollisionChecker& checker(const std::string& backend) {
  static std::map<std::string, std::unique_ptr<simpnet::CollisionChecker>> checkers;
  auto& c = checkers[backend];
  if (!c) c = std::make_unique<simpnet::CollisionChecker>(robot(), simpnet::bench::complex_workspace(), backend);
  return *c;
}


/// 1024 uniform random states (the natural valid/invalid mix), the same for both backends.
const simpnet::RowMatrix& mixed_states() {
  static const simpnet::RowMatrix qs = [] {
    std::mt19937 rng(2025);
    simpnet::RowMatrix out(1024, robot().dof());
    for (int i = 0; i < out.rows(); ++i) out.row(i) = simpnet::bench::random_config(rng, robot()).transpose();
    return out;
  }();
  return qs;
}

/// Free 1 rad segments (valid under both backends at 0.01 rad), the same for both.
const std::vector<std::pair<Config, Config>>& free_segments() {
  static const std::vector<std::pair<Config, Config>> segments = [] {
    std::vector<std::pair<Config, Config>> out;
    std::mt19937 rng(7);
    std::normal_distribution<double> normal;
    while (out.size() < 64) {
      const Config a = simpnet::bench::random_config(rng, robot());
      if (!checker("spheres").is_valid(a)) continue;
      Config d(a.size());
      for (int j = 0; j < a.size(); ++j) d[j] = normal(rng);
      const Config b = a + d.normalized();
      if (checker("spheres").check_motion(a, b, 0.01) && checker("fcl").check_motion(a, b, 0.01))
        out.emplace_back(a, b);
    }
    return out;
  }();
  return segments;
}

void BM_IsValid(benchmark::State& state, const std::string& backend) {
  const auto& c = checker(backend);
  const auto& qs = mixed_states();
  Eigen::Index i = 0;
  std::size_t valid = 0;
  for (auto _ : state) {
    const bool ok = c.is_valid(qs.row(i).data());
    benchmark::DoNotOptimize(ok);
    valid += ok;
    i = (i + 1) % qs.rows();
  }
  state.counters["valid_fraction"] = static_cast<double>(valid) / static_cast<double>(state.iterations());
}

void BM_IsValidBatch(benchmark::State& state, const std::string& backend) {
  const auto& c = checker(backend);
  const auto& qs = mixed_states();
  for (auto _ : state) benchmark::DoNotOptimize(c.is_valid_batch(qs));
  // Per-state time: items_per_second is states per second.
  state.SetItemsProcessed(state.iterations() * qs.rows());
}

void BM_CheckMotion_1rad_Free_0p01(benchmark::State& state, const std::string& backend) {
  const auto& c = checker(backend);
  const auto& segments = free_segments();
  std::size_t i = 0;
  for (auto _ : state) {
    const bool ok = c.check_motion(segments[i].first, segments[i].second, 0.01);
    benchmark::DoNotOptimize(ok);
    i = (i + 1) % segments.size();
  }
  state.counters["states_per_call"] = simpnet::segment_steps(1.0, 0.01) + 1;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  for (const std::string backend : {"spheres", "cover", "fcl"}) {
    benchmark::RegisterBenchmark(("IsValid/" + backend).c_str(), BM_IsValid, backend)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("IsValidBatch1024/" + backend).c_str(), BM_IsValidBatch, backend)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("CheckMotion_1rad_Free_0p01/" + backend).c_str(), BM_CheckMotion_1rad_Free_0p01, backend)->Unit(benchmark::kMicrosecond);
  }
  benchmark::AddCustomContext("workspace", "complex (SPEC.md section 2, unseen table layout)");
  benchmark::AddCustomContext("free_segments", std::to_string(free_segments().size()));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
