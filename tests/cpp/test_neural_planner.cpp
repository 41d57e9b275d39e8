// The neural planner (SPEC.md section 5) with C++ samplers whose behaviour is known: a step
// toward the target, a detour-finding local sampler, samplers that fail (NaN, throw, slow),
// plus node features and the shared path operations.
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/motion.h>
#include <simpnet/neural_planner.h>
#include <simpnet/node_features.h>
#include <simpnet/path_ops.h>
#include <simpnet/robot.h>
#include <simpnet/sampler.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <random>
#include <string>
#include <thread>

#include "complex_workspace.h"
#include "test_support.h"

namespace simpnet {
namespace {

using namespace simpnet::test;

/// A 0.12 x 0.12 x 0.5 m pillar that the wrist hits when the arm pans from -1 to +1 through 0;
/// lifting the shoulder by 0.1 rad clears it.
Scene pillar_scene() {
  Scene scene;
  scene.add_box({-0.62, -0.13, 0.25}, {0.12, 0.12, 0.5});
  return scene;
}

/// The table slabs and the four table objects (the simple family, the authors' unseen layout).
Scene simple_workspace() {
  Scene scene;
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& b = bench::kComplexBoxes[i];
    scene.add_box({b[0], b[1], b[2]}, {b[3], b[4], b[5]});
  }
  return scene;
}

Config from_floats(const float* v, int dof) {
  Config q(dof);
  for (int j = 0; j < dof; ++j) q[j] = v[j];
  return q;
}

/// Moves a fixed fraction of the way toward the target (capped at `max_step` rad).
class StepTowardSampler : public Sampler {
 public:
  explicit StepTowardSampler(double fraction = 0.5, double max_step = 10.0,
                             FeatureKind kind = FeatureKind::Full)
      : fraction_(fraction), max_step_(max_step), kind_(kind) {}
  FeatureKind feature_kind() const override { return kind_; }
  void propose(const SamplerQuery& q, float* out) override {
    ++calls;
    for (int b = 0; b < q.batch; ++b) {
      const Config from = from_floats(q.q + b * q.dof, q.dof);
      const Config to = from_floats(q.q_target + b * q.dof, q.dof);
      Config d = to - from;
      double t = fraction_;
      if (d.norm() * t > max_step_) t = max_step_ / d.norm();
      const Config next = from + t * d;
      for (int j = 0; j < q.dof; ++j) out[b * q.dof + j] = static_cast<float>(next[j]);
    }
  }
  std::atomic<int> calls{0};

 private:
  double fraction_, max_step_;
  FeatureKind kind_;
};

/// A local sampler: steps `step` rad toward the target when that motion is free, else the free
/// random step (seeded by the query) that ends nearest the target.
class DetourSampler : public Sampler {
 public:
  /// `clear`: candidates must be clear of the sphere cover (check_motion_conservative).
  DetourSampler(const CollisionChecker& checker, double step = 0.3, bool clear = false)
      : checker_(checker), step_(step), clear_(clear) {}
  FeatureKind feature_kind() const override { return FeatureKind::Relaxed; }
  void propose(const SamplerQuery& q, float* out) override {
    std::mt19937_64 rng(q.seed);
    std::normal_distribution<double> normal;
    for (int b = 0; b < q.batch; ++b) {
      const Config from = from_floats(q.q + b * q.dof, q.dof);
      const Config to = from_floats(q.q_target + b * q.dof, q.dof);
      Config best = from + std::min(1.0, step_ / std::max(1e-9, distance(from, to))) * (to - from);
      if (!free(from, best)) {
        double best_distance = std::numeric_limits<double>::infinity();
        for (int trial = 0; trial < 60; ++trial) {
          Config dir(q.dof);
          for (int j = 0; j < q.dof; ++j) dir[j] = normal(rng);
          const Config cand = from + step_ * dir.normalized();
          if (!free(from, cand)) continue;
          const double dd = distance(cand, to);
          if (dd < best_distance) best_distance = dd, best = cand;
        }
      }
      for (int j = 0; j < q.dof; ++j) out[b * q.dof + j] = static_cast<float>(best[j]);
    }
  }

 private:
  bool free(const Config& a, const Config& b) const {
    return clear_ ? checker_.check_motion_conservative(a, b, 0.05) : checker_.check_motion(a, b, 0.05);
  }
  const CollisionChecker& checker_;
  double step_;
  bool clear_;
};

/// Answers its first call with a fixed state (a jump that crosses the pillar), then delegates.
class JumpThenSampler : public Sampler {
 public:
  JumpThenSampler(Config jump, Sampler& then) : jump_(std::move(jump)), then_(then) {}
  FeatureKind feature_kind() const override { return then_.feature_kind(); }
  void propose(const SamplerQuery& q, float* out) override {
    if (!jumped_.exchange(true)) {
      for (int b = 0; b < q.batch; ++b)
        for (int j = 0; j < q.dof; ++j) out[b * q.dof + j] = static_cast<float>(jump_[j]);
      return;
    }
    then_.propose(q, out);
  }

 private:
  Config jump_;
  Sampler& then_;
  std::atomic<bool> jumped_{false};
};

class NanSampler : public Sampler {
 public:
  FeatureKind feature_kind() const override { return FeatureKind::None; }
  void propose(const SamplerQuery& q, float* out) override {
    for (int i = 0; i < q.batch * q.dof; ++i) out[i] = std::numeric_limits<float>::quiet_NaN();
  }
};

class ThrowingSampler : public Sampler {
 public:
  FeatureKind feature_kind() const override { return FeatureKind::None; }
  void propose(const SamplerQuery&, float*) override { throw std::runtime_error("model exploded"); }
};

/// Interrupted after `good` calls (what the Python backend does on KeyboardInterrupt).
class InterruptingSampler : public StepTowardSampler {
 public:
  explicit InterruptingSampler(int good) : good_(good) {}
  void propose(const SamplerQuery& q, float* out) override {
    if (calls_++ >= good_) throw PlanInterrupted("interrupted by the test");
    StepTowardSampler::propose(q, out);
  }

