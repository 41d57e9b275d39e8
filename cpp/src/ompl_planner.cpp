#include "simpnet/ompl_planner.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/Planner.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/samplers/InformedStateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "simpnet/interrupt.h"
#include "simpnet/motion.h"

namespace simpnet {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

using RealState = ob::RealVectorStateSpace::StateType;

std::string joined_names() {
  std::string s;
  for (const auto& name : classical_planner_names()) s += (s.empty() ? "\"" : ", \"") + name + "\"";
  return s;
}

/// One independent 32-bit seed per random stream of a call (splitmix64 of seed and stream).
std::uint_fast32_t stream_seed(unsigned seed, std::uint64_t stream) {
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 32) + stream + 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  // OMPL's RNG treats seed 0 as "pick one": avoid it.
  const auto out = static_cast<std::uint_fast32_t>(z & 0xFFFFFFFFu);
  return out == 0 ? 1 : out;
}

/// Streams of one call: the k-th sampler created gets stream k; the planner and the
/// simplifier have fixed streams of their own, far from the samplers'.
constexpr std::uint64_t kPlannerStream = 1u << 20;
constexpr std::uint64_t kSimplifierStream = (1u << 20) + 1;

/// What the samplers of one call share: the seed, the next stream, the samples drawn.
struct SamplerShared {
  std::optional<unsigned> seed;
  /// Stream 0 went to the sampler of OMPL's default projection (JointSpace has none now); it
  /// stays unused, so a seed gives the plans it gave before.
  std::atomic<std::uint64_t> next_stream{1};
  std::atomic<std::uint64_t> samples{0};
};

/// OMPL's uniform sampler on the joint box, with a per-call seed and a sample counter.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::shared_ptr<SamplerShared> shared)
      : ob::RealVectorStateSampler(space), shared_(std::move(shared)) {
    if (shared_->seed) rng_.setLocalSeed(stream_seed(*shared_->seed, shared_->next_stream++));
  }
  void sampleUniform(ob::State* state) override {
    shared_->samples.fetch_add(1, std::memory_order_relaxed);
    ob::RealVectorStateSampler::sampleUniform(state);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    shared_->samples.fetch_add(1, std::memory_order_relaxed);
    ob::RealVectorStateSampler::sampleUniformNear(state, near, distance);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stddev) override {
    shared_->samples.fetch_add(1, std::memory_order_relaxed);
    ob::RealVectorStateSampler::sampleGaussian(state, mean, stddev);
  }

 private:
  std::shared_ptr<SamplerShared> shared_;
};

/// The robot's joint box. Every sampler OMPL creates on it, through allocStateSampler() or
/// allocDefaultStateSampler() (the informed samplers' base sampler), is a SeededSampler.
class JointSpace : public ob::RealVectorStateSpace {
 public:
  JointSpace(const Robot& robot, std::shared_ptr<SamplerShared> shared)
      : ob::RealVectorStateSpace(static_cast<unsigned>(robot.dof())), shared_(std::move(shared)) {
    ob::RealVectorBounds bounds(static_cast<unsigned>(robot.dof()));
    for (int j = 0; j < robot.dof(); ++j) {
      bounds.setLow(j, robot.lower()[j]);
      bounds.setHigh(j, robot.upper()[j]);
    }
    setBounds(bounds);
  }
  ob::StateSamplerPtr allocDefaultStateSampler() const override {
    return std::make_shared<SeededSampler>(this, shared_);
  }
  /// No default projection: none of the registry's planners reads one (a planner that does,
  /// such as KPIECE, fails its setup with OMPL's "no projection evaluator"). OMPL's default (a
  /// random linear projection, its cell sizes inferred from 100 sampled states) was about 5 % of
  /// an RRTConnect plan's time on the spheres backend, and its 100 samples counted as
  /// RRTConnect iterations (stats, min_iterations, max_iterations).
  void registerProjections() override {}

 private:
  std::shared_ptr<SamplerShared> shared_;
};

