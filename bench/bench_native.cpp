// The native sampler engine's call (NativeSampler::propose) per shipped model and batch size,
// dropout on (the planner's sampler), inputs of the SPEC's complex workspace. Counters:
// median_us (median of per-call wall times) and us_per_row (median / batch).
#include <benchmark/benchmark.h>

#include <simpnet/native_sampler.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "complex_workspace.h"

namespace {

void propose(benchmark::State& state, const std::string& name) {
  const auto sampler = simpnet::NativeSampler::load(std::string(SIMPNET_MODELS_DIR) + "/" + name + ".simpnet");
  const int batch = static_cast<int>(state.range(0)), dof = 6;
  const int features = simpnet::feature_count(sampler->feature_kind());
  const int boxes = sampler->max_obstacles() > 0 ? sampler->max_obstacles() : 7;
  std::vector<float> nf(static_cast<std::size_t>(batch) * dof * features, 0.3f), q(batch * dof, 0.1f),
      target(batch * dof, -0.4f), box(static_cast<std::size_t>(batch) * boxes * 6, 0.0f), out(batch * dof);
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(batch) * boxes, 0);
  for (int b = 0; b < batch; ++b)
    for (int i = 0; i < std::min(boxes, 7); ++i) {
      for (int c = 0; c < 6; ++c) box[(b * boxes + i) * 6 + c] = static_cast<float>(simpnet::bench::kComplexBoxes[2 + i][c]);
      mask[b * boxes + i] = 1;
    }
  simpnet::SamplerQuery query;
  query.batch = batch, query.dof = dof, query.features = features, query.obstacles = boxes;
  query.node_features = nf.data(), query.q = q.data(), query.q_target = target.data();
  query.boxes = box.data(), query.mask = mask.data();
  std::vector<double> times;
  times.reserve(1 << 20);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    query.seed = ++seed;
    const auto t0 = std::chrono::steady_clock::now();
    sampler->propose(query, out.data());
    times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(out.data());
  }
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  const double median = times[times.size() / 2];
  state.counters["median_us"] = median;
  state.counters["us_per_row"] = median / batch;
  state.counters["batch"] = batch;
}

void register_all() {
  for (const char* name : {"simpnet", "simpnet-simple", "simpnet-complex", "simpnet-relaxedfk-complex",
                           "mpnet-complex", "kg-planner-complex"})
    benchmark::RegisterBenchmark((std::string("NativeSampler/") + name).c_str(), propose, std::string(name))
        ->Arg(1)->Arg(4)->Arg(16)->Arg(64)->Unit(benchmark::kMicrosecond);
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
