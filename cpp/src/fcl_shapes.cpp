#include "fcl_shapes.h"

namespace simpnet::detail {

std::shared_ptr<fcl::CollisionGeometryd> make_geometry(const Shape& shape) {
  switch (shape.type) {
    case Shape::Type::Box:
      return std::make_shared<fcl::Boxd>(shape.size.x(), shape.size.y(), shape.size.z());
    case Shape::Type::Cylinder:
      return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
    case Shape::Type::Sphere:
      return std::make_shared<fcl::Sphered>(shape.radius);
  }
  return nullptr;
}

}  // namespace simpnet::detail