/// Direct informed sampling for the path-length objective with one start and one goal state:
/// uniform in the prolate hyperspheroid {x : |x - start| + |x - goal| <= c} intersected with
/// the joint box (Gammell et al., IROS 2014), the same sets OMPL's PathLengthDirectInfSampler
/// draws from. It is ours for two reasons: its generator is seeded per call (OMPL's is private
/// and drawn from the process-wide seed sequence), and OMPL's version runs Eigen code inside
/// libompl whose template instances the dynamic linker may bind to another library's
/// incompatible copies (liborocos-kdl's on Debian: a crash, or every sample at the centre).
/// The arithmetic here is plain loops: no Eigen.
class JointPathLengthSampler : public ob::InformedSampler {
 public:
  JointPathLengthSampler(const ob::ProblemDefinitionPtr& pdef, unsigned max_calls,
                         std::shared_ptr<SamplerShared> shared)
      : ob::InformedSampler(pdef, max_calls), base_(space_->allocDefaultStateSampler()),
        dim_(space_->getDimension()), start_(dim_), goal_(dim_), axis_(dim_), ball_(dim_), x_(dim_) {
    if (shared->seed) rng_.setLocalSeed(stream_seed(*shared->seed, shared->next_stream++));
    space_->copyToReals(start_, pdef->getStartState(0));
    space_->copyToReals(goal_, pdef->getGoal()->as<ob::GoalState>()->getState());
    double sq = 0;
    for (unsigned j = 0; j < dim_; ++j) sq += (goal_[j] - start_[j]) * (goal_[j] - start_[j]);
    focal_distance_ = std::sqrt(sq);
    // Householder reflection H = I - 2 v v^T / (v^T v), v = e1 - a, maps e1 to the focal axis a.
    for (unsigned j = 0; j < dim_; ++j)
      axis_[j] = (j == 0 ? 1.0 : 0.0) - (focal_distance_ > 0 ? (goal_[j] - start_[j]) / focal_distance_ : 0.0);
    double vv = 0;
    for (double v : axis_) vv += v * v;
    axis_norm_sq_ = vv;
  }

  bool sampleUniform(ob::State* state, const ob::Cost& max_cost) override {
    const double c = max_cost.value();
    const bool box = !std::isfinite(c) || phs_measure(c) >= space_->getMeasure();
    for (unsigned i = 0; i < numIters_; ++i) {
      if (box) {
        base_->sampleUniform(state);
        if (!std::isfinite(c) || heuristic(state) <= c) return true;
      } else {
        sample_phs(c, state);
        if (space_->satisfiesBounds(state)) return true;
      }
    }
    return false;
  }

  bool sampleUniform(ob::State* state, const ob::Cost& min_cost, const ob::Cost& max_cost) override {
    for (unsigned i = 0; i < numIters_; ++i)
      if (sampleUniform(state, max_cost) && heuristic(state) >= min_cost.value()) return true;
    return false;
  }

  bool hasInformedMeasure() const override { return true; }
  double getInformedMeasure(const ob::Cost& cost) const override {
    return std::isfinite(cost.value()) ? std::min(space_->getMeasure(), phs_measure(cost.value()))
                                       : space_->getMeasure();
  }

 private:
  /// |x - start| + |x - goal|: the cost of the best path through x, obstacles ignored.
  double heuristic(const ob::State* state) {
    space_->copyToReals(x_, state);
    double a = 0, b = 0;
    for (unsigned j = 0; j < dim_; ++j) {
      a += (x_[j] - start_[j]) * (x_[j] - start_[j]);
      b += (x_[j] - goal_[j]) * (x_[j] - goal_[j]);
    }
    return std::sqrt(a) + std::sqrt(b);
  }

  /// Volume of the hyperspheroid with transverse diameter c: unit-ball volume * prod(radii).
  double phs_measure(double c) const {
    if (c <= focal_distance_) return 0.0;
    const double n = dim_;
    const double ball = std::pow(M_PI, n / 2) / std::tgamma(n / 2 + 1);
    const double conjugate = std::sqrt(c * c - focal_distance_ * focal_distance_) / 2;
    return ball * (c / 2) * std::pow(conjugate, n - 1);
  }

  void sample_phs(double c, ob::State* state) {
    rng_.uniformInBall(1.0, ball_);
    const double conjugate = std::sqrt(std::max(0.0, c * c - focal_distance_ * focal_distance_)) / 2;
    ball_[0] *= c / 2;
    for (unsigned j = 1; j < dim_; ++j) ball_[j] *= conjugate;
    double vy = 0;
    for (unsigned j = 0; j < dim_; ++j) vy += axis_[j] * ball_[j];
    const double scale = axis_norm_sq_ > 1e-24 ? 2 * vy / axis_norm_sq_ : 0.0;
    for (unsigned j = 0; j < dim_; ++j)
      x_[j] = (start_[j] + goal_[j]) / 2 + ball_[j] - scale * axis_[j];
    space_->copyFromReals(state, x_);
  }

  ob::StateSamplerPtr base_;
  unsigned dim_;
  std::vector<double> start_, goal_, axis_, ball_, x_;
  double focal_distance_ = 0, axis_norm_sq_ = 0;
  ompl::RNG rng_;
};

