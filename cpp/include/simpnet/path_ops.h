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

/// The waypoints that are valid states, in order; the first and the last are always kept.
std::vector<Config> drop_invalid_states(const CollisionChecker& checker,
                                        const std::vector<Config>& path);
Path drop_invalid_states(const CollisionChecker& checker, const Path& path);

}  // namespace simpnet
