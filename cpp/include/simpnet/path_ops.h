#pragma once
// Path post-processing every planner may share: lazy states contraction and dropping states in
// collision (SPEC.md section 5, steps 3 and 5). Segment validity is CollisionChecker::check_motion.
#include <vector>

#include "simpnet/collision_checker.h"
#include "simpnet/types.h"

namespace simpnet {

/// Stacks waypoints into a Path (N, dof). Throws std::invalid_argument for an empty list or
/// mixed sizes.
Path to_path(const std::vector<Config>& waypoints);
/// The rows of a path as waypoints.
std::vector<Config> to_waypoints(const Path& path);

/// Lazy states contraction (MPNet): from each kept state, jump straight to the farthest later
/// state it reaches collision-free at `resolution` and drop the states between; a state that
/// reaches none of the later ones except its successor keeps the original segment unchanged.
/// Guarantees: the first and last states are kept, the result is a subsequence of the input,
/// no segment is longer in joint space than the states it replaces (triangle inequality, so
/// neither path_length nor path_cost grows), and every segment it adds was checked, so a valid
/// path stays valid. Costs O(N^2) motion checks at worst.
Path contract_path(const CollisionChecker& checker, const Path& path, double resolution);
std::vector<Config> contract_path(const CollisionChecker& checker,
                                  const std::vector<Config>& path, double resolution);

/// The most halvings cut_corners (and NeuralPlannerOptions::corner_cuts) accepts: past 16 a cut
/// is under 2e-5 of the corner.
inline constexpr int kMaxCornerHalvings = 16;

/// Corner cutting (beyond the paper; simpnet.plan's neural planners do it by default): each
/// interior state v in turn, with a the state before it on the path as cut so far and b the one
/// after, is replaced by the two states a' = v + t (a - v) and b' = v + t (b - v) for the largest
/// t of 1/2, 1/4, ..., 2^-halvings whose segment a' -> b' passes check_motion_conservative at
/// `resolution` (and, where `verify_resolution` is finer, at that one too): free of the sphere
/// cover itself, with no exact confirmation, so it is collision-free, and a cut that would graze
/// an obstacle (where the exact test confirms contact after contact on the primitives) is tried
/// smaller instead. v stays where none is. Lazy contraction
/// leaves states that see no later state but the next; this shortens the path at their corners,
/// at most `halvings` motion checks per interior state (the first free t ends the search).
/// Guarantees: both ends kept, the cost never grows (|a' - b'| <= |a' - v| + |v - b'|), every
/// segment a' -> b' it adds was checked as it is. The other segments lie on the old ones (a -> a'
/// on a -> v, b' -> b on v -> b) but interpolate other states, so a caller that needs the path to
/// pass check_path re-checks those: `cut_segments`, when given, gets one flag per segment of the
/// result, true for the segments the cut added. Throws std::invalid_argument naming `halvings`
/// outside [1, 16] or a bad resolution.
std::vector<Config> cut_corners(const CollisionChecker& checker, const std::vector<Config>& path,
                                double resolution, int halvings, double verify_resolution = 0,
                                std::vector<bool>* cut_segments = nullptr);
Path cut_corners(const CollisionChecker& checker, const Path& path, double resolution, int halvings,
                 double verify_resolution = 0);

/// The waypoints that are valid states, in order; the first and the last are always kept.
std::vector<Config> drop_invalid_states(const CollisionChecker& checker,
                                        const std::vector<Config>& path);
Path drop_invalid_states(const CollisionChecker& checker, const Path& path);

}  // namespace simpnet
