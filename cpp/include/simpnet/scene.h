#pragma once
// The obstacles of a workspace: boxes, cylinders, spheres and triangle meshes, in the world frame.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "simpnet/shape.h"

namespace simpnet {

/// A named shape in the world frame.
struct Obstacle : Shape {
  std::string name;
};

/// Triangles as rows of three indices into a vertex array.
using TriangleIndices = Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A value type: copy it freely (mesh obstacles share their immutable triangles). Adding validates (finite values, positive sizes, coordinates
/// and sizes at most 1e6 m, a non-zero quaternion, normalised on the way in) and throws
/// std::invalid_argument naming the argument.
class Scene {
 public:
  /// Returns the index of the new obstacle. An empty name becomes "<type><index>".
  int add_box(const Eigen::Vector3d& center, const Eigen::Vector3d& size,
              const Eigen::Quaterniond& orientation = Eigen::Quaterniond::Identity(),
              const std::string& name = "");
  int add_cylinder(const Eigen::Vector3d& center, double radius, double length,
                   const Eigen::Quaterniond& orientation = Eigen::Quaterniond::Identity(),
                   const std::string& name = "");
  int add_sphere(const Eigen::Vector3d& center, double radius, const std::string& name = "");
  /// A triangle mesh: `vertices` (n, 3) metres in the mesh's frame, `triangles` (m, 3) indices
  /// into them, the frame posed at `center`, `orientation`. Both backends collide with the
  /// triangles themselves (FCL BVH), not their bounding box: a shape wholly inside a closed
  /// mesh touches no triangle and is free, as with every FCL mesh (MoveIt included). Throws
  /// std::invalid_argument naming `vertices` (not (n, 3), a value not finite or beyond 1e6 m,
  /// more than kMaxMeshTriangles) or `triangles` (not (m, 3), none, more than
  /// kMaxMeshTriangles, an index outside [0, n), no triangle with a non-zero area).
  int add_mesh(const RowMatrix& vertices, const TriangleIndices& triangles,
               const Eigen::Vector3d& center = Eigen::Vector3d::Zero(),
               const Eigen::Quaterniond& orientation = Eigen::Quaterniond::Identity(),
               const std::string& name = "");
  /// A mesh file (STL, OBJ, DAE; load_mesh in mesh.h), its vertices multiplied by `scale`.
  /// `filename` as a URDF names meshes: package://NAME/REST from package_dirs[NAME],
  /// file:///ABS, an absolute path, or a path relative to the working directory. Throws
  /// std::invalid_argument naming the file (missing, unreadable, no triangles, ...) or
  /// package_dirs.
  int add_mesh_file(const std::string& filename,
                    const Eigen::Vector3d& center = Eigen::Vector3d::Zero(),
                    const Eigen::Quaterniond& orientation = Eigen::Quaterniond::Identity(),
                    const Eigen::Vector3d& scale = Eigen::Vector3d::Ones(),
                    const std::string& name = "",
                    const std::map<std::string, std::string>& package_dirs = {});
  void clear() { obstacles_.clear(); }

  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  int size() const { return static_cast<int>(obstacles_.size()); }
  bool empty() const { return obstacles_.empty(); }
  /// The box obstacles as rows [cx, cy, cz, L, W, H] (orientation not included): (n_boxes, 6).
  /// Only boxes: cylinders, spheres and meshes are not in it (what reads it must say so).
  RowMatrix boxes() const;

 private:
  int add(Obstacle obstacle);
  std::vector<Obstacle> obstacles_;
};

}  // namespace simpnet