/// Joint-space path length, with JointPathLengthSampler as its informed sampler.
class JointPathLength : public ob::PathLengthOptimizationObjective {
 public:
  JointPathLength(const ob::SpaceInformationPtr& si, std::shared_ptr<SamplerShared> shared)
      : ob::PathLengthOptimizationObjective(si), shared_(std::move(shared)) {}
  ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr& pdef,
                                                   unsigned max_calls) const override {
    return std::make_shared<JointPathLengthSampler>(pdef, max_calls, shared_);
  }

 private:
  std::shared_ptr<SamplerShared> shared_;
};

/// Recent verdicts by the exact bytes of the states asked about: one state, or a motion's two
/// ends. OMPL's PathSimplifier asks the same questions again: the path's two ends once per
/// vertex-reduction pass, and in the path check after each B-spline pass every state and every
/// segment the smoothing has just accepted. A direct-mapped table, allocated once; a verdict it
/// returns is the one the checker gave for the same states (the checker is deterministic).
class VerdictCache {
 public:
  VerdictCache(int dof, int ends) : dof_(dof), ends_(ends), keys_(kSlots * ends * dof), verdicts_(kSlots, kEmpty) {}

  /// 1 valid, 0 not, -1 not known; `b` is read only for a motion (ends 2).
  int find(const double* a, const double* b) const {
    const std::size_t slot = slot_of(a, b);
    if (verdicts_[slot] == kEmpty || !same(slot, a, b)) return -1;
    return verdicts_[slot];
  }
  void store(const double* a, const double* b, bool verdict) {
    const std::size_t slot = slot_of(a, b);
    double* key = &keys_[slot * ends_ * dof_];
    std::copy(a, a + dof_, key);
    if (ends_ == 2) std::copy(b, b + dof_, key + dof_);
    verdicts_[slot] = verdict ? 1 : 0;
  }

 private:
  static constexpr std::size_t kSlots = 512;  // a power of two
  static constexpr signed char kEmpty = -1;
  std::size_t slot_of(const double* a, const double* b) const {
    std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a over the doubles' bits
    for (int e = 0; e < ends_; ++e)
      for (int j = 0; j < dof_; ++j) {
        std::uint64_t bits;
        std::memcpy(&bits, (e == 0 ? a : b) + j, sizeof bits);
        h = (h ^ bits) * 0x100000001b3ULL;
      }
    return static_cast<std::size_t>(h ^ (h >> 32)) & (kSlots - 1);
  }
  bool same(std::size_t slot, const double* a, const double* b) const {
    const double* key = &keys_[slot * ends_ * dof_];
    return std::memcmp(key, a, sizeof(double) * dof_) == 0 &&
           (ends_ == 1 || std::memcmp(key + dof_, b, sizeof(double) * dof_) == 0);
  }
  int dof_, ends_;
  std::vector<double> keys_;
  std::vector<signed char> verdicts_;
};

/// CollisionChecker::is_valid as OMPL's validity checker (thread-safe, as the checker is, unless
/// remembering verdicts: then one thread at a time, as the simplifier runs).
class CheckerValidity : public ob::StateValidityChecker {
 public:
  CheckerValidity(ob::SpaceInformation* si, const CollisionChecker& checker)
      : ob::StateValidityChecker(si), checker_(checker) {}
  bool isValid(const ob::State* state) const override {
    const double* q = state->as<RealState>()->values;
    if (!cache_) return checker_.is_valid(q);
    const int known = cache_->find(q, q);
    if (known >= 0) return known == 1;
    const bool ok = checker_.is_valid(q);
    cache_->store(q, q, ok);
    return ok;
  }
  /// Remember verdicts (a fresh cache) or stop remembering.
  void remember(bool on) {
    if (on) cache_.emplace(checker_.robot().dof(), 1);
    else cache_.reset();
  }

 private:
  const CollisionChecker& checker_;
  mutable std::optional<VerdictCache> cache_;
};

/// CollisionChecker::check_motion as OMPL's local planner: the same joint-space L2 step rule
/// as every other planner, instead of OMPL's longest-valid-segment fraction.
class CheckerMotion : public ob::MotionValidator {
 public:
  CheckerMotion(ob::SpaceInformation* si, const CollisionChecker& checker, double resolution)
      : ob::MotionValidator(si), checker_(checker), resolution_(resolution), dof_(checker.robot().dof()) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const double* a = s1->as<RealState>()->values;
    const double* b = s2->as<RealState>()->values;
    const int known = cache_ ? cache_->find(a, b) : -1;
    const bool ok = known >= 0 ? known == 1 : check(to_config(s1), to_config(s2));
    if (cache_ && known < 0) cache_->store(a, b, ok);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  /// Cover mode (shortcut_path's edits): checkMotion(s1, s2) asks check_motion_conservative at the
  /// resolution and at `fine` too (a finer resolution; 0: none). The last-valid overload (which the
  /// planners use, not the simplifier's routines) stays exact.
  void cover(double fine) {
    cover_ = true;
    verify_ = fine;
  }
  /// Remember verdicts (a fresh cache) or stop remembering; one thread at a time while on.
  void remember(bool on) {
    if (on) cache_.emplace(dof_, 2);
    else cache_.reset();
  }