 private:
  int good_, calls_ = 0;
};

/// Random garbage in [-pi, pi] (never joins anything on purpose), optionally slow.
class GarbageSampler : public Sampler {
 public:
  explicit GarbageSampler(double delay_s = 0.0) : delay_s_(delay_s) {}
  FeatureKind feature_kind() const override { return FeatureKind::None; }
  void propose(const SamplerQuery& q, float* out) override {
    if (delay_s_ > 0) std::this_thread::sleep_for(std::chrono::duration<double>(delay_s_));
    std::mt19937_64 rng(q.seed);
    std::uniform_real_distribution<float> u(-3.14f, 3.14f);
    for (int i = 0; i < q.batch * q.dof; ++i) out[i] = u(rng);
  }

 private:
  double delay_s_;
};

/// Delegates its first `calls` calls to `first`, the rest to `then`.
class SwitchingSampler : public Sampler {
 public:
  SwitchingSampler(int calls, Sampler& first, Sampler& then) : calls_(calls), first_(first), then_(then) {}
  FeatureKind feature_kind() const override { return then_.feature_kind(); }
  void propose(const SamplerQuery& q, float* out) override {
    (made_++ < calls_ ? first_ : then_).propose(q, out);
  }

 private:
  int calls_, made_ = 0;
  Sampler& first_;
  Sampler& then_;
};

NeuralPlannerOptions no_direct() {
  NeuralPlannerOptions o;
  o.try_direct = false;
  o.seed = 7;
  return o;
}

/// The hybrid with short searches: the fallback tests' settings.
NeuralPlannerOptions hybrid() {
  NeuralPlannerOptions o = no_direct();
  o.max_steps = 20;
  o.fallback = true;
  return o;
}

/// arm(-1) -> arm(1) past the pillar with a fresh sampler that jumps to arm(0.6) first, then
/// proposes as `then` does (which, stepping straight, cannot go around the pillar).
PlanResult around_pillar(const CollisionChecker& checker, Sampler& then, const NeuralPlannerOptions& o) {
  JumpThenSampler sampler(arm(0.6), then);
  return plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
}

// ---------------------------------------------------------------- node features

TEST(NeuralFeatures, FullMatchesKinematicsAndFormula) {
  const Robot& robot = ur5e();
  Config q(6), g(6);
  q << 0.3, -1.1, 0.9, -0.2, 1.4, -2.0;
  g << -0.5, -0.4, 1.7, 0.6, -1.0, 2.5;
  std::vector<float> f(6 * kFullFeatures);
  node_features(robot, FeatureKind::Full, q.data(), g.data(), f.data());
  const RowMatrix x = robot.joint_positions(q), xg = robot.joint_positions(g);
  for (int i = 0; i < 6; ++i) {
    const float* n = f.data() + i * kFullFeatures;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(n[k], x(i, k), 1e-6);
      EXPECT_NEAR(n[3 + k], xg(i, k), 1e-6);
      EXPECT_NEAR(n[6 + k], std::abs(xg(i, k) - x(i, k)), 1e-6);
    }
    EXPECT_NEAR(n[9], (xg.row(i) - x.row(i)).norm(), 1e-6);
    EXPECT_NEAR(n[10], std::sin(q[i]), 1e-6);
    EXPECT_NEAR(n[11], std::cos(q[i]), 1e-6);
    EXPECT_NEAR(n[12], std::sin(g[i]), 1e-6);
    EXPECT_NEAR(n[13], std::cos(g[i]), 1e-6);
    EXPECT_NEAR(n[14], std::abs(std::sin(g[i]) - std::sin(q[i])), 1e-6);
    EXPECT_NEAR(n[15], std::abs(std::cos(g[i]) - std::cos(q[i])), 1e-6);
  }
  std::vector<float> relaxed(6 * kRelaxedFeatures);
  node_features(robot, FeatureKind::Relaxed, q.data(), g.data(), relaxed.data());
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 6; ++k) EXPECT_EQ(relaxed[i * 6 + k], f[i * 16 + 10 + k]);
}

TEST(NeuralFeatures, KindNamesAndCounts) {
  EXPECT_EQ(feature_count(FeatureKind::Full), 16);
  EXPECT_EQ(feature_count(FeatureKind::Relaxed), 6);
  EXPECT_EQ(feature_count(FeatureKind::None), 0);
  for (FeatureKind k : {FeatureKind::Full, FeatureKind::Relaxed, FeatureKind::None})
    EXPECT_EQ(parse_feature_kind(to_string(k)), k);
  EXPECT_THROW(parse_feature_kind("fk"), std::invalid_argument);
}

// ---------------------------------------------------------------- path operations

TEST(NeuralPathOps, ContractionNeverLengthensNorBreaksAPath) {
  const Robot& robot = ur5e();
  const CollisionChecker checker(robot, simple_workspace());
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.3);
  int valid_paths = 0;
  for (int trial = 0; trial < 30; ++trial) {
    // A wiggly path around a straight line between two valid states.
    Config a = arm(-0.4 + 0.02 * trial), b = arm(0.5 - 0.01 * trial, -1.5);
    std::vector<Config> path{a};
    for (int k = 1; k < 8; ++k) {
      Config q = a + (b - a) * (k / 8.0);
      for (int j = 0; j < 6; ++j) q[j] += noise(rng);
      path.push_back(q);
    }
    path.push_back(b);
    const Path before = to_path(path);
    const bool was_valid = checker.check_path(before, 0.05);
    valid_paths += was_valid;
    const Path after = contract_path(checker, before, 0.05);
    EXPECT_LE(path_length(after), path_length(before) + 1e-9);
    EXPECT_LE(path_cost(after), path_cost(before) + 1e-9);
    EXPECT_EQ(after.row(0), before.row(0));
    EXPECT_EQ(after.row(after.rows() - 1), before.row(before.rows() - 1));
    if (was_valid) {
      EXPECT_TRUE(checker.check_path(after, 0.05));
    }
    // A subsequence of the input.
    Eigen::Index k = 0;
    for (Eigen::Index i = 0; i < after.rows(); ++i) {
      while (k < before.rows() && before.row(k) != after.row(i)) ++k;
      ASSERT_LT(k, before.rows());
    }
  }
  EXPECT_GT(valid_paths, 0);
  EXPECT_LT(valid_paths, 30);
}

TEST(NeuralPathOps, ContractionShortcutsAFreeDetour) {
  const CollisionChecker checker(ur5e(), Scene());
  const Path path = to_path({arm(-1.0), arm(0.0, -1.6), arm(0.5), arm(1.0)});
  const Path out = contract_path(checker, path, 0.05);
  EXPECT_EQ(out.rows(), 2);
}

