#include "simpnet/neural_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <utility>

#include "simpnet/motion.h"
#include "simpnet/node_features.h"
#include "simpnet/ompl_planner.h"
#include "simpnet/path_ops.h"

namespace simpnet {

void validate(const NeuralPlannerOptions& o) {
  if (o.max_steps < 1)
    throw std::invalid_argument("max_steps: expected an integer >= 1, got " + std::to_string(o.max_steps));
  check_resolution(o.resolution, "resolution");
  if (o.replan_attempts < 0)
    throw std::invalid_argument("replan_attempts: expected an integer >= 0, got " +
                                std::to_string(o.replan_attempts));
  if (o.replan_attempts > 0 && o.replan_resolutions.empty())
    throw std::invalid_argument("replan_resolutions: expected at least one resolution when "
                                "replan_attempts > 0");
  for (double r : o.replan_resolutions) check_resolution(r, "replan_resolutions");
  check_positive(o.fallback_time, "fallback_time");
  if (!(std::isfinite(o.fallback_after) && o.fallback_after >= 0)) {
    std::ostringstream message;
    message << "fallback_after: expected a finite value >= 0 (seconds), got " << o.fallback_after;
    throw std::invalid_argument(message.str());
  }
  // The wait is the anytime hybrid's: without both, a nonzero value would be ignored.
  if (o.fallback_after > 0 && !(o.anytime && o.fallback))
    throw std::invalid_argument("fallback_after: expected 0 without anytime and fallback (only the anytime "
                                "hybrid has restarts to wait with), got " + std::to_string(o.fallback_after));
  if (o.verify_resolution != 0 && !(std::isfinite(o.verify_resolution) && o.verify_resolution >= kMinResolution)) {
    std::ostringstream message;
    message << "verify_resolution: expected 0 (off) or a finite value >= " << kMinResolution << " rad, got "
            << o.verify_resolution;
    throw std::invalid_argument(message.str());
  }
  if (o.corner_cuts < 0 || o.corner_cuts > kMaxCornerHalvings)
    throw std::invalid_argument("corner_cuts: expected an integer in [0, " + std::to_string(kMaxCornerHalvings) +
                                "] (0: off), got " + std::to_string(o.corner_cuts));
  if (o.shortcut_rounds < 0 || o.shortcut_rounds > kMaxShortcutRounds)
    throw std::invalid_argument("shortcut_rounds: expected an integer in [0, " + std::to_string(kMaxShortcutRounds) +
                                "] (0: off), got " + std::to_string(o.shortcut_rounds));
  if (o.proposals < 1 || o.proposals > NeuralPlannerOptions::kMaxProposals)
    throw std::invalid_argument("proposals: expected an integer in [1, " +
                                std::to_string(NeuralPlannerOptions::kMaxProposals) + "], got " +
                                std::to_string(o.proposals));
  check_positive(o.time_limit, "time_limit");
  if (o.obstacles) {
    if (o.obstacles->rows() > 0 && o.obstacles->cols() != 6)
      throw std::invalid_argument("obstacles: expected shape (n, 6) [cx, cy, cz, L, W, H], got (" +
                                  std::to_string(o.obstacles->rows()) + ", " +
                                  std::to_string(o.obstacles->cols()) + ")");
    if (!o.obstacles->allFinite())
      throw std::invalid_argument("obstacles: expected finite values (NaN or inf given)");
    for (Eigen::Index i = 0; i < o.obstacles->rows(); ++i)
      if (!((o.obstacles->row(i).tail<3>().array() > 0).all()))
        throw std::invalid_argument("obstacles: row " + std::to_string(i) +
                                    " has a size (L, W, H) <= 0; expected positive full extents");
  }
}

namespace {

// The state of one plan call: the sampler's input buffers (allocated once), the generator and
// the counters. Everything shared with other planners (checks, contraction, timing, result)
// comes from CollisionChecker, path_ops and PlanCall.
class NeuralSearch {
 public:
  enum class Outcome { Joined, Exhausted, Timeout };