  /// States of s1 -> s2 in order from s1 (s1 assumed valid, as OMPL's contract says), the same
  /// segment_steps() split; on failure lastValid gets the last valid state and its fraction.
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const double* a = s1->as<RealState>()->values;
    const double* b = s2->as<RealState>()->values;
    double sq = 0;
    for (int j = 0; j < dof_; ++j) sq += (b[j] - a[j]) * (b[j] - a[j]);
    const int n = segment_steps(std::sqrt(sq), resolution_);
    Config q(dof_);
    for (int k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      for (int j = 0; j < dof_; ++j) q[j] = a[j] + t * (b[j] - a[j]);
      // Past the deadline or interrupted: stop, and call the rest invalid (never a false valid).
      if (!checker_.is_valid(q.data()) || (k % kStopPollStates == 0 && stop_requested())) {
        const double t_valid = static_cast<double>(k - 1) / n;
        if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, t_valid, last_valid.first);
        last_valid.second = t_valid;
        ++invalid_;
        return false;
      }
    }
    ++valid_;
    return true;
  }

 private:
  Config to_config(const ob::State* state) const {
    return Eigen::Map<const Config>(state->as<RealState>()->values, dof_);
  }
  bool check(const Config& a, const Config& b) const {
    if (!cover_) return checker_.check_motion(a, b, resolution_);
    return checker_.check_motion_conservative(a, b, resolution_) &&
           (verify_ == 0 || checker_.check_motion_conservative(a, b, verify_));
  }

  const CollisionChecker& checker_;
  double resolution_;
  int dof_;
  bool cover_ = false;
  double verify_ = 0;
  mutable std::optional<VerdictCache> cache_;
};

/// While it lives, the problem's validators remember their verdicts (VerdictCache): the
/// simplifier asks some questions again, and the remembered answers are the checker's, so its
/// path stays the same. Ended on every way out, an exception's included.
class RememberVerdicts {
 public:
  explicit RememberVerdicts(const ob::SpaceInformationPtr& si)
      : validity_(dynamic_cast<CheckerValidity*>(si->getStateValidityChecker().get())),
        motion_(dynamic_cast<CheckerMotion*>(si->getMotionValidator().get())) {
    if (validity_) validity_->remember(true);
    if (motion_) motion_->remember(true);
  }
  ~RememberVerdicts() {
    if (validity_) validity_->remember(false);
    if (motion_) motion_->remember(false);
  }
  RememberVerdicts(const RememberVerdicts&) = delete;
  RememberVerdicts& operator=(const RememberVerdicts&) = delete;

 private:
  CheckerValidity* validity_;
  CheckerMotion* motion_;
};

/// OMPL planners whose own generator (rng_, protected) we seed per call.
template <class Base>
class SeededPlanner : public Base {
 public:
  using Base::Base;
  void seed(std::uint_fast32_t seed) { this->rng_.setLocalSeed(seed); }
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  using og::PathSimplifier::PathSimplifier;
  void seed(std::uint_fast32_t seed) { rng_.setLocalSeed(seed); }
};

ompl::msg::LogLevel log_level_of(std::string name) {
  if (name.empty()) {
    const char* env = std::getenv("SIMPNET_OMPL_LOG");
    name = env ? env : "warn";
  }
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  if (name == "none") return ompl::msg::LOG_NONE;
  if (name == "error") return ompl::msg::LOG_ERROR;
  if (name == "warn" || name == "warning") return ompl::msg::LOG_WARN;
  if (name == "info") return ompl::msg::LOG_INFO;
  if (name == "debug") return ompl::msg::LOG_DEBUG;
  throw std::invalid_argument("log_level: expected one of \"none\", \"error\", \"warn\", \"info\", "
                              "\"debug\" (or empty), got \"" + name + "\"");
}

/// A planner ready to solve, and how to read its iteration count.
struct PlannerHandle {
  ob::PlannerPtr planner;
  std::function<double()> iterations;
};

using PlannerFactory = PlannerHandle (*)(const ClassicalPlannerOptions&, const ob::SpaceInformationPtr&,
                                         const std::shared_ptr<SamplerShared>&,
                                         std::optional<std::uint_fast32_t> seed);