TEST(NeuralPathOps, CornerCuttingShortensADetourAndChecksWhatItAdds) {
  // arm(-1) -> arm(1) collides with the pillar; the detour over it through a shoulder raised to
  // -1.36 does not. A cut at t passes the pillar at lift -1.36 + 0.16 t: at t = 1/2 (-1.28) the
  // wrist clears the pillar but not by the sphere cover's margin, at t = 1/4 (-1.32) the cover
  // clears it too. The cut takes the largest t the cover clears (check_motion_conservative).
  const CollisionChecker checker(ur5e(), pillar_scene());
  const Config a = arm(-1.0), v = arm(0.0, -1.36), b = arm(1.0);
  auto at = [&](double t, const Config& end) -> Config { return v + t * (end - v); };
  ASSERT_FALSE(checker.check_motion(a, b, 0.05));
  ASSERT_TRUE(checker.check_path(to_path({a, v, b}), 0.002));
  ASSERT_TRUE(checker.check_motion(at(0.5, a), at(0.5, b), 0.002));
  ASSERT_FALSE(checker.check_motion_conservative(at(0.5, a), at(0.5, b), 0.01));
  ASSERT_TRUE(checker.check_motion_conservative(at(0.25, a), at(0.25, b), 0.002));
  std::vector<bool> added;
  const std::vector<Config> cut = cut_corners(checker, {a, v, b}, 0.01, 3, 0.002, &added);
  ASSERT_EQ(cut.size(), 4u);
  EXPECT_EQ(added, (std::vector<bool>{false, true, false}));
  EXPECT_EQ(cut.front(), a);
  EXPECT_EQ(cut.back(), b);
  EXPECT_TRUE(cut[1].isApprox(at(0.25, a), 1e-12));
  EXPECT_TRUE(cut[2].isApprox(at(0.25, b), 1e-12));
  // The cut saves t of the corner's excess over the straight segment (similar triangles).
  const double before = path_cost(to_path({a, v, b}));
  EXPECT_NEAR(before - path_cost(to_path(cut)), 0.25 * (before - (b - a).norm()), 1e-12);
  EXPECT_TRUE(checker.check_path(to_path(cut), 0.01));
  // One halving tries t = 1/2 alone, which touches the cover: the corner stays.
  EXPECT_EQ(cut_corners(checker, {a, v, b}, 0.01, 1), (std::vector<Config>{a, v, b}));
  // Through -1.32 the cut at 1/2 collides and those at 1/4 and 1/8 are free but touch the cover:
  // the corner stays.
  const Config low = arm(0.0, -1.32);
  ASSERT_FALSE(checker.check_motion(low + 0.5 * (a - low), low + 0.5 * (b - low), 0.01));
  ASSERT_TRUE(checker.check_motion(low + 0.25 * (a - low), low + 0.25 * (b - low), 0.002));
  EXPECT_EQ(cut_corners(checker, {a, low, b}, 0.01, 3, 0.002).size(), 3u);
  // Two states: nothing to cut.
  EXPECT_EQ(cut_corners(checker, std::vector<Config>{a, b}, 0.05, 3).size(), 2u);
}

TEST(NeuralPathOps, CornerCuttingNeverLengthensNorAddsAnUncheckedSegment) {
  const CollisionChecker checker(ur5e(), bench::complex_workspace());
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.3);
  int cut_some = 0;
  for (int trial = 0; trial < 40; ++trial) {
    Config q0 = random_config(rng, ur5e());
    while (!checker.is_valid(q0)) q0 = random_config(rng, ur5e());
    std::vector<Config> path{q0};
    for (int k = 0; k < 4; ++k) {
      Config q = path.back();
      for (int j = 0; j < 6; ++j) q[j] += noise(rng);
      if (checker.check_motion(path.back(), q, 0.02)) path.push_back(q);
    }
    if (path.size() < 3) continue;
    std::vector<bool> added;
    const std::vector<Config> out = cut_corners(checker, path, 0.02, 3, 0.005, &added);
    ASSERT_EQ(added.size(), out.size() - 1);
    EXPECT_EQ(out.front(), path.front());
    EXPECT_EQ(out.back(), path.back());
    EXPECT_LE(path_cost(to_path(out)), path_cost(to_path(path)) + 1e-9);
    for (std::size_t i = 0; i + 1 < out.size(); ++i)
      if (added[i]) {
        EXPECT_TRUE(checker.check_motion_conservative(out[i], out[i + 1], 0.02));
        EXPECT_TRUE(checker.check_motion_conservative(out[i], out[i + 1], 0.005));
        EXPECT_TRUE(checker.check_motion(out[i], out[i + 1], 0.005));
      }
    cut_some += out.size() > path.size();
  }
  EXPECT_GT(cut_some, 5);
}

TEST(NeuralPathOps, CornerCuttingRejectsBadHalvings) {
  const CollisionChecker checker(ur5e(), Scene());
  const std::vector<Config> path{arm(-1.0), arm(0.0, -1.7), arm(1.0)};
  for (int bad : {0, -1, 17})
    EXPECT_THROW(
        {
          try {
            cut_corners(checker, path, 0.05, bad);
          } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("halvings: expected an integer in [1, 16]"), std::string::npos);
            throw;
          }
        },
        std::invalid_argument);
}

TEST(NeuralPathOps, DropInvalidStatesKeepsEnds) {
  const CollisionChecker checker(ur5e(), pillar_scene());
  const std::vector<Config> path{arm(-1.0), arm(0.0), arm(0.5), arm(0.0), arm(1.0)};
  ASSERT_FALSE(checker.is_valid(arm(0.0)));
  const std::vector<Config> out = drop_invalid_states(checker, path);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[1], arm(0.5));
  EXPECT_EQ(out.back(), arm(1.0));
}

// ---------------------------------------------------------------- planner

TEST(NeuralPlanner, StepTowardSolvesOpenProblems) {
  const CollisionChecker checker(ur5e(), simple_workspace());
  StepTowardSampler sampler(0.5);
  const std::vector<std::pair<Config, Config>> problems{
      {arm(-1.0), arm(1.0, -1.5)}, {arm(-0.6, -1.4), arm(0.3, -1.0)}, {arm(2.0, -1.5), arm(2.8, -1.3)}};
  for (const auto& [start, goal] : problems) {
    ASSERT_TRUE(checker.is_valid(start));
    ASSERT_TRUE(checker.is_valid(goal));
    const PlanResult r = plan_neural(checker, start, goal, sampler, no_direct());
    ASSERT_EQ(r.status, PlanStatus::Solved);
    EXPECT_TRUE(checker.check_path(r.path, 0.05));
    EXPECT_EQ(Config(r.path.row(0).transpose()), start);
    EXPECT_EQ(Config(r.path.row(r.path.rows() - 1).transpose()), goal);
    EXPECT_GE(r.stats.at("steps"), 1);
    EXPECT_EQ(r.stats.at("network_calls"), r.stats.at("steps"));
    EXPECT_EQ(r.stats.at("direct"), 0);
    EXPECT_EQ(r.stats.at("sampler_error"), 0);
    EXPECT_NEAR(r.cost, path_cost(r.path), 1e-12);
    EXPECT_GT(r.stats.at("collision_checks"), 0);
  }
}

