#pragma once
// Private: the checks on a URDF's link/joint graph that run on the raw XML, before urdfdom and
// kdl_parser see it. Both walk the tree recursively and assume it is one: a kinematic loop made
// them recurse until the stack overflowed (or loop forever walking parents), and urdfdom
// reports a dangling joint or a duplicate name only on its silenced log.
#include <string>

namespace simpnet::detail {

/// Most links (and most joints) a URDF may have: real robots have tens, and the loaders'
/// recursion depth grows with it.
inline constexpr int kMaxUrdfLinks = 10000;

/// Throws std::invalid_argument, prefixed with `source`, naming the first offence: more than
/// kMaxUrdfLinks links or joints, two links or two joints with one name, a joint whose parent or
/// child link does not exist, a link that is the child of two joints, two root links, or a
/// kinematic loop.
/// Text that is not a <robot> document is left for urdfdom to refuse.
void check_urdf_structure(const std::string& xml, const std::string& source);

}  // namespace simpnet::detail