  NeuralSearch(const CollisionChecker& checker, Sampler& sampler, const NeuralPlannerOptions& options,
               const RowMatrix& boxes, const Deadline& deadline)
      : checker_(checker), robot_(checker.robot()), sampler_(sampler), options_(options),
        deadline_(deadline), dof_(robot_.dof()), k_(options.proposals),
        features_(feature_count(sampler.feature_kind())) {
    const int real = static_cast<int>(boxes.rows());
    const int slots = sampler.max_obstacles() > 0 ? sampler.max_obstacles() : real;
    if (real > slots)
      throw std::invalid_argument("obstacles: the sampler takes at most " + std::to_string(slots) +
                                  " boxes, got " + std::to_string(real));
    n_obs_ = slots;
    node_features_.assign(static_cast<std::size_t>(k_) * dof_ * features_, 0.0f);
    q_.assign(static_cast<std::size_t>(k_) * dof_, 0.0f);
    q_target_.assign(q_.size(), 0.0f);
    boxes_.assign(static_cast<std::size_t>(k_) * n_obs_ * 6, 0.0f);
    mask_.assign(static_cast<std::size_t>(k_) * n_obs_, 0);
    out_.assign(q_.size(), 0.0f);
    scratch_.assign(node_features_scratch_size(dof_), 0.0);
    for (int b = 0; b < k_; ++b)
      for (int i = 0; i < real; ++i) {
        for (int c = 0; c < 6; ++c)
          boxes_[(static_cast<std::size_t>(b) * n_obs_ + i) * 6 + c] = static_cast<float>(boxes(i, c));
        mask_[static_cast<std::size_t>(b) * n_obs_ + i] = 1;
      }
    if (options.seed) {
      rng_.seed(*options.seed);
    } else {
      std::random_device device;
      rng_.seed((static_cast<std::uint64_t>(device()) << 32) ^ device());
    }
  }

  std::uint64_t draw_seed() { return rng_(); }

  // One sampler call from `q` towards `target`; throws SamplerError when it gives no answer.
  Config propose(const Config& q, const Config& target) {
    node_features(robot_, sampler_.feature_kind(), q.data(), target.data(), node_features_.data(),
                  scratch_.data());
    const std::size_t per_row = static_cast<std::size_t>(dof_) * features_;
    for (int b = 0; b < k_; ++b) {
      if (b > 0)
        std::copy_n(node_features_.begin(), per_row, node_features_.begin() + b * per_row);
      for (int j = 0; j < dof_; ++j) {
        q_[static_cast<std::size_t>(b) * dof_ + j] = static_cast<float>(q[j]);
        q_target_[static_cast<std::size_t>(b) * dof_ + j] = static_cast<float>(target[j]);
      }
    }
    SamplerQuery query;
    query.batch = k_;
    query.dof = dof_;
    query.features = features_;
    query.obstacles = n_obs_;
    query.node_features = node_features_.data();
    query.q = q_.data();
    query.q_target = q_target_.data();
    query.boxes = boxes_.data();
    query.mask = mask_.data();
    query.seed = draw_seed();
    query.encoder_dropout = options_.encoder_dropout;
    const double t0 = deadline_.elapsed();
    try {
      ++network_calls;
      sampler_.propose(query, out_.data());
    } catch (const SamplerError&) {
      sampler_time += deadline_.elapsed() - t0;
      throw;
    } catch (const PlanInterrupted&) {
      throw;
    } catch (const std::exception& e) {
      sampler_time += deadline_.elapsed() - t0;
      throw SamplerError(SamplerError::Kind::Exception, std::string("sampler raised: ") + e.what());
    }
    sampler_time += deadline_.elapsed() - t0;
    samples += k_;
    for (float v : out_)
      if (!std::isfinite(v))
        throw SamplerError(SamplerError::Kind::NonFinite,
                           "sampler returned non-finite values (NaN or inf)");
    int best = 0;
    if (k_ > 1) {
      double best_distance = std::numeric_limits<double>::infinity();
      Config candidate(dof_);
      for (int b = 0; b < k_; ++b) {
        for (int j = 0; j < dof_; ++j) candidate[j] = out_[static_cast<std::size_t>(b) * dof_ + j];
        if (!checker_.is_valid(candidate)) continue;
        const double d = distance(candidate, target);
        if (d < best_distance) best_distance = d, best = b;
      }
    }
    Config next(dof_);
    for (int j = 0; j < dof_; ++j) next[j] = out_[static_cast<std::size_t>(best) * dof_ + j];
    return next;
  }