TEST(NeuralPlanner, DirectSegmentNeedsNoNetwork) {
  const CollisionChecker checker(ur5e(), Scene());
  StepTowardSampler sampler;
  NeuralPlannerOptions o;
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
  ASSERT_TRUE(r.success());
  EXPECT_EQ(r.path.rows(), 2);
  EXPECT_EQ(r.stats.at("direct"), 1);
  EXPECT_EQ(r.stats.at("network_calls"), 0);
  EXPECT_EQ(sampler.calls.load(), 0);
}

TEST(NeuralPlanner, ReplanningRepairsASegmentThroughABox) {
  const CollisionChecker checker(ur5e(), pillar_scene());
  ASSERT_FALSE(checker.check_motion(arm(-1.0), arm(1.0), 0.05));
  // The first proposal jumps across the pillar (start -> jump collides, jump -> goal is free),
  // so the first path's first segment crosses the box; the detour sampler repairs it.
  ASSERT_FALSE(checker.check_motion(arm(-1.0), arm(0.6), 0.05));
  ASSERT_TRUE(checker.check_motion(arm(0.6), arm(1.0), 0.05));
  DetourSampler detour(checker);
  JumpThenSampler sampler(arm(0.6), detour);
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), sampler, no_direct());
  ASSERT_EQ(r.status, PlanStatus::Solved) << to_string(r.status);
  EXPECT_GE(r.stats.at("replans"), 1);
  EXPECT_TRUE(checker.check_path(r.path, 0.05));
  EXPECT_EQ(r.stats.at("fallback_used"), 0);
  EXPECT_EQ(r.stats.at("rejected_steps"), 0);  // the paper's lazy search keeps the jump
}

TEST(NeuralPlanner, CheckedStepsDropAJumpThroughABoxInsteadOfReplanning) {
  // The same jump across the pillar with checked_steps: the jump's segment from the start
  // collides, so it never joins the chain; the detour sampler's steps are free, so the first
  // search's path passes the full check with no replanning round.
  const CollisionChecker checker(ur5e(), pillar_scene());
  DetourSampler detour(checker);
  JumpThenSampler sampler(arm(0.6), detour);
  NeuralPlannerOptions o = no_direct();
  o.checked_steps = true;
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
  ASSERT_EQ(r.status, PlanStatus::Solved) << to_string(r.status);
  EXPECT_EQ(r.stats.at("rejected_steps"), 1);
  EXPECT_EQ(r.stats.at("replans"), 0);
  EXPECT_TRUE(checker.check_path(r.path, 0.05));
  for (Eigen::Index i = 0; i < r.path.rows(); ++i) EXPECT_FALSE(Config(r.path.row(i).transpose()).isApprox(arm(0.6)));
}

TEST(NeuralPlanner, CheckedStepsRejectEveryStepOfASamplerThatOnlyCrossesTheBox) {
  // A sampler that always answers the jump: the lazy search joins it at once and spends its
  // rounds on the crossing; the checked one rejects every step and ends the search exhausted.
  const CollisionChecker checker(ur5e(), pillar_scene());
  NeuralPlannerOptions o = no_direct();
  o.max_steps = 12;
  o.checked_steps = true;
  struct Always : Sampler {
    FeatureKind feature_kind() const override { return FeatureKind::Relaxed; }
    void propose(const SamplerQuery& q, float* out) override {
      for (int b = 0; b < q.batch; ++b)
        for (int j = 0; j < q.dof; ++j) out[b * q.dof + j] = static_cast<float>(arm(0.6)[j]);
    }
  } always;
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), always, o);
  EXPECT_EQ(r.status, PlanStatus::Failed);
  EXPECT_EQ(r.stats.at("steps"), 12);
  // The goal side's proposals (arm(0.6), from arm(1.0) and then from itself) are free and join
  // its chain; every one from the start side crosses the pillar.
  EXPECT_EQ(r.stats.at("rejected_steps"), 6);
  EXPECT_EQ(r.stats.at("replans"), 0);
}

/// The pillar repair below (paper mode, seeded: the same plan for the same options): a jump to
/// arm(0.6), whose first segment crosses the pillar, then a detour clear of the sphere cover, so
/// that its corners can be cut and shortcut.
PlanResult plan_clear_detour(const CollisionChecker& checker, const NeuralPlannerOptions& o) {
  DetourSampler detour(checker, 0.3, /*clear=*/true);
  JumpThenSampler sampler(arm(0.6), detour);
  return plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
}

/// `shorter` keeps `plain`'s ends and passes the plan's checks (0.05 rad, and `verify` when set).
void expect_same_ends_and_checks(const CollisionChecker& checker, const PlanResult& shorter,
                                 const PlanResult& plain, double verify) {
  EXPECT_TRUE(checker.check_path(shorter.path, 0.05));
  if (verify > 0) {
    EXPECT_TRUE(checker.check_path(shorter.path, verify));
  }
  EXPECT_EQ(shorter.path.row(0), plain.path.row(0));
  EXPECT_EQ(shorter.path.row(shorter.path.rows() - 1), plain.path.row(plain.path.rows() - 1));
}

