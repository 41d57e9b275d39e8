#include "simpnet/scene.h"

#include <cmath>

namespace simpnet {
namespace {

void check_positive_value(double value, const char* argument) {
  if (!(std::isfinite(value) && value > 0 && value <= kMaxExtent))
    throw std::invalid_argument(std::string(argument) + ": expected a finite value > 0 and <= 1e6 m, got " +
                                std::to_string(value));
}

Eigen::Quaterniond checked_unit(const Eigen::Quaterniond& q) {
  if (!q.coeffs().allFinite() || q.norm() < 1e-9)
    throw std::invalid_argument("quat_xyzw: expected a finite, non-zero quaternion");
  return q.normalized();
}

}  // namespace

int Scene::add(Obstacle obstacle) {
  if (!(obstacle.center.allFinite() && obstacle.center.cwiseAbs().maxCoeff() <= kMaxExtent))
    throw std::invalid_argument("center: expected 3 finite values within 1e6 m of the origin");
  obstacle.orientation = checked_unit(obstacle.orientation);
  if (obstacle.name.empty())
    obstacle.name = std::string(type_name(obstacle.type)) + std::to_string(obstacles_.size());
  obstacles_.push_back(std::move(obstacle));
  return static_cast<int>(obstacles_.size()) - 1;
}

int Scene::add_box(const Eigen::Vector3d& center, const Eigen::Vector3d& size,
                   const Eigen::Quaterniond& orientation, const std::string& name) {
  if (!(size.allFinite() && (size.array() > 0).all() && (size.array() <= kMaxExtent).all()))
    throw std::invalid_argument("size: expected 3 finite full extents > 0 and <= 1e6 m, got [" +
                                std::to_string(size.x()) + ", " + std::to_string(size.y()) + ", " +
                                std::to_string(size.z()) + "]");
  Obstacle o;
  o.type = Obstacle::Type::Box;
  o.center = center, o.size = size, o.orientation = orientation, o.name = name;
  return add(std::move(o));
}

int Scene::add_cylinder(const Eigen::Vector3d& center, double radius, double length,
                        const Eigen::Quaterniond& orientation, const std::string& name) {
  check_positive_value(radius, "radius");
  check_positive_value(length, "length");
  Obstacle o;
  o.type = Obstacle::Type::Cylinder;
  o.center = center, o.radius = radius, o.length = length, o.orientation = orientation;
  o.name = name;
  return add(std::move(o));
}

int Scene::add_sphere(const Eigen::Vector3d& center, double radius, const std::string& name) {
  check_positive_value(radius, "radius");
  Obstacle o;
  o.type = Obstacle::Type::Sphere;
  o.center = center, o.radius = radius, o.name = name;
  return add(std::move(o));
}

RowMatrix Scene::boxes() const {
  int n = 0;
  for (const auto& o : obstacles_) n += o.type == Obstacle::Type::Box;
  RowMatrix out(n, 6);
  int row = 0;
  for (const auto& o : obstacles_)
    if (o.type == Obstacle::Type::Box) {
      out.row(row).head<3>() = o.center.transpose();
      out.row(row).tail<3>() = o.size.transpose();
      ++row;
    }
  return out;
}

}  // namespace simpnet