  // SPEC step 2 between `a` (start side) and `b` (goal side): grows the two chains
  // alternately until the heads join by a collision-free segment at `resolution`; with
  // checked_steps, a proposal whose segment from the head collides there is dropped instead.
  Outcome bidirectional(const Config& a, const Config& b, double resolution, std::vector<Config>* path) {
    std::vector<Config> grow{a}, other{b};
    bool grow_is_start = true;
    for (int step = 0; step < options_.max_steps; ++step) {
      throw_if_interrupted();
      if (deadline_.expired()) return Outcome::Timeout;
      Config next = propose(grow.back(), other.back());
      ++steps;
      if (options_.checked_steps && !checker_.check_motion(grow.back(), next, resolution)) {
        ++rejected_steps;
        std::swap(grow, other);
        grow_is_start = !grow_is_start;
        continue;
      }
      grow.push_back(std::move(next));
      if (deadline_.expired()) return Outcome::Timeout;
      if (checker_.check_motion(grow.back(), other.back(), resolution)) {
        const std::vector<Config>& from_start = grow_is_start ? grow : other;
        const std::vector<Config>& from_goal = grow_is_start ? other : grow;
        path->assign(from_start.begin(), from_start.end());
        path->insert(path->end(), from_goal.rbegin(), from_goal.rend());
        return Outcome::Joined;
      }
      std::swap(grow, other);
      grow_is_start = !grow_is_start;
    }
    return Outcome::Exhausted;
  }

  double steps = 0, network_calls = 0, samples = 0, sampler_time = 0, rejected_steps = 0;