/// validate() rejects each of `values` of an integer option with an error containing `message`.
void expect_rejected(int NeuralPlannerOptions::*field, std::initializer_list<int> values, const std::string& message) {
  for (int bad : values) {
    NeuralPlannerOptions o;
    o.*field = bad;
    try {
      validate(o);
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

TEST(NeuralPlanner, CornerCutsShortenTheSamePlanAndKeepItsChecks) {
  // The repair above (paper mode, seeded: the same plan every time) with and without corner
  // cutting: the same path before the cut, so the cut one is shorter and passes both checks. (The
  // detour keeps clear of the sphere cover, so that some of its corners can be cut.)
  const CollisionChecker checker(ur5e(), pillar_scene());
  auto plan = [&](int corner_cuts, double verify) {
    NeuralPlannerOptions o = no_direct();
    o.corner_cuts = corner_cuts;
    o.verify_resolution = verify;
    return plan_clear_detour(checker, o);
  };
  for (double verify : {0.0, 0.01}) {
    const PlanResult plain = plan(0, verify), cut = plan(3, verify);
    ASSERT_EQ(plain.status, PlanStatus::Solved);
    ASSERT_EQ(cut.status, PlanStatus::Solved);
    ASSERT_GT(plain.path.rows(), 2);
    EXPECT_EQ(plain.stats.at("corner_cut"), 0);
    EXPECT_EQ(cut.stats.at("corner_cut"), 1);
    EXPECT_GT(cut.stats.at("cut_time"), 0);
    EXPECT_GT(cut.path.rows(), plain.path.rows());
    EXPECT_LT(cut.cost, plain.cost - 1e-6);
    expect_same_ends_and_checks(checker, cut, plain, verify);
  }
  // Out of range: an error naming the option.
  expect_rejected(&NeuralPlannerOptions::corner_cuts, {-1, 17}, "corner_cuts: expected an integer in [0, 16]");
}

TEST(NeuralPlanner, ShortcutRoundsShortenTheSamePlanAndKeepItsChecks) {
  // The corner-cutting test's repair with and without shortcutting: the same plan up to the
  // shortcut (seeded), so the shortcut one is never longer and passes both checks; on this
  // 3-state path a round is 3 random tries, so some seeds find no shortcut and some do.
  const CollisionChecker checker(ur5e(), pillar_scene());
  auto plan = [&](int rounds, double verify, unsigned seed) {
    NeuralPlannerOptions o = no_direct();
    o.shortcut_rounds = rounds;
    o.verify_resolution = verify;
    o.seed = seed;
    return plan_clear_detour(checker, o);
  };
  for (double verify : {0.0, 0.01}) {
    int shortened = 0;
    for (unsigned seed = 1; seed <= 12; ++seed) {
      const PlanResult plain = plan(0, verify, seed), short_ = plan(5, verify, seed);
      ASSERT_EQ(plain.status, PlanStatus::Solved);
      ASSERT_EQ(short_.status, PlanStatus::Solved);
      ASSERT_GT(plain.path.rows(), 2);
      EXPECT_EQ(plain.stats.at("shortcut"), 0);
      EXPECT_EQ(plain.stats.at("shortcut_time"), 0);
      EXPECT_GT(short_.stats.at("shortcut_time"), 0);
      if (short_.stats.at("shortcut") == 1) {
        ++shortened;
        EXPECT_LT(short_.cost, plain.cost - 1e-6);
      } else {
        EXPECT_EQ(short_.path, plain.path);
      }
      expect_same_ends_and_checks(checker, short_, plain, verify);
    }
    EXPECT_GT(shortened, 0) << verify;
  }
  expect_rejected(&NeuralPlannerOptions::shortcut_rounds, {-1, 65}, "shortcut_rounds: expected an integer in [0, 64]");
}

TEST(NeuralPlanner, ReplanningGivesUpCleanlyWithoutFallback) {
  const CollisionChecker checker(ur5e(), pillar_scene());
  StepTowardSampler straight(0.5);  // cannot go around the pillar
  JumpThenSampler sampler(arm(0.6), straight);
  NeuralPlannerOptions o = no_direct();
  o.max_steps = 20;
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
  EXPECT_EQ(r.status, PlanStatus::Failed);
  EXPECT_EQ(r.stats.at("replans"), 5);
  EXPECT_EQ(r.path.rows(), 0);
}

TEST(NeuralPlanner, AnytimeRunsOutTheClockInsteadOfFailing) {
  // The sampler that cannot go around the pillar: paper mode fails after its 5 rounds, anytime
  // restarts (alternately from the partial path and from scratch) until the limit.
  const CollisionChecker checker(ur5e(), pillar_scene());
  StepTowardSampler straight(0.5);
  NeuralPlannerOptions o = no_direct();
  o.max_steps = 20;
  o.time_limit = 0.3;
  const PlanResult paper = around_pillar(checker, straight, o);
  EXPECT_EQ(paper.status, PlanStatus::Failed);
  EXPECT_EQ(paper.stats.at("restarts"), 0);
  o.anytime = true;
  const PlanResult r = around_pillar(checker, straight, o);
  EXPECT_EQ(r.status, PlanStatus::Timeout);
  EXPECT_GE(r.stats.at("restarts"), 2);
  EXPECT_GE(r.stats.at("restarts_from_partial"), 1);
  EXPECT_LT(r.stats.at("restarts_from_partial"), r.stats.at("restarts"));
  EXPECT_GT(r.stats.at("replans"), paper.stats.at("replans"));
  EXPECT_GE(r.planning_time, 0.3);
  EXPECT_LT(r.planning_time, 0.3 + 0.2);
}

TEST(NeuralPlanner, AnytimeRestartSolvesWhatThePaperModeGaveUpOn) {
  // Straight steps for exactly as many calls as paper mode makes, then a sampler that finds
  // the detour: paper mode fails, anytime solves on a restart, and its prefix is the paper run.
  const CollisionChecker checker(ur5e(), pillar_scene());
  StepTowardSampler straight(0.5);
  DetourSampler detour(checker);
  NeuralPlannerOptions o = no_direct();
  o.max_steps = 20;
  const PlanResult paper = around_pillar(checker, straight, o);
  ASSERT_EQ(paper.status, PlanStatus::Failed);
  const int calls = static_cast<int>(paper.stats.at("network_calls"));
  JumpThenSampler jump_then_straight(arm(0.6), straight);
  SwitchingSampler sampler(calls, jump_then_straight, detour);
  o.anytime = true;
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
  ASSERT_EQ(r.status, PlanStatus::Solved) << to_string(r.status);
  EXPECT_GE(r.stats.at("restarts"), 1);
  EXPECT_GT(r.stats.at("network_calls"), calls);
  EXPECT_TRUE(checker.check_path(r.path, o.resolution));
  EXPECT_NEAR(r.cost, path_length(r.path), 1e-12);
}

TEST(NeuralPlanner, AnytimeHybridWaitsFallbackAfterBeforeRRTConnect) {
  // The sampler that cannot go around the pillar: the network's restarts never solve it, so
  // the fallback does, but only once fallback_after of the call has passed.
  const CollisionChecker checker(ur5e(), pillar_scene());
  StepTowardSampler straight(0.5);
  NeuralPlannerOptions o = hybrid();
  o.anytime = true;
  o.time_limit = 5;
  o.fallback_after = 0.1;
  const PlanResult r = around_pillar(checker, straight, o);
  ASSERT_EQ(r.status, PlanStatus::Solved) << to_string(r.status);
  EXPECT_GE(r.stats.at("restarts"), 1);  // pure restarts while it waited
  EXPECT_GE(r.stats.at("fallback_used"), 1);
  EXPECT_GE(r.planning_time, 0.1);
  EXPECT_TRUE(checker.check_path(r.path, o.resolution));
  // From the first episode on (0, the default), the first episode's own fallback solves it.
  o.fallback_after = 0;
  const PlanResult now = around_pillar(checker, straight, o);
  ASSERT_EQ(now.status, PlanStatus::Solved);
  EXPECT_EQ(now.stats.at("restarts"), 0);
  // Past the time limit it never runs: the call is the pure anytime planner's timeout.
  o.time_limit = 0.2;
  o.fallback_after = 10;
  const PlanResult pure = around_pillar(checker, straight, o);
  EXPECT_EQ(pure.status, PlanStatus::Timeout);
  EXPECT_EQ(pure.stats.at("fallback_calls"), 0);
  // Only with anytime (a paper-mode hybrid has no restarts to wait with), and a time >= 0.
  o.anytime = false;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o.anytime = true;
  for (double bad : {-0.1, std::nan(""), std::numeric_limits<double>::infinity()}) {
    o.fallback_after = bad;
    EXPECT_THROW(validate(o), std::invalid_argument) << bad;
  }
}

TEST(NeuralPlanner, AnytimeStopsAtAnInterrupt) {
  const CollisionChecker checker(ur5e(), pillar_scene());
  StepTowardSampler straight(0.5);
  NeuralPlannerOptions o = no_direct();
  o.max_steps = 20;
  o.anytime = true;
  o.time_limit = 60;
  const auto t0 = std::chrono::steady_clock::now();
  InterruptScope scope([&] { return std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(200); });
  JumpThenSampler sampler(arm(0.6), straight);
  EXPECT_THROW(plan_neural(checker, arm(-1.0), arm(1.0), sampler, o), PlanInterrupted);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

TEST(NeuralPlanner, DirectSegmentCostIsItsUnwrappedLength) {
  // The example: base joint -2.48 -> 2.48 travels 4.96 rad (wrapped it scored 1.32).
  const CollisionChecker checker(ur5e(), Scene());
  Config a = arm(-2.48), b = arm(2.48);
  StepTowardSampler sampler;
  const PlanResult r = plan_neural(checker, a, b, sampler, NeuralPlannerOptions{});
  ASSERT_TRUE(r.success());
  EXPECT_EQ(r.stats.at("direct"), 1);
  EXPECT_NEAR(r.cost, 4.96, 1e-12);
}

TEST(NeuralPlanner, FallbackJoinsWhatTheNetworkCannot) {
  const CollisionChecker checker(ur5e(), pillar_scene());
  StepTowardSampler straight(0.5);
  JumpThenSampler sampler(arm(0.6), straight);
  const NeuralPlannerOptions o = hybrid();
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
  ASSERT_EQ(r.status, PlanStatus::Solved);
  EXPECT_GE(r.stats.at("fallback_used"), 1);
  EXPECT_TRUE(checker.check_path(r.path, 0.05));
  // A path RRTConnect helped build is shortened as a whole (simplify_fallback, on by default):
  // shorter than the same plan as joined, which keeps the network's detour through arm(0.6).
  EXPECT_EQ(r.stats.at("simplified"), 1);
  NeuralPlannerOptions as_joined = o;
  as_joined.simplify_fallback = false;
  const PlanResult joined = around_pillar(checker, straight, as_joined);
  ASSERT_EQ(joined.status, PlanStatus::Solved);
  EXPECT_GE(joined.stats.at("fallback_used"), 1);
  EXPECT_EQ(joined.stats.at("simplified"), 0);
  EXPECT_LT(r.cost, joined.cost - 1e-6);
  // Without a single joining step the fallback plans the whole query.
  StepTowardSampler never(0.5);
  const PlanResult whole = plan_neural(checker, arm(-1.0), arm(1.0), never, o);
  ASSERT_EQ(whole.status, PlanStatus::Solved);
  EXPECT_EQ(whole.stats.at("fallback_used"), 1);
}

TEST(NeuralPlanner, FallbackRepairsWhatTheNetworkJoinsThroughObstacles) {
  // A sampler that jumps straight to its target "joins" every pair at once, through the
  // pillar: the search is never exhausted, the replanning rounds never repair it, so only the
  // hybrid's last round (the classical planner on each colliding pair) can.
  const CollisionChecker checker(ur5e(), pillar_scene());
  StepTowardSampler teleport(1.0);
  NeuralPlannerOptions o = no_direct();
  const PlanResult pure = plan_neural(checker, arm(-1.0), arm(1.0), teleport, o);
  EXPECT_EQ(pure.status, PlanStatus::Failed);
  EXPECT_EQ(pure.stats.at("fallback_calls"), 0);
  o.fallback = true;
  const PlanResult hybrid = plan_neural(checker, arm(-1.0), arm(1.0), teleport, o);
  ASSERT_EQ(hybrid.status, PlanStatus::Solved);
  EXPECT_EQ(hybrid.stats.at("replans"), o.replan_attempts);
  EXPECT_GE(hybrid.stats.at("fallback_used"), 1);
  EXPECT_TRUE(checker.check_path(hybrid.path, o.resolution));
  EXPECT_TRUE(hybrid.path.row(0).transpose() == arm(-1.0));
  EXPECT_TRUE(hybrid.path.row(hybrid.path.rows() - 1).transpose() == arm(1.0));
}

/// A 1 cm plate the arm's wrist hits while it pans over about [-0.08, 0.23] rad: a coarse check
/// of the pan -0.75 -> 0.75 (4 states at 0.5 rad) steps over it, a fine one does not.
Scene plate_scene() {
  Scene scene;
  scene.add_box({-0.62, -0.13, 0.25}, {0.3, 0.01, 0.5});
  return scene;
}

TEST(NeuralPlanner, VerifyResolutionHoldsEveryReturnedPathToTheFinerCheck) {
  const CollisionChecker checker(ur5e(), plate_scene());
  const Config a = arm(-0.75), b = arm(0.75);
  ASSERT_TRUE(checker.check_motion(a, b, 0.5));
  ASSERT_FALSE(checker.check_motion(a, b, 0.01));
  NeuralPlannerOptions o;
  o.resolution = 0.5;
  o.replan_resolutions = {0.5};
  o.max_steps = 20;
  StepTowardSampler sampler(0.5);
  // Planned at 0.5 rad alone, the direct segment through the plate counts as solved.
  const PlanResult coarse = plan_neural(checker, a, b, sampler, o);
  ASSERT_TRUE(coarse.success());
  EXPECT_EQ(coarse.stats.at("direct"), 1);
  EXPECT_FALSE(checker.check_path(coarse.path, 0.01));
  // With the finer criterion and no fallback, no path that fails it comes back.
  o.verify_resolution = 0.01;
  const PlanResult pure = plan_neural(checker, a, b, sampler, o);
  EXPECT_EQ(pure.stats.at("direct"), 0);
  if (pure.success()) {
    EXPECT_TRUE(checker.check_path(pure.path, 0.01));
  }
  // The hybrid replans the segments that fail it at the finer resolution, and simplifies at it.
  o.fallback = true;
  o.simplify = true;
  o.seed = 3;
  const PlanResult hybrid = plan_neural(checker, a, b, sampler, o);
  ASSERT_EQ(hybrid.status, PlanStatus::Solved) << to_string(hybrid.status);
  EXPECT_GE(hybrid.stats.at("fallback_used"), 1);
  EXPECT_TRUE(checker.check_path(hybrid.path, 0.01));
  EXPECT_TRUE(hybrid.path.row(0).transpose() == a);
  EXPECT_TRUE(hybrid.path.row(hybrid.path.rows() - 1).transpose() == b);
  // 0 is off; anything else must be a resolution.
  for (double bad : {-0.01, 1e-6, std::nan("")}) {
    o.verify_resolution = bad;
    EXPECT_THROW(validate(o), std::invalid_argument) << bad;
  }
}

TEST(NeuralPlanner, PaperModeHybridEndsWithRRTConnectOnTheWholeQuery) {
  // Segment fallbacks of a nanosecond cannot join anything; the last resort gets the time left
  // of the budget, not fallback_time, and plans start -> goal.
  const CollisionChecker checker(ur5e(), pillar_scene());
  StepTowardSampler straight(0.5);
  JumpThenSampler sampler(arm(0.6), straight);
  NeuralPlannerOptions o = hybrid();
  o.fallback_time = 1e-9;
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
  ASSERT_EQ(r.status, PlanStatus::Solved) << to_string(r.status);
  EXPECT_EQ(r.stats.at("whole_query_fallback"), 1);
  EXPECT_EQ(r.stats.at("simplified"), 0);  // plan_classical's own path, simplified there already
  // One segment RRTConnect cannot join ends the rounds: one segment call, then the whole query.
  EXPECT_EQ(r.stats.at("fallback_calls"), 2);
  EXPECT_EQ(r.stats.at("fallback_used"), 1);
  EXPECT_TRUE(checker.check_path(r.path, o.resolution));
  // The network's own solutions never reach it.
  DetourSampler detour(checker);
  JumpThenSampler solvable(arm(0.6), detour);
  const PlanResult own = plan_neural(checker, arm(-1.0), arm(1.0), solvable, o);
  ASSERT_TRUE(own.success());
  EXPECT_EQ(own.stats.at("whole_query_fallback"), 0);
}

TEST(NeuralPlanner, NonFiniteProposalIsACleanFailure) {
  const CollisionChecker checker(ur5e(), Scene());
  NanSampler sampler;
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), sampler, no_direct());
  const std::string& message = r.message;
  EXPECT_EQ(r.status, PlanStatus::Failed);
  EXPECT_EQ(r.stats.at("sampler_error"), 2);
  EXPECT_NE(message.find("non-finite"), std::string::npos);
}

TEST(NeuralPlanner, ThrowingSamplerIsACleanFailure) {
  const CollisionChecker checker(ur5e(), Scene());
  ThrowingSampler sampler;
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), sampler, no_direct());
  const std::string& message = r.message;
  EXPECT_EQ(r.status, PlanStatus::Failed);
  EXPECT_EQ(r.stats.at("sampler_error"), 1);
  EXPECT_NE(message.find("model exploded"), std::string::npos);
}