/// One OMPL planner by name: how to build it and what it is.
struct PlannerEntry {
  const char* name;
  bool optimizing;  ///< keeps improving until the budget is spent (path-length objective)
  bool has_range;   ///< takes ClassicalPlannerOptions::range
  PlannerFactory make;
};

/// An RRT-family planner whose generator is seeded per call, with its range.
template <class Planner>
std::shared_ptr<SeededPlanner<Planner>> seeded_rrt(const ClassicalPlannerOptions& options,
                                                   const ob::SpaceInformationPtr& si,
                                                   std::optional<std::uint_fast32_t> seed) {
  auto p = std::make_shared<SeededPlanner<Planner>>(si);
  if (seed) p->seed(*seed);
  if (options.range > 0) p->setRange(options.range);
  return p;
}

template <class Planner>
PlannerHandle make_rrt_star(const ClassicalPlannerOptions& options, const ob::SpaceInformationPtr& si,
                            const std::shared_ptr<SamplerShared>&, std::optional<std::uint_fast32_t> seed) {
  auto p = seeded_rrt<Planner>(options, si, seed);
  og::RRTstar* raw = p.get();
  return {p, [raw] { return static_cast<double>(raw->numIterations()); }};
}

PlannerHandle make_rrt_connect(const ClassicalPlannerOptions& options, const ob::SpaceInformationPtr& si,
                               const std::shared_ptr<SamplerShared>& shared,
                               std::optional<std::uint_fast32_t> seed) {
  auto p = seeded_rrt<og::RRTConnect>(options, si, seed);
  // One uniform sample per loop of RRTConnect: the samples drawn are its iterations.
  return {p, [shared] { return static_cast<double>(shared->samples.load()); }};
}

PlannerHandle make_bit_star(const ClassicalPlannerOptions&, const ob::SpaceInformationPtr& si,
                            const std::shared_ptr<SamplerShared>&, std::optional<std::uint_fast32_t>) {
  // k-nearest BIT* (OMPL 1.5 makes BITstar k-nearest by default and warns unless named so).
  auto p = std::make_shared<og::BITstar>(si, "kBITstar");
  og::BITstar* raw = p.get();
  return {p, [raw] { return static_cast<double>(raw->numIterations()); }};
}

/// The planners plan_classical knows, in classical_planner_names() order: adding one is one row.
const std::vector<PlannerEntry>& planner_table() {
  static const std::vector<PlannerEntry> table = {
      {"rrt-connect", false, true, &make_rrt_connect},
      {"rrt-star", true, true, &make_rrt_star<og::RRTstar>},
      {"informed-rrt-star", true, true, &make_rrt_star<og::InformedRRTstar>},
      {"bit-star", true, false, &make_bit_star},
  };
  return table;
}

/// The entry named `name`; std::invalid_argument listing the names otherwise.
const PlannerEntry& planner_entry(const std::string& name) {
  for (const auto& entry : planner_table())
    if (name == entry.name) return entry;
  throw std::invalid_argument("planner: expected one of " + joined_names() + ", got \"" + name + "\"");
}



/// "motions INTEGER" -> "motions", "best cost REAL" -> "best_cost".
std::string stat_key(const std::string& property) {
  std::string key = property.substr(0, property.rfind(' '));
  for (char& c : key) c = c == ' ' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return key;
}

Path to_path(const og::PathGeometric& geometric, int dof) {
  Path path(static_cast<Eigen::Index>(geometric.getStateCount()), dof);
  for (std::size_t i = 0; i < geometric.getStateCount(); ++i) {
    const double* q = geometric.getState(i)->as<RealState>()->values;
    for (int j = 0; j < dof; ++j) path(static_cast<Eigen::Index>(i), j) = q[j];
  }
  return path;
}

}  // namespace

const std::vector<std::string>& classical_planner_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& entry : planner_table()) out.emplace_back(entry.name);
    return out;
  }();
  return names;
}

void validate(const ClassicalPlannerOptions& options) {
  const PlannerEntry& entry = planner_entry(options.planner);
  check_positive(options.time_limit, "time_limit");
  check_resolution(options.resolution, "resolution");
  if (!(std::isfinite(options.range) && options.range >= 0))
    throw std::invalid_argument("range: expected a finite value >= 0 (0 = OMPL's default), got " +
                                std::to_string(options.range));
  if (!entry.has_range && options.range != 0)
    throw std::invalid_argument("range: " + options.planner + " has no range parameter (expected 0)");
  log_level_of(options.log_level);
}

