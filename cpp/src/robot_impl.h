#pragma once
// Private: what a Robot holds. Shared by robot.cpp and collision_checker.cpp.
#include <kdl/chain.hpp>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "fcl_shapes.h"
#include "simpnet/robot.h"

namespace simpnet {

struct Robot::Impl {
  std::string name, base_link, tip_link, urdf_path;
  std::vector<std::string> joint_names;
  Config hard_lower, hard_upper;     ///< the URDF's joint limits
  Config default_lower, default_upper;  ///< planning bounds: the limits clipped to [-pi, pi]
  KDL::Chain chain;
  /// Per chain segment: the joint index it moves, or -1 for a fixed joint.
  std::vector<int> segment_joint;
  std::vector<Link> links;  ///< links[0] = base, links[s + 1] = chain segment s
  /// Every collision primitive of every link, flattened.
  struct Primitive {
    int link;
    Eigen::Isometry3d origin;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
  };
  std::vector<Primitive> primitives;
  std::vector<std::pair<int, int>> skip_links;       ///< link pairs not checked
  std::vector<std::pair<int, int>> self_pairs;       ///< primitive pairs checked
};

}  // namespace simpnet
