// The neural planner's own costs, without a network: node features, and one planning step
// (features, steering, collision checks, chain bookkeeping) with a trivial C++ sampler on the
// SPEC's complex workspace. The network's cost per backend: bench/bench_sampler.py (Python
// backend) and the libtorch timing test (SIMPNET_WITH_TORCH builds).
#include <benchmark/benchmark.h>

#include <simpnet/simpnet.h>

#include <cmath>

#include "complex_workspace.h"

namespace {

using simpnet::Config;

const simpnet::Robot& robot() {
  static const simpnet::Robot r = simpnet::Robot::ur5e();
  return r;
}

Config arm(double pan, double lift) {
  Config q(6);
  q << pan, lift, 1.2, -1.57, -1.57, 0.0;
  return q;
}

/// Moves each row a fixed 0.02 rad (joint-space L2) toward its target: many cheap steps.
class SmallStepSampler : public simpnet::Sampler {
 public:
  simpnet::FeatureKind feature_kind() const override { return simpnet::FeatureKind::Full; }
  void propose(const simpnet::SamplerQuery& q, float* out) override {
    for (int b = 0; b < q.batch; ++b) {
      double norm = 0;
      for (int j = 0; j < q.dof; ++j) {
        const double d = q.q_target[b * q.dof + j] - q.q[b * q.dof + j];
        norm += d * d;
      }
      norm = std::sqrt(norm);
      const double t = norm > 0.02 ? 0.02 / norm : 1.0;
      for (int j = 0; j < q.dof; ++j)
        out[b * q.dof + j] = static_cast<float>(q.q[b * q.dof + j] +
                                                t * (q.q_target[b * q.dof + j] - q.q[b * q.dof + j]));
    }
  }
};

void BM_NodeFeaturesFull(benchmark::State& state) {
  const Config q = arm(0.3, -1.1), g = arm(-0.8, -1.6);
  float out[6 * simpnet::kFullFeatures];
  for (auto _ : state) {
    simpnet::node_features(robot(), simpnet::FeatureKind::Full, q.data(), g.data(), out);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_NodeFeaturesFull);

void BM_PlanningStepWithoutNetwork(benchmark::State& state) {
  const simpnet::CollisionChecker checker(robot(), simpnet::bench::complex_workspace());
  SmallStepSampler sampler;
  simpnet::NeuralPlannerOptions options;
  options.try_direct = false;
  options.seed = 7;
  options.max_steps = 200;
  options.replan_attempts = 0;
  double steps = 0, planner_seconds = 0;
  for (auto _ : state) {
    const simpnet::PlanResult r = simpnet::plan_neural(checker, arm(-1.0, -1.2), arm(1.0, -1.5), sampler, options);
    steps += r.stats.at("steps");
    planner_seconds += r.planning_time - r.stats.at("sampler_time");
  }
  state.counters["steps"] = benchmark::Counter(steps, benchmark::Counter::kAvgIterations);
  state.counters["us_per_step"] = steps > 0 ? 1e6 * planner_seconds / steps : 0.0;
}
BENCHMARK(BM_PlanningStepWithoutNetwork)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