namespace {

/// The OMPL problem of one call: the joint space with its seeded samplers, the checker as
/// validity checker and motion validator, start and goal, and the objective.
struct Problem {
  std::shared_ptr<SamplerShared> shared = std::make_shared<SamplerShared>();
  std::shared_ptr<JointSpace> space;
  ob::SpaceInformationPtr si;
  ob::ProblemDefinitionPtr pdef;
};

Problem make_problem(const CollisionChecker& checker, const Config& start, const Config& goal,
                     const ClassicalPlannerOptions& options, bool optimizing) {
  Problem p;
  p.shared->seed = options.seed;
  p.space = std::make_shared<JointSpace>(checker.robot(), p.shared);
  p.si = std::make_shared<ob::SpaceInformation>(p.space);
  p.si->setStateValidityChecker(std::make_shared<CheckerValidity>(p.si.get(), checker));
  p.si->setMotionValidator(std::make_shared<CheckerMotion>(p.si.get(), checker, options.resolution));
  p.si->setup();
  p.pdef = std::make_shared<ob::ProblemDefinition>(p.si);
  ob::ScopedState<> start_state(p.space), goal_state(p.space);
  for (int j = 0; j < checker.robot().dof(); ++j) {
    start_state[j] = start[j];
    goal_state[j] = goal[j];
  }
  p.pdef->setStartAndGoalStates(start_state, goal_state);
  if (optimizing) p.pdef->setOptimizationObjective(std::make_shared<JointPathLength>(p.si, p.shared));
  return p;
}

/// The time limit of the whole call, joined by the iteration limits when set. Sets
/// `*iterations_ran_out` when max_iterations ended the search.
ob::PlannerTerminationCondition termination(const ClassicalPlannerOptions& options, const PlanCall& call,
                                            const PlannerHandle& handle, const ob::ProblemDefinitionPtr& pdef,
                                            bool* iterations_ran_out) {
  // The clock, or a pending interrupt (Ctrl-C reaches a 30 s plan within kInterruptPollSeconds).
  ob::PlannerTerminationCondition ptc = ob::plannerOrTerminationCondition(
      ob::timedPlannerTerminationCondition(std::max(0.0, call.deadline().remaining())),
      ob::PlannerTerminationCondition([] { return interrupt_requested(); }));
  auto iterations = handle.iterations;
  if (options.max_iterations > 0) {
    const double limit = options.max_iterations;
    ptc = ob::plannerOrTerminationCondition(
        ptc, ob::PlannerTerminationCondition([iterations, limit, iterations_ran_out] {
          return *iterations_ran_out = *iterations_ran_out || iterations() >= limit;
        }));
  }
  if (options.min_iterations > 0) {
    // The optimising planners hand their solution to the problem definition only when solve()
    // returns; while they run, their "best cost" progress property tells whether one exists.
    std::function<std::string()> best_cost;
    for (const auto& [property, read] : handle.planner->getPlannerProgressProperties())
      if (property.rfind("best cost", 0) == 0) best_cost = read;
    const double limit = options.min_iterations;
    ptc = ob::plannerOrTerminationCondition(
        ptc, ob::PlannerTerminationCondition([iterations, limit, pdef, best_cost] {
          if (iterations() < limit) return false;
          if (pdef->hasExactSolution()) return true;
          if (!best_cost) return false;
          try {
            return std::isfinite(std::stod(best_cost()));
          } catch (const std::exception&) {
            return false;  // "inf" before the first solution
          }
        }));
  }
  return ptc;
}

/// The planner's numeric progress properties, the samples drawn and the iterations.
std::map<std::string, double> progress_stats(const PlannerHandle& handle, const SamplerShared& shared) {
  std::map<std::string, double> stats;
  for (const auto& [property, read] : handle.planner->getPlannerProgressProperties()) {
    try {
      const double value = std::stod(read());
      if (std::isfinite(value)) stats[stat_key(property)] = value;
    } catch (const std::exception&) {
      // Not a number (e.g. "inf" cost before a solution): not a statistic.
    }
  }
  stats["samples"] = static_cast<double>(shared.samples.load());
  if (!stats.count("iterations")) stats["iterations"] = handle.iterations();
  stats["simplified"] = 0;
  stats["simplify_time"] = 0;
  return stats;
}

/// OMPL's PathSimplifier in the time left (at least one pass); the simplified path replaces
/// `*path` only when it passes the full check. Records simplified / simplify_time.
void simplify(const CollisionChecker& checker, const Problem& problem, const ClassicalPlannerOptions& options,
              double seconds, og::PathGeometric& geometric, const Config& start, const Config& goal,
              Path* path, std::map<std::string, double>* stats) {
  const auto simplify_start = std::chrono::steady_clock::now();
  SeededSimplifier simplifier(problem.si);
  if (options.seed) simplifier.seed(stream_seed(*options.seed, kSimplifierStream));
  // OMPL's own routine (shortcuts, B-spline smoothing, vertex reduction, repeated while it
  // helps) in the time left; at least one pass even when the budget is spent.
  {
    const RememberVerdicts remembering(problem.si);
    simplifier.simplify(geometric, ob::timedPlannerTerminationCondition(std::max(0.0, seconds)),
                        /*atLeastOnce=*/true);
  }
  (*stats)["simplify_time"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - simplify_start).count();
  // Every edit was accepted by CheckerMotion; the full check is the contract's last word.
  Path simplified = to_path(geometric, checker.robot().dof());
  simplified.row(0) = start.transpose();
  simplified.row(simplified.rows() - 1) = goal.transpose();
  if (simplified.rows() >= 2 && checker.check_path(simplified, options.resolution)) {
    *path = std::move(simplified);
    (*stats)["simplified"] = 1;
  }
}

}  // namespace

