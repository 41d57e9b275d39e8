#include "fcl_shapes.h"

#include <stdexcept>

namespace simpnet::detail {
namespace {

/// The exact triangle soup in an OBBRSS bounding-volume tree (FCL's choice for boolean queries
/// against primitives and other meshes). Contacts are with the triangles: a shape wholly inside a
/// closed mesh touches none of them and is free, as for every FCL mesh user (MoveIt included).
std::shared_ptr<fcl::CollisionGeometryd> make_bvh(const TriangleMesh& mesh) {
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  if (model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(mesh.vertices.size())) !=
          fcl::BVH_OK ||
      model->addSubModel(mesh.vertices, triangles) != fcl::BVH_OK || model->endModel() != fcl::BVH_OK)
    throw std::invalid_argument((mesh.file.empty() ? std::string("a mesh") : "mesh file '" + mesh.file + "'") +
                                ": FCL could not build its BVH");
  model->computeLocalAABB();
  return model;
}

}  // namespace

std::shared_ptr<fcl::CollisionGeometryd> make_geometry(const Shape& shape) {
  switch (shape.type) {
    case Shape::Type::Box:
      return std::make_shared<fcl::Boxd>(shape.size.x(), shape.size.y(), shape.size.z());
    case Shape::Type::Cylinder:
      return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
    case Shape::Type::Sphere:
      return std::make_shared<fcl::Sphered>(shape.radius);
    case Shape::Type::Mesh:
      if (!shape.mesh) throw std::logic_error("make_geometry: a mesh shape without its mesh");
      return make_bvh(*shape.mesh);
  }
  return nullptr;
}

}  // namespace simpnet::detail
