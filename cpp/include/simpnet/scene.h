#pragma once
// The obstacles of a workspace: boxes, cylinders and spheres, in the world frame.
#include <string>
#include <vector>

#include "simpnet/shape.h"

namespace simpnet {

/// A named shape in the world frame.
struct Obstacle : Shape {
  std::string name;
};

/// A value type: copy it freely. Adding validates (finite values, positive sizes, coordinates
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
  void clear() { obstacles_.clear(); }

  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  int size() const { return static_cast<int>(obstacles_.size()); }
  bool empty() const { return obstacles_.empty(); }
  /// The box obstacles as rows [cx, cy, cz, L, W, H] (orientation not included): (n_boxes, 6).
  RowMatrix boxes() const;

 private:
  int add(Obstacle obstacle);
  std::vector<Obstacle> obstacles_;
};

}  // namespace simpnet
