#include "simpnet/shape.h"

namespace simpnet {

Eigen::Isometry3d Shape::pose() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = orientation.toRotationMatrix();
  t.translation() = center;
  return t;
}

bool Shape::axis_aligned() const {
  return orientation.angularDistance(Eigen::Quaterniond::Identity()) < 1e-12;
}

const char* type_name(Shape::Type type) {
  switch (type) {
    case Shape::Type::Box: return "box";
    case Shape::Type::Cylinder: return "cylinder";
    case Shape::Type::Sphere: return "sphere";
    case Shape::Type::Mesh: return "mesh";
  }
  return "shape";
}

}  // namespace simpnet
