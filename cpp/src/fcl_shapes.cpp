#include "fcl_shapes.h"

namespace simpnet::detail {

std::shared_ptr<fcl::CollisionGeometryd> make_geometry(const LinkShape& shape) {
  switch (shape.type) {
    case LinkShape::Type::Box:
      return std::make_shared<fcl::Boxd>(shape.size.x(), shape.size.y(), shape.size.z());
    case LinkShape::Type::Cylinder:
      return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
    case LinkShape::Type::Sphere:
      return std::make_shared<fcl::Sphered>(shape.radius);
  }
  return nullptr;
}

std::shared_ptr<fcl::CollisionGeometryd> make_geometry(const Obstacle& obstacle) {
  switch (obstacle.type) {
    case Obstacle::Type::Box:
      return std::make_shared<fcl::Boxd>(obstacle.size.x(), obstacle.size.y(), obstacle.size.z());
    case Obstacle::Type::Cylinder:
      return std::make_shared<fcl::Cylinderd>(obstacle.radius, obstacle.length);
    case Obstacle::Type::Sphere:
      return std::make_shared<fcl::Sphered>(obstacle.radius);
  }
  return nullptr;
}

}  // namespace simpnet::detail
