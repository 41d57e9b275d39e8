#pragma once
// MPNet's bidirectional neural planner, SIMPNet's Algorithm 1 (SPEC.md section 5).
#include <optional>
#include <string>
#include <vector>

#include "simpnet/collision_checker.h"
#include "simpnet/plan_result.h"
#include "simpnet/sampler.h"
#include "simpnet/types.h"

namespace simpnet {

/// Settings of one neural plan call (defaults: SPEC.md section 5).
struct NeuralPlannerOptions {
  /// Sampler steps per bidirectional search (step 2): the first search and every replanned
  /// segment each get this many. The loop never stops early on a failed step.
  int max_steps = 300;
  /// Collision resolution in radians (joint-space L2): the full-path check and the success
  /// criterion, and the steering resolution of the first search and its contraction.
  double resolution = 0.05;
  /// Replanning rounds after the first full-path check fails (step 5).
  int replan_attempts = 5;
  /// Steering resolution of replanning round i (the last entry repeats); each > 0.
  std::vector<double> replan_resolutions{0.04, 0.04, 0.03, 0.02, 0.02};
  /// Try the straight segment start -> goal before asking the network.
  bool try_direct = true;
  /// Checked steps (beyond the paper): in every bidirectional search, a proposal whose segment
  /// from its chain's head collides (at the search's steering resolution) is dropped and the
  /// other chain grows next; the step still counts against max_steps. Off: the paper's lazy
  /// search, which checks only the segment joining the two heads, so a chain may pass through
  /// an obstacle between two free states and the replanning rounds repair it. Records
  /// "rejected_steps". Measured (README, "checked steps"): on Table III's 7-obstacle workspace it
  /// solves about 70 % of the hard queries paper mode fails, in the same 5 rounds.
  bool checked_steps = false;
  /// Hybrid fallback: OMPL RRTConnect (plan_classical, at most `fallback_time` seconds per
  /// call) joins a pair the network cannot: when a bidirectional search runs out of steps,
  /// and, after the last replanning round, every segment that still collides. The network
  /// always goes first: RRTConnect runs only on a pair whose own search (max_steps sampler
  /// calls) ended without joining, or, after the rounds, on a segment the network "joined"
  /// through an obstacle; segments that are already free never reach it. A segment RRTConnect
  /// cannot join ends the episode there (its states likely have no path between them). With
  /// `anytime`, a hybrid episode that fails restarts like a pure one; a paper-mode hybrid
  /// whose episode fails ends with one RRTConnect call on the whole query (start -> goal) in
  /// the time left, so it solves whatever that call solves.
  bool fallback = false;
  double fallback_time = 1.0;
  /// With `fallback` and `anytime`: seconds into the call before the fallback joins anything;
  /// until then a failing episode restarts as a pure one, so RRTConnect runs only on a query the
  /// network's restarts have not solved by then (0: from the first episode on). Measured on hard
  /// unseen complex queries (README, "anytime"): the network's own later solutions are shorter
  /// than the paths RRTConnect helps build. Must be 0 without both `fallback` and `anytime`.
  double fallback_after = 0;
  /// 0: off. Else a second, finer success criterion (a resolution in radians, used where it is
  /// finer than `resolution`): a path that passes the check at `resolution` is re-checked at
  /// this one before it counts as solved, the direct segment included. A segment that fails
  /// it goes, with `fallback`, to RRTConnect planned at this resolution; without, the episode
  /// fails (paper mode) or restarts (`anytime`). The simplifier checks its edits at
  /// `resolution` (about half the time of checking them at 0.002 rad, measured) and its path is
  /// kept only if it passes this check too. For a caller that validates paths more finely
  /// than it plans (the evaluation's re-check): planning at the fine resolution throughout
  /// costs several times the checks.
  double verify_resolution = 0;
  /// Shorten a solved path (one the network or the fallback had to build: not the direct
  /// segment) with OMPL's PathSimplifier, as plan_classical does its solutions
  /// (simplify_path: every edit checked at `resolution`), in the time left of the budget, one
  /// pass at least. Off: the paper's algorithm, whose only shortening is the lazy contraction.
  bool simplify = false;
  /// With `fallback`: shorten the same way a solved path that RRTConnect helped build (some
  /// segment the fallback joined), even with `simplify` off. RRTConnect's segments come
  /// simplified from plan_classical, but the path through the network's states around them does
  /// not: on the paper suite's hard complex queries such paths were 1.13x RRTConnect's cost
  /// (median) as joined. Not the whole-query last resort (plan_classical's own path, simplified
  /// already), nor a path the network built alone (that one only with `simplify`). Off: the
  /// path as joined.
  bool simplify_fallback = true;
  /// Corner cutting (beyond the paper): a path that passes the check at `resolution` goes through
  /// cut_corners (path_ops.h) with this many halvings per interior state before the check at
  /// `verify_resolution`; the cut segments are checked at both resolutions as they are made, the
  /// rest of the cut path after, and the cut path is kept only if all pass (else the path goes on
  /// uncut), so a returned path meets the same checks. The direct segment and a whole-query
  /// fallback's path (plan_classical's, simplified) are not cut. 0: off, the paper's algorithm,
  /// whose only shortening is the lazy contraction; at most 16. simpnet.plan asks for 3, by
  /// measurement (README, "corner cutting"). Records "corner_cut" (1 when a cut path was kept)
  /// and "cut_time" (s).
  int corner_cuts = 0;
  /// Shortcutting (beyond the paper): a solved path the network or the fallback built (not the
  /// direct segment, not the whole-query fallback's, nor one OMPL's simplifier already shortened:
  /// `simplify`, `simplify_fallback`) goes, after corner cutting and the check at
  /// `verify_resolution`, through shortcut_path (ompl_planner.h) with this many rounds of OMPL's
  /// shortcutPath: its edits clear of the sphere cover at `resolution` and `verify_resolution`,
  /// the rest re-checked at both, so the returned path meets the same checks. Much of the OMPL
  /// simplifier's gain for a fraction of its time (no B-spline smoothing). 0: off, the paper's
  /// algorithm; at most kMaxShortcutRounds. simpnet.plan asks for 1, by measurement (README,
  /// "shortcutting"). Records "shortcut" (1 when a shortened path was kept) and "shortcut_time" (s).
  int shortcut_rounds = 0;
  /// Proposals per sampler call (batch k, 1..kMaxProposals). With k > 1 the planner keeps the
  /// valid proposal nearest the target (the first proposal when none is valid). 1 here, the
  /// paper's algorithm and what any sampler callback handles; simpnet.plan asks the shipped
  /// samplers (batch-capable) for 4, by measurement (README, "proposals").
  int proposals = 1;
  /// Dropout in the sampler's obstacle encoder (SamplerQuery::encoder_dropout): true here, the
  /// paper's sampler (SPEC section 4). False: the encoder's expected output, computed once per
  /// plan by the native engine (about half a SIMPNet call's time, the encoder's 78 % of the
  /// weights), with dropout still on in the rest of the network. simpnet.plan asks for false
  /// where the model has an encoder, by measurement (README, "encoder dropout").
  bool encoder_dropout = true;
  /// The largest batch `proposals` accepts: the sampler's input buffers grow with it (10**6
  /// would mean about 10 GB), and past a few dozen extra proposals stop paying.
  static constexpr int kMaxProposals = 1024;
  /// Anytime mode (beyond the paper, SPEC.md 5.7): when the last replanning round (and, with
  /// `fallback`, the classical repair) leaves the path colliding, or the first search runs out
  /// of steps, restart instead of failing, until a path is found, the time limit passes or an
  /// interrupt stops the call. Restarts alternate: odd ones run `replan_attempts` more rounds
  /// on the best partial path so far (fewest colliding segments after dropping the states in
  /// collision; every restart does once it has none), even ones, and odd ones before any
  /// partial path exists, start from scratch;
  /// every sampler call draws a fresh seed, so each restart sees new proposals. A call that
  /// runs out of time ends "timeout", never "failed" (except a sampler failure). Off: the
  /// paper's fixed rounds, exactly (the paper tables' mode).
  bool anytime = false;
  /// Wall-clock budget of the whole call (> 0 s); checked after every sampler call, so a slow
  /// sampler overruns it by at most one call.
  double time_limit = 5.0;
  /// Seeds the planner's generator, which draws each sampler call's seed (SamplerQuery::seed)
  /// and the fallback's seed. Unset: a random seed.
  std::optional<unsigned> seed;
  /// Boxes the sampler sees, rows [cx, cy, cz, L, W, H]. Unset: every box of the checker's
  /// scene (Scene::boxes()); a scene with a mesh obstacle then throws std::invalid_argument
  /// naming `obstacles` (the networks read boxes: say what they should see, e.g. the mesh's
  /// bounding box). Collision checking always uses the whole scene.
  std::optional<RowMatrix> obstacles;
};

/// Throws std::invalid_argument naming the field unless every option is in range.
void validate(const NeuralPlannerOptions& options);

/// Plans from `start` to `goal`, asking `sampler` for the states of two chains grown from each
/// end, then contraction, the full check and replanning (SPEC.md section 5).
///
/// Misuse throws std::invalid_argument (shapes, non-finite values, a goal out of bounds, bad
/// options, more boxes than the sampler's max_obstacles()). Outcomes are statuses: Solved (the
/// path passes check_path at options.resolution), InvalidStart / InvalidGoal, Timeout (the
/// budget ran out), Failed (no valid path after every replanning round: never in anytime mode;
/// or the sampler failed: then stats["sampler_error"] is SamplerError::code() and
/// PlanResult::message says why).
///
/// Stats, besides PlanCall's collision_checks and motion_checks: "steps" (states appended to
/// the chains), "network_calls" (sampler calls), "samples" (proposals received), "replans"
/// (replanning rounds run), "direct" (1 when the straight segment solved it),
/// "fallback_used" (segments joined by the fallback), "fallback_calls", "whole_query_fallback"
/// (1 when the paper-mode hybrid's last resort ran), "sampler_error" (0 or
/// the code), "sampler_time" (s spent inside the sampler), "restarts" (anytime restarts run; 0
/// in paper mode), "restarts_from_partial" (those that repaired the best partial path).
/// Thread-safe as far as the sampler is: the planner shares nothing else but the checker.
PlanResult plan_neural(const CollisionChecker& checker, const Config& start, const Config& goal,
                       Sampler& sampler, const NeuralPlannerOptions& options = {});

}  // namespace simpnet