 private:
  const CollisionChecker& checker_;
  const Robot& robot_;
  Sampler& sampler_;
  const NeuralPlannerOptions& options_;
  const Deadline& deadline_;
  const int dof_, k_, features_;
  int n_obs_ = 0;
  std::vector<float> node_features_, q_, q_target_, boxes_, out_;
  std::vector<std::uint8_t> mask_;
  std::vector<double> scratch_;
  std::mt19937_64 rng_;
};

}  // namespace

PlanResult plan_neural(const CollisionChecker& checker, const Config& start, const Config& goal,
                       Sampler& sampler, const NeuralPlannerOptions& options) {
  PlanCall call(checker, start, goal, options.time_limit);
  validate(options);
  // Without `obstacles`, the sampler reads the scene's boxes: every obstacle must be one, axis
  // aligned (a cylinder, sphere, mesh or rotated box would be dropped or misread silently).
  if (!options.obstacles)
    for (const auto& o : checker.scene().obstacles())
      if (o.type != Obstacle::Type::Box || !o.axis_aligned())
        throw std::invalid_argument(
            "obstacles: the scene's obstacle '" + o.name + "' is a " +
            (o.type == Obstacle::Type::Box ? std::string("rotated box") : std::string(type_name(o.type))) +
            ", but the sampler reads axis-aligned boxes only; pass obstacles (rows [cx, cy, cz, L, W, H]) "
            "to say what it sees");
  const RowMatrix boxes = options.obstacles ? *options.obstacles : checker.scene().boxes();
  NeuralSearch search(checker, sampler, options, boxes.rows() > 0 ? boxes : RowMatrix(0, 6),
                      call.deadline());
  std::map<std::string, double> stats{{"steps", 0}, {"network_calls", 0}, {"samples", 0},
                                      {"replans", 0}, {"direct", 0}, {"fallback_used", 0},
                                      {"fallback_calls", 0}, {"sampler_error", 0},
                                      {"sampler_time", 0}, {"restarts", 0},
                                      {"restarts_from_partial", 0}, {"simplified", 0},
                                      {"simplify_time", 0}, {"whole_query_fallback", 0},
                                      {"corner_cut", 0}, {"cut_time", 0},
                                      {"shortcut", 0}, {"shortcut_time", 0}, {"rejected_steps", 0}};
  double replans = 0, fallback_used = 0, fallback_calls = 0, whole_query_fallback = 0;
  int restarts = 0, restarts_from_partial = 0;
  double corner_cut = 0, cut_time = 0;
  auto finish = [&](PlanStatus status, const std::vector<Config>& path = {}) {
    stats["steps"] = search.steps;
    stats["rejected_steps"] = search.rejected_steps;
    stats["network_calls"] = search.network_calls;
    stats["samples"] = search.samples;
    stats["sampler_time"] = search.sampler_time;
    stats["replans"] = replans;
    stats["fallback_used"] = fallback_used;
    stats["fallback_calls"] = fallback_calls;
    stats["whole_query_fallback"] = whole_query_fallback;
    stats["restarts"] = restarts;
    stats["restarts_from_partial"] = restarts_from_partial;
    stats["corner_cut"] = corner_cut;
    stats["cut_time"] = cut_time;
    return call.finish(status, path.empty() ? Path() : to_path(path), stats);
  };

  // The finest resolution a returned path must pass (verify_resolution, where finer).
  const double fine = options.verify_resolution > 0 ? std::min(options.verify_resolution, options.resolution)
                                                    : options.resolution;
  const bool verifies = fine < options.resolution;
  auto motion_free = [&](const Config& from, const Config& to) {
    return checker.check_motion(from, to, options.resolution) &&
           (!verifies || checker.check_motion(from, to, fine));
  };
  if (auto status = call.endpoint_status()) return finish(*status);
  if (options.try_direct && motion_free(start, goal)) {
    stats["direct"] = 1;
    return finish(PlanStatus::Solved, {start, goal});
  }

  const Deadline& deadline = call.deadline();
  // Whether the fallback may join now: with `fallback`, once `fallback_after` of the call has
  // passed (anytime restarts before that are the network's alone). Once true, it stays true.
  auto hybrid_now = [&] { return options.fallback && deadline.elapsed() >= options.fallback_after; };
  // Hybrid fallback: OMPL RRTConnect joins `from` -> `to` (both valid states) within what is
  // left of `limit` (fallback_time) and the budget; appends the states after `from` on success.
  auto fallback = [&](const Config& from, const Config& to, double resolution,
                      std::vector<Config>* out, double limit = -1) {
    if (!hybrid_now() || deadline.expired()) return false;
    ClassicalPlannerOptions classical;
    classical.planner = "rrt-connect";
    classical.time_limit = std::min(limit > 0 ? limit : options.fallback_time, deadline.remaining());
    classical.seed = static_cast<unsigned>(search.draw_seed());
    classical.resolution = resolution;
    if (!(classical.time_limit > 0)) return false;
    ++fallback_calls;
    const PlanResult joined = plan_classical(checker, from, to, classical);
    if (!joined.success()) return false;
    ++fallback_used;
    for (Eigen::Index row = 1; row < joined.path.rows(); ++row)
      out->emplace_back(joined.path.row(row).transpose());
    return true;
  };
  // Steps 2-5 once: with `fresh`, a bidirectional search start -> goal and its contraction
  // first; else `path` (a partial path start -> goal) goes straight to the full check and the
  // replanning rounds. Solved leaves the valid path in `path`; Failed leaves there the best the
  // episode reached (empty when the search joined nothing), the anytime restarts' material.
  enum class End { Solved, Timeout, Failed };
  // Corner cutting (corner_cuts > 0) of a path that passes at `resolution`: the cut path is
  // kept when the segments cut_corners did not add (pieces of the old ones) pass at `resolution`
  // and `fine`, so the whole path passes both checks; it then stands for the path's own check at
  // `fine` (its added segments were checked at both).
  std::vector<bool> added;
  auto cut = [&](std::vector<Config>& path) {
    if (options.corner_cuts == 0 || path.size() <= 2) return false;
    const auto cut_start = std::chrono::steady_clock::now();
    std::vector<Config> shorter =
        cut_corners(checker, path, options.resolution, options.corner_cuts, fine, &added);
    bool kept = shorter.size() > path.size();
    for (std::size_t i = 0; kept && i + 1 < shorter.size(); ++i)
      if (!added[i]) kept = motion_free(shorter[i], shorter[i + 1]);
    if (kept) {
      path = std::move(shorter);
      corner_cut = 1;
    }
    cut_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - cut_start).count();
    return kept;
  };
  // A path that passes at `resolution`, cut (above) or else re-checked at `fine`
  // (verify_resolution): Solved when it passes; else, with the fallback, each segment from the
  // first failing one on that fails is replanned by RRTConnect at `fine` (whose paths pass
  // check_path at `fine`, its contract); Failed when one cannot be.
  auto verified = [&](std::vector<Config>& path) -> End {
    if (cut(path)) return End::Solved;
    const int bad = verifies ? checker.first_invalid_segment(to_path(path), fine) : -1;
    if (bad < 0) return End::Solved;
    if (!hybrid_now()) return End::Failed;
    std::vector<Config> joined(path.begin(), path.begin() + bad + 1);  // the segments before pass
    for (std::size_t i = static_cast<std::size_t>(bad) + 1; i < path.size(); ++i) {
      if (checker.check_motion(path[i - 1], path[i], fine))
        joined.push_back(path[i]);
      else if (!fallback(path[i - 1], path[i], fine, &joined))
        return deadline.expired() ? End::Timeout : End::Failed;
    }
    path = std::move(joined);
    return End::Solved;
  };
  auto episode = [&](std::vector<Config>& path, bool fresh) -> End {
    if (fresh) {
      path.clear();
      switch (search.bidirectional(start, goal, options.resolution, &path)) {
        case NeuralSearch::Outcome::Timeout: return End::Timeout;
        case NeuralSearch::Outcome::Exhausted:
          path = {start};
          if (!fallback(start, goal, options.resolution, &path)) {
            path.clear();
            return deadline.expired() ? End::Timeout : End::Failed;
          }
          break;
        case NeuralSearch::Outcome::Joined: break;
      }
      path = contract_path(checker, path, options.resolution);
    }
    for (int attempt = 0;; ++attempt) {
      if (checker.first_invalid_segment(to_path(path), options.resolution) < 0) return verified(path);
      if (attempt >= options.replan_attempts) {
        if (!hybrid_now()) return End::Failed;
        // Hybrid: the segments the replanning rounds left colliding (the network "joined"
        // them through obstacles) go to the classical planner, one pair at a time.
        path = drop_invalid_states(checker, path);
        std::vector<Config> joined{path.front()};
        for (std::size_t i = 1; i < path.size(); ++i) {
          if (checker.check_motion(path[i - 1], path[i], options.resolution)) {
            joined.push_back(path[i]);
          } else if (!fallback(path[i - 1], path[i], options.resolution, &joined)) {
            return deadline.expired() ? End::Timeout : End::Failed;
          }
        }
        path = contract_path(checker, joined, options.resolution);
        return checker.first_invalid_segment(to_path(path), options.resolution) < 0 ? verified(path)
                                                                                   : End::Failed;
      }
      if (deadline.expired()) return End::Timeout;
      ++replans;
      const double r = options.replan_resolutions[std::min<std::size_t>(
          static_cast<std::size_t>(attempt), options.replan_resolutions.size() - 1)];
      path = drop_invalid_states(checker, path);
      std::vector<Config> repaired{path.front()};
      for (std::size_t i = 1; i < path.size(); ++i) {
        const Config& from = path[i - 1];
        const Config& to = path[i];
        if (checker.check_motion(from, to, r)) {
          repaired.push_back(to);
          continue;
        }
        std::vector<Config> piece;
        const NeuralSearch::Outcome outcome = search.bidirectional(from, to, r, &piece);
        if (outcome == NeuralSearch::Outcome::Timeout) return End::Timeout;
        if (outcome == NeuralSearch::Outcome::Joined) {
          repaired.insert(repaired.end(), piece.begin() + 1, piece.end());
          continue;
        }
        // One answer for both uses below (the wait may end between two calls).
        const bool hybrid = hybrid_now();
        if (hybrid && fallback(from, to, r, &repaired)) continue;
        // A pair RRTConnect could not join in fallback_time likely has no path between its
        // states (one boxed in): no more rounds on it; the paper-mode hybrid's last resort
        // plans the whole query next.
        if (hybrid) return deadline.expired() ? End::Timeout : End::Failed;
        repaired.push_back(to);  // left broken: the next round retries it at a finer resolution
      }
      path = contract_path(checker, repaired, r);
    }
  };
  // How far a partial path is from a solution: its colliding segments once the states in
  // collision are dropped (what the next replanning round would have to repair).
  auto colliding_segments = [&](std::vector<Config>& path) {
    path = drop_invalid_states(checker, path);
    std::size_t broken = 0;
    for (std::size_t i = 1; i < path.size(); ++i)
      broken += !motion_free(path[i - 1], path[i]);
    return broken;
  };
  try {
    std::vector<Config> path;
    End end = episode(path, true);
    if (options.anytime) {
      std::vector<Config> best;
      std::size_t best_broken = std::numeric_limits<std::size_t>::max();
      while (end == End::Failed) {
        throw_if_interrupted();
        if (deadline.expired()) {
          end = End::Timeout;
          break;
        }
        if (!path.empty()) {
          const std::size_t broken = colliding_segments(path);
          if (broken < best_broken) best_broken = broken, best = path;
        }
        ++restarts;
        // A best path with no colliding segment left once its states in collision are dropped
        // is a solution: the partial episode's first check returns it.
        const bool from_partial = !best.empty() && (restarts % 2 == 1 || best_broken == 0);
        if (from_partial) {
          ++restarts_from_partial;
          path = best;
        }
        end = episode(path, !from_partial);
      }
    }
    // The paper-mode hybrid's last resort: RRTConnect on the whole query in the time left (the
    // segments it was given may have no free path between them, e.g. a state boxed in).
    if (end == End::Failed && options.fallback && !deadline.expired()) {
      path = {start};
      whole_query_fallback = 1;
      if (fallback(start, goal, fine, &path, deadline.remaining())) end = End::Solved;
    }
    switch (end) {
      case End::Solved:
        if (options.simplify || (options.simplify_fallback && fallback_used > 0 && whole_query_fallback == 0)) {
          // OMPL's simplifier on the whole path, in the time left (one pass at least); it
          // records "simplified" and "simplify_time". Its edits are checked at `resolution`;
          // a shorter path that fails verify_resolution is dropped for the verified one.
          const unsigned seed = static_cast<unsigned>(search.draw_seed());
          const Path shorter = simplify_path(checker, to_path(path), options.resolution,
                                             std::max(deadline.remaining(), 1e-3), seed, &stats);
          // (Not simplified: `shorter` is the verified path itself.)
          if (!verifies || stats["simplified"] == 0 || checker.check_path(shorter, fine))
            path = to_waypoints(shorter);
          else
            stats["simplified"] = 0;
        } else if (options.shortcut_rounds > 0 && whole_query_fallback == 0 && path.size() > 2) {
          // OMPL's shortcutting on the sphere cover; the path it returns passes both checks (`fine`
          // is `resolution` itself when not verifying: no second check).
          const unsigned seed = static_cast<unsigned>(search.draw_seed());
          path = to_waypoints(shortcut_path(checker, to_path(path), options.resolution, options.shortcut_rounds,
                                            fine, seed, &stats, /*input_checked=*/true));
        }
        return finish(PlanStatus::Solved, path);
      case End::Timeout: return finish(PlanStatus::Timeout);
      case End::Failed: break;
    }
    return finish(PlanStatus::Failed);
  } catch (const SamplerError& e) {
    stats["sampler_error"] = e.code();
    PlanResult failed = finish(PlanStatus::Failed);
    failed.message = e.what();
    return failed;
  }
}

}  // namespace simpnet