PlanResult plan_classical(const CollisionChecker& checker, const Config& start, const Config& goal,
                          const ClassicalPlannerOptions& options) {
  PlanCall call(checker, start, goal, options.time_limit);
  validate(options);
  const PlannerEntry& entry = planner_entry(options.planner);
  ompl::msg::setLogLevel(log_level_of(options.log_level));
  if (const auto status = call.endpoint_status()) return call.finish(*status);

  Problem problem = make_problem(checker, start, goal, options, entry.optimizing);
  std::optional<std::uint_fast32_t> seed;
  if (options.seed) seed = stream_seed(*options.seed, kPlannerStream);
  PlannerHandle handle = entry.make(options, problem.si, problem.shared, seed);
  handle.planner->setProblemDefinition(problem.pdef);
  handle.planner->setup();

  bool iterations_ran_out = false;
  const ob::PlannerTerminationCondition ptc =
      termination(options, call, handle, problem.pdef, &iterations_ran_out);
  if (call.deadline().remaining() > 0) handle.planner->solve(ptc);
  throw_if_interrupted();
  std::map<std::string, double> stats = progress_stats(handle, *problem.shared);
  // Simplification (its own time limit, one bounded pass at least) and the final check run
  // to the end: the plan deadline must not turn a found path into a "collision".
  const DeadlineScope no_deadline(nullptr);

  if (!problem.pdef->hasExactSolution()) {
    // Timeout only when the clock ended the search; the iteration limit or the planner giving
    // up on its own is a failure.
    const PlanStatus status = call.deadline().expired() && !iterations_ran_out ? PlanStatus::Timeout
                                                                               : PlanStatus::Failed;
    return call.finish(status, Path(), std::move(stats));
  }
  og::PathGeometric geometric(*problem.pdef->getSolutionPath()->as<og::PathGeometric>());
  Path path = to_path(geometric, checker.robot().dof());
  if (options.simplify)
    simplify(checker, problem, options, call.deadline().remaining(), geometric, start, goal, &path, &stats);
  throw_if_interrupted();
  path.row(0) = start.transpose();
  path.row(path.rows() - 1) = goal.transpose();
  if (path.rows() < 2 || (stats["simplified"] == 0 && !checker.check_path(path, options.resolution)))
    return call.finish(PlanStatus::Failed, Path(), std::move(stats));
  return call.finish(PlanStatus::Solved, std::move(path), std::move(stats));
}

namespace {

/// simplify_path's and shortcut_path's argument check of `path`.
void check_path_argument(const CollisionChecker& checker, const Path& path) {
  const int dof = checker.robot().dof();
  if (path.rows() < 2 || path.cols() != dof)
    throw std::invalid_argument("path: expected shape (n >= 2, " + std::to_string(dof) + "), got (" +
                                std::to_string(path.rows()) + ", " + std::to_string(path.cols()) + ")");
  if (!path.allFinite()) throw std::invalid_argument("path: expected finite values (NaN or inf given)");
}

/// `path` as an OMPL path of `problem`'s space.
og::PathGeometric to_geometric(const Problem& problem, const Path& path) {
  og::PathGeometric geometric(problem.si);
  ob::ScopedState<> state(problem.space);
  for (Eigen::Index i = 0; i < path.rows(); ++i) {
    for (Eigen::Index j = 0; j < path.cols(); ++j) state[j] = path(i, j);
    geometric.append(state.get());
  }
  return geometric;
}

}  // namespace