TEST(NeuralPlanner, AnInterruptedSamplerEndsTheCallWithTheInterruption) {
  // Not a "failed" plan: the interruption propagates (it is the caller's Ctrl-C), and the
  // checker plans normally afterwards.
  const CollisionChecker checker(ur5e(), pillar_scene());
  for (int good : {0, 2}) {
    InterruptingSampler sampler(good);
    EXPECT_THROW(plan_neural(checker, arm(-1.0), arm(1.0), sampler, no_direct()), PlanInterrupted);
  }
  const CollisionChecker free_space(ur5e(), Scene());
  StepTowardSampler sampler;
  EXPECT_TRUE(plan_neural(free_space, arm(-1.0), arm(1.0), sampler, no_direct()).success());
}

TEST(NeuralPlanner, GarbageSamplerFailsOrSolvesValidly) {
  const CollisionChecker checker(ur5e(), pillar_scene());
  GarbageSampler sampler;
  NeuralPlannerOptions o = no_direct();
  o.max_steps = 30;
  o.time_limit = 2.0;
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
  if (r.success())
    EXPECT_TRUE(checker.check_path(r.path, 0.05));
  else
    EXPECT_TRUE(r.status == PlanStatus::Failed || r.status == PlanStatus::Timeout);
}

TEST(NeuralPlanner, TimeLimitHoldsWithASlowSampler) {
  const CollisionChecker checker(ur5e(), pillar_scene());
  GarbageSampler sampler(0.02);
  NeuralPlannerOptions o = no_direct();
  o.time_limit = 0.1;
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
  EXPECT_EQ(r.status, PlanStatus::Timeout);
  EXPECT_LT(r.planning_time, 0.1 + 0.1);
  EXPECT_GE(r.planning_time, 0.1);
}

