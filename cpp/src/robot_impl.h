#pragma once
// Private: what a Robot holds. Shared by robot.cpp and collision_checker.cpp.
#include <map>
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
  Config max_velocity;               ///< the URDF's velocity limits, NaN where it gives none
  Config default_lower, default_upper;  ///< planning bounds: the limits clipped to [-pi, pi]
                                        ///< (prismatic joints: to +-kMaxBound)
  /// The chain's moving joints as plain data (segment s moves links[s + 1]), read from
  /// kdl_parser's tree at load with the fixed joints between them composed in. FK runs on
  /// these, not on KDL::Segment::pose(): KDL::Joint caches its last pose in `mutable` members,
  /// which is a data race when several threads evaluate the same chain.
  struct Segment {
    enum class Motion { Fixed, Revolute, Prismatic };
    Motion motion = Motion::Fixed;
    int joint = -1;                                            ///< joint index, -1 when fixed
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< links[s] -> joint frame
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           ///< unit, in the joint frame
  };
  std::vector<Segment> segments;
  std::vector<Link> links;  ///< links[0] = base, links[s + 1] = chain segment s
  /// Every URDF link of the robot (base_link's subtree) -> the links index it moves with.
  std::map<std::string, int> link_index;
  /// The tip link's frame in links.back()'s (identity unless fixed joints lead to the tip).
  Eigen::Isometry3d tip_offset = Eigen::Isometry3d::Identity();
  /// Every collision primitive of every link, flattened.
  struct Primitive {
    int link;
    Eigen::Isometry3d origin;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
  };
  std::vector<Primitive> primitives;
  std::vector<std::pair<int, int>> skip_links;       ///< link pairs not checked
  std::string skip_source;                           ///< "srdf", "computed" or "cache"
  std::vector<std::pair<int, int>> self_pairs;       ///< primitive pairs checked
};

}  // namespace simpnet
