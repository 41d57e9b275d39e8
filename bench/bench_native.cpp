// The native sampler engine's call (NativeSampler::propose) per shipped model and batch size,
// dropout on (the planner's sampler), inputs of the SPEC's complex workspace; "/cached-encoder" the
// same call with encoder_dropout false (the encoder's output cached, simpnet.plan's default). Counters:
// median_us (median of per-call wall times) and us_per_row (median / batch). Beside them, the
// engine's linear layer on the models' shapes and the core's float32 FMA peak (GFLOP/s
// counters): the floor the sampler times are measured against (docs/native_format.md).
#include <benchmark/benchmark.h>
#include <immintrin.h>

#include <simpnet/native_sampler.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "complex_workspace.h"
#include "native_kernels.h"

namespace {

void propose(benchmark::State& state, const std::string& name, bool encoder_dropout) {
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
  query.encoder_dropout = encoder_dropout;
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

// native::linear on rows x in -> out, half the inputs zero when `sparse` (a dropout's output).
void linear(benchmark::State& state, int rows, int in, int out, bool sparse) {
  std::vector<float> x(static_cast<std::size_t>(rows) * in), w(static_cast<std::size_t>(in) * out), b(out, 0.1f),
      y(static_cast<std::size_t>(rows) * out);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = sparse && i % 2 ? 0.0f : 0.001f * static_cast<float>(i % 97);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = 0.001f * static_cast<float>(i % 89) - 0.04f;
  for (auto _ : state) {
    simpnet::native::linear(rows, in, out, x.data(), in, w.data(), b.data(), y.data(), out, 1, sparse);
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["dense_gflops"] = benchmark::Counter(2.0 * rows * in * out / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}

// 24 independent AVX-512 FMA chains: one core's float32 peak.
__attribute__((target("avx512f,fma"))) void fma_peak(benchmark::State& state) {
  if (!__builtin_cpu_supports("avx512f")) return state.SkipWithError("no AVX-512F on this CPU");
  __m512 a[24];
  for (int i = 0; i < 24; ++i) a[i] = _mm512_set1_ps(1.0f + 1e-7f * i);
  const __m512 m = _mm512_set1_ps(0.9999999f), c = _mm512_set1_ps(1e-7f);
  constexpr int kSteps = 1000;
  for (auto _ : state) {
    for (int k = 0; k < kSteps; ++k) {
#pragma GCC unroll 24
      for (int i = 0; i < 24; ++i) a[i] = _mm512_fmadd_ps(a[i], m, c);
    }
    benchmark::DoNotOptimize(a);
  }
  state.counters["gflops"] = benchmark::Counter(kSteps * 24.0 * 16 * 2 / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}

// The same with 12 independent AVX2 FMA chains (16 registers): the peak of a core without
// AVX-512, the floor that linear()'s AVX2 tiles are measured against.
__attribute__((target("avx2,fma"))) void fma_peak_avx2(benchmark::State& state) {
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma"))
    return state.SkipWithError("no AVX2 and FMA on this CPU");
  __m256 a[12];
  for (int i = 0; i < 12; ++i) a[i] = _mm256_set1_ps(1.0f + 1e-7f * i);
  const __m256 m = _mm256_set1_ps(0.9999999f), c = _mm256_set1_ps(1e-7f);
  constexpr int kSteps = 1000;
  for (auto _ : state) {
    for (int k = 0; k < kSteps; ++k) {
#pragma GCC unroll 12
      for (int i = 0; i < 12; ++i) a[i] = _mm256_fmadd_ps(a[i], m, c);
    }
    benchmark::DoNotOptimize(a);
  }
  state.counters["gflops"] = benchmark::Counter(kSteps * 12.0 * 8 * 2 / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}

void register_all() {
  benchmark::RegisterBenchmark("FmaPeak/avx512", fma_peak);
  benchmark::RegisterBenchmark("FmaPeak/avx2", fma_peak_avx2);
  struct Shape {
    const char* name;
    int rows, in, out;
    bool sparse;
  };
  for (const Shape& s : {Shape{"encoder_b16_256x256", 16, 256, 256, false}, Shape{"encoder_b16_256x384", 16, 256, 384, false},
                         Shape{"node_b16_96x64x128", 96, 64, 128, false}, Shape{"edge_b16_288x64x64", 288, 64, 64, false},
                         Shape{"encoder_b1_256x256", 1, 256, 256, false}, Shape{"encoder_b1_256x256_dropout", 1, 256, 256, true}})
    benchmark::RegisterBenchmark((std::string("NativeLinear/") + s.name).c_str(), linear, s.rows, s.in, s.out, s.sparse);
  for (const char* name : {"simpnet", "simpnet-simple", "simpnet-complex", "simpnet-relaxedfk-complex",
                           "mpnet-complex", "kg-planner-complex"})
    benchmark::RegisterBenchmark((std::string("NativeSampler/") + name).c_str(), propose, std::string(name), true)
        ->Arg(1)->Arg(4)->Arg(16)->Arg(64)->Unit(benchmark::kMicrosecond);
  for (const char* name : {"simpnet-complex", "mpnet-complex"})
    benchmark::RegisterBenchmark((std::string("NativeSampler/") + name + "/cached-encoder").c_str(), propose,
                                 std::string(name), false)
        ->Arg(1)->Arg(4)->Arg(16)->Unit(benchmark::kMicrosecond);
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
