#pragma once
// One collision shape (box, cylinder, sphere or triangle mesh) posed in a parent frame: a robot
// link's collision shapes (in the link frame) and a scene's obstacles (in the world frame) are both
// this.
#include <memory>

#include "simpnet/mesh.h"
#include "simpnet/types.h"

namespace simpnet {

/// Largest coordinate, offset, size or prismatic travel accepted anywhere (metres): far beyond
/// any robot or workspace, and small enough that neither forward kinematics (inf, or NaN from
/// inf * 0) nor FCL's bounding-volume arithmetic can overflow (extreme finite values such as
/// 1e157 made its broadphase tree dereference null; found by fuzz/fuzz_scene).
inline constexpr double kMaxExtent = 1e6;

struct Shape {
  enum class Type { Box, Cylinder, Sphere, Mesh };
  Type type = Type::Box;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();                 ///< in the parent frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< unit quaternion
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box: full extents (L, W, H)
  double radius = 0.0;                             ///< cylinder, sphere
  double length = 0.0;                             ///< cylinder, along local z
  std::shared_ptr<const TriangleMesh> mesh;        ///< mesh: its triangles in the shape frame

  /// The shape's frame in its parent frame (center and orientation).
  Eigen::Isometry3d pose() const;
  bool axis_aligned() const;
};

/// "box", "cylinder", "sphere" or "mesh".
const char* type_name(Shape::Type type);

}  // namespace simpnet