Path simplify_path(const CollisionChecker& checker, const Path& path, double resolution, double time_limit,
                   std::optional<unsigned> seed, std::map<std::string, double>* stats) {
  check_path_argument(checker, path);
  check_positive(time_limit, "time_limit");
  check_resolution(resolution, "resolution");
  ClassicalPlannerOptions options;
  options.resolution = resolution;
  options.seed = seed;
  // The simplifier's own time limit ends it, not a caller's plan deadline (inside a plan call,
  // a motion check past the deadline would read as a collision).
  const DeadlineScope no_deadline(nullptr);
  const Config start = path.row(0).transpose(), goal = path.row(path.rows() - 1).transpose();
  Problem problem = make_problem(checker, start, goal, options, /*optimizing=*/false);
  og::PathGeometric geometric = to_geometric(problem, path);
  Path out = path;
  std::map<std::string, double> own;
  if (!stats) stats = &own;
  simplify(checker, problem, options, time_limit, geometric, start, goal, &out, stats);
  if ((*stats)["simplified"] == 0 || path_cost(out) > path_cost(path)) {
    (*stats)["simplified"] = 0;
    return path;
  }
  return out;
}

Path shortcut_path(const CollisionChecker& checker, const Path& path, double resolution, int rounds,
                   double verify_resolution, std::optional<unsigned> seed, std::map<std::string, double>* stats,
                   bool input_checked) {
  check_path_argument(checker, path);
  check_resolution(resolution, "resolution");
  if (rounds < 1 || rounds > kMaxShortcutRounds)
    throw std::invalid_argument("rounds: expected an integer in [1, " + std::to_string(kMaxShortcutRounds) +
                                "], got " + std::to_string(rounds));
  if (verify_resolution != 0) check_resolution(verify_resolution, "verify_resolution");
  std::map<std::string, double> own;
  if (!stats) stats = &own;
  (*stats)["shortcut"] = 0;
  (*stats)["shortcut_time"] = 0;
  if (path.rows() < 3) return path;
  const auto began = std::chrono::steady_clock::now();
  // Bounded work (rounds x states motion checks), not a plan deadline's: a check past it would
  // read as a collision.
  const DeadlineScope no_deadline(nullptr);
  ClassicalPlannerOptions options;
  options.resolution = resolution;
  const Config start = path.row(0).transpose(), goal = path.row(path.rows() - 1).transpose();
  Problem problem = make_problem(checker, start, goal, options, /*optimizing=*/false);
  // The finer resolution every segment must also pass (0: none).
  const double fine = verify_resolution > 0 && verify_resolution < resolution ? verify_resolution : 0;
  auto* motion = dynamic_cast<CheckerMotion*>(problem.si->getMotionValidator().get());
  motion->cover(fine);
  og::PathGeometric geometric = to_geometric(problem, path);
  SeededSimplifier simplifier(problem.si);
  if (seed) simplifier.seed(stream_seed(*seed, kSimplifierStream));
  bool kept = false;
  Path out;
  {
    // Remembered verdicts: the final check below finds the edits' own segments there.
    const RememberVerdicts remembering(problem.si);
    for (int round = 0; round < rounds && simplifier.shortcutPath(geometric); ++round) {
    }
    simplifier.reduceVertices(geometric);
    simplifier.collapseCloseVertices(geometric);
    out = to_path(geometric, checker.robot().dof());
    out.row(0) = start.transpose();
    out.row(out.rows() - 1) = goal.transpose();
    const std::vector<ob::State*>& states = geometric.getStates();
    kept = out.rows() >= 2 && out.rows() == static_cast<Eigen::Index>(states.size());
    // Whether out's segment i - 1 -> i is one of the input's (checked by the caller).
    auto given = [&](Eigen::Index i) {
      if (!input_checked) return false;
      for (Eigen::Index k = 1; k < path.rows(); ++k)
        if (out.row(i - 1) == path.row(k - 1) && out.row(i) == path.row(k)) return true;
      return false;
    };
    for (Eigen::Index i = 0; kept && i < out.rows(); ++i) kept = checker.is_valid(out.row(i).data());
    for (std::size_t i = 1; kept && i < states.size(); ++i) {
      if (given(static_cast<Eigen::Index>(i))) continue;
      const Config a = out.row(i - 1).transpose(), b = out.row(i).transpose();
      // An edit (remembered, or clear of the cover at both resolutions), else exact at both.
      kept = motion->checkMotion(states[i - 1], states[i]) ||
             (checker.check_motion(a, b, resolution) && (fine == 0 || checker.check_motion(a, b, fine)));
    }
  }
  kept = kept && path_cost(out) < path_cost(path);
  (*stats)["shortcut"] = kept ? 1 : 0;
  (*stats)["shortcut_time"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return kept ? out : path;
}

}  // namespace simpnet
