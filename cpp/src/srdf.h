#pragma once
// Private: the self-collision part of a MoveIt SRDF (disable_collisions and friends).
#include <string>
#include <utility>
#include <vector>

namespace simpnet::detail {

/// The link pairs an SRDF disables for self-collision, as URDF link names, read from
/// `disable_collisions link1 link2` and `disable_default_collisions link` (every pair with that
/// link), less the pairs `enable_collisions link1 link2` turns back on. The other SRDF elements (groups,
/// end effectors, virtual joints, ...) say nothing about self-collision and are not read.
struct SrdfCollisions {
  std::vector<std::pair<std::string, std::string>> disabled;  ///< (link1, link2)
  std::vector<std::string> disabled_default;                  ///< every pair with the link
  std::vector<std::pair<std::string, std::string>> enabled;   ///< re-enabled, wins over both
};

/// `srdf` is SRDF text when its first non-blank character is '<', else a file path (a missing
/// file throws FileNotFoundError). Throws std::invalid_argument naming "srdf" for malformed XML,
/// a root that is not <robot>, or an element without its link attributes. `text` receives the
/// SRDF text (the robot cache keys on it).
SrdfCollisions read_srdf_collisions(const std::string& srdf, std::string* text);

}  // namespace simpnet::detail