TEST(NeuralPlanner, SeededPlansRepeat) {
  const CollisionChecker checker(ur5e(), pillar_scene());
  DetourSampler sampler(checker);
  NeuralPlannerOptions o = no_direct();
  o.seed = 11;
  const PlanResult a = plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
  const PlanResult b = plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
  ASSERT_TRUE(a.success());
  EXPECT_EQ(a.path, b.path);
}

TEST(NeuralPlanner, BatchProposalsCountSamples) {
  const CollisionChecker checker(ur5e(), pillar_scene());
  DetourSampler sampler(checker);
  NeuralPlannerOptions o = no_direct();
  o.proposals = 4;
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0), sampler, o);
  ASSERT_TRUE(r.success());
  EXPECT_EQ(r.stats.at("samples"), 4 * r.stats.at("network_calls"));
  EXPECT_TRUE(checker.check_path(r.path, 0.05));
}

TEST(NeuralPlanner, EndpointsAndMisuse) {
  const CollisionChecker checker(ur5e(), pillar_scene());
  StepTowardSampler sampler;
  EXPECT_EQ(plan_neural(checker, arm(0.0), arm(1.0), sampler).status, PlanStatus::InvalidStart);
  EXPECT_EQ(plan_neural(checker, arm(-1.0), arm(0.0), sampler).status, PlanStatus::InvalidGoal);
  NeuralPlannerOptions bad;
  bad.max_steps = 0;
  EXPECT_THROW(plan_neural(checker, arm(-1.0), arm(1.0), sampler, bad), std::invalid_argument);
  bad = {};
  bad.replan_resolutions = {0.04, -1.0};
  EXPECT_THROW(plan_neural(checker, arm(-1.0), arm(1.0), sampler, bad), std::invalid_argument);
  bad = {};
  bad.obstacles = RowMatrix::Zero(2, 5);
  EXPECT_THROW(plan_neural(checker, arm(-1.0), arm(1.0), sampler, bad), std::invalid_argument);
  bad = {};
  bad.time_limit = 0;
  EXPECT_THROW(plan_neural(checker, arm(-1.0), arm(1.0), sampler, bad), std::invalid_argument);
  EXPECT_THROW(plan_neural(checker, Config::Zero(5), arm(1.0), sampler), std::invalid_argument);
}

TEST(NeuralPlanner, EncoderDropoutReachesTheSampler) {
  struct Recorder : StepTowardSampler {
    int seen = 0, without = 0;
    void propose(const SamplerQuery& q, float* out) override {
      ++seen, without += q.encoder_dropout ? 0 : 1;
      StepTowardSampler::propose(q, out);
    }
  };
  const CollisionChecker checker(ur5e(), pillar_scene());
  for (const bool encoder_dropout : {true, false}) {
    Recorder sampler;
    NeuralPlannerOptions o = no_direct();
    o.encoder_dropout = encoder_dropout;
    EXPECT_EQ(NeuralPlannerOptions{}.encoder_dropout, true);  // the paper's sampler
    plan_neural(checker, arm(-1.0), arm(-0.5), sampler, o);
    ASSERT_GT(sampler.seen, 0);
    EXPECT_EQ(sampler.without, encoder_dropout ? 0 : sampler.seen);
  }
}

TEST(NeuralPlanner, ObstaclesReachTheSamplerPadded) {
  struct Recorder : Sampler {
    int slots = -1, real = -1;
    float first_box[6] = {};
    FeatureKind feature_kind() const override { return FeatureKind::None; }
    int max_obstacles() const override { return 4; }
    void propose(const SamplerQuery& q, float* out) override {
      slots = q.obstacles;
      real = 0;
      for (int i = 0; i < q.obstacles; ++i) real += q.mask[i];
      std::copy_n(q.boxes, 6, first_box);
      std::copy_n(q.q_target, q.dof, out);  // jump to the target
    }
  } sampler;
  const CollisionChecker checker(ur5e(), pillar_scene());
  const PlanResult r = plan_neural(checker, arm(-1.0), arm(-0.5), sampler, no_direct());
  EXPECT_EQ(sampler.slots, 4);
  EXPECT_EQ(sampler.real, 1);
  EXPECT_FLOAT_EQ(sampler.first_box[0], -0.62f);
  EXPECT_FLOAT_EQ(sampler.first_box[5], 0.5f);
  EXPECT_TRUE(r.success());
  NeuralPlannerOptions o = no_direct();
  o.obstacles = RowMatrix::Zero(5, 6);
  EXPECT_THROW(plan_neural(checker, arm(-1.0), arm(-0.5), sampler, o), std::invalid_argument);
}

TEST(NeuralPlanner, ConcurrentPlansShareOneChecker) {
  const CollisionChecker checker(ur5e(), pillar_scene());
  DetourSampler sampler(checker);
  std::vector<PlanResult> results(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      NeuralPlannerOptions o = no_direct();
      o.seed = 100 + t;
      results[t] = plan_neural(checker, arm(-1.0), arm(1.0 - 0.1 * t), sampler, o);
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) {
    ASSERT_TRUE(results[t].success()) << t;
    EXPECT_TRUE(checker.check_path(results[t].path, 0.05));
    EXPECT_EQ(Config(results[t].path.row(results[t].path.rows() - 1).transpose()), arm(1.0 - 0.1 * t));
  }
}

// Cost of one planning step without the network: the step-toward sampler costs ~nothing, so
// (planning_time - sampler_time) / steps is the planner's own per-step work (features, the
// join check). In the complex workspace the heads never join: 300 steps, each with a failing
// join check, which is the hard-query case.
TEST(NeuralPlannerTiming, StepCostWithoutNetwork) {
  const CollisionChecker checker(ur5e(), bench::complex_workspace());
  StepTowardSampler sampler(0.02);  // tiny steps: many of them
  NeuralPlannerOptions o = no_direct();
  double time = 0, sampler_time = 0, steps = 0;
  for (int rep = 0; rep < 5; ++rep) {
    const PlanResult r = plan_neural(checker, arm(-1.0), arm(1.0, -1.5), sampler, o);
    time += r.planning_time;
    sampler_time += r.stats.at("sampler_time");
    steps += r.stats.at("steps");
  }
  ASSERT_GT(steps, 0);
  const double per_step_us = 1e6 * (time - sampler_time) / steps;
  RecordProperty("step_us_without_network", std::to_string(per_step_us));
  std::printf("[ timing ] planning step without the network: %.1f us (%g steps)\n", per_step_us, steps);
}

}  // namespace
}  // namespace simpnet
