#include "simpnet/scene.h"

#include <cmath>
#include <filesystem>

#include "mesh_path.h"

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

/// Whether some triangle has an area that is not zero to rounding: a mesh of points and lines
/// only has no surface for anything to touch.
bool has_area(const TriangleMesh& mesh) {
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[1]] - mesh.vertices[t[0]];
    const Eigen::Vector3d b = mesh.vertices[t[2]] - mesh.vertices[t[0]];
    if (a.cross(b).norm() > 1e-12 * std::max(a.squaredNorm(), b.squaredNorm())) return true;
  }
  return false;
}

std::shared_ptr<const TriangleMesh> checked_mesh(const RowMatrix& vertices, const TriangleIndices& triangles) {
  if (vertices.cols() != 3 || vertices.rows() < 3 || vertices.rows() > kMaxMeshTriangles)
    throw std::invalid_argument("vertices: expected an (n, 3) array with 3 <= n <= " +
                                std::to_string(kMaxMeshTriangles) + ", got (" +
                                std::to_string(vertices.rows()) + ", " + std::to_string(vertices.cols()) + ")");
  if (!vertices.allFinite() || vertices.cwiseAbs().maxCoeff() > kMaxExtent)
    throw std::invalid_argument("vertices: expected finite coordinates within 1e6 m of the mesh frame's origin");
  if (triangles.cols() != 3 || triangles.rows() < 1 || triangles.rows() > kMaxMeshTriangles)
    throw std::invalid_argument("triangles: expected an (m, 3) array of vertex indices with 1 <= m <= " +
                                std::to_string(kMaxMeshTriangles) + ", got (" +
                                std::to_string(triangles.rows()) + ", " + std::to_string(triangles.cols()) + ")");
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices.reserve(vertices.rows());
  for (Eigen::Index v = 0; v < vertices.rows(); ++v) mesh->vertices.emplace_back(vertices.row(v).transpose());
  mesh->triangles.reserve(triangles.rows());
  for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const std::int64_t index = triangles(t, k);
      if (index < 0 || index >= vertices.rows())
        throw std::invalid_argument("triangles: row " + std::to_string(t) + " indexes vertex " +
                                    std::to_string(index) + ", expected 0 <= index < " +
                                    std::to_string(vertices.rows()) + " (the number of vertices)");
      tri[k] = static_cast<int>(index);
    }
    mesh->triangles.push_back(tri);
  }
  return mesh;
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

int Scene::add_mesh(const RowMatrix& vertices, const TriangleIndices& triangles,
                    const Eigen::Vector3d& center, const Eigen::Quaterniond& orientation,
                    const std::string& name) {
  auto mesh = checked_mesh(vertices, triangles);
  if (!has_area(*mesh))
    throw std::invalid_argument("triangles: every triangle has zero area (repeated or collinear vertices); "
                                "expected at least one proper triangle");
  Obstacle o;
  o.type = Obstacle::Type::Mesh;
  o.center = center, o.orientation = orientation, o.mesh = std::move(mesh), o.name = name;
  return add(std::move(o));
}

int Scene::add_mesh_file(const std::string& filename, const Eigen::Vector3d& center,
                         const Eigen::Quaterniond& orientation, const Eigen::Vector3d& scale,
                         const std::string& name, const std::map<std::string, std::string>& package_dirs) {
  detail::check_package_dirs(package_dirs);
  detail::MeshPathRoots roots;
  roots.base_dir = std::filesystem::current_path().string();
  roots.package_dirs = package_dirs;
  const std::string context = "filename: ";
  auto mesh = load_mesh(detail::resolve_mesh_path(filename, roots, context), scale, context);
  if (!has_area(*mesh))
    throw std::invalid_argument(context + "mesh file '" + mesh->file + "' has only triangles of zero area");
  Obstacle o;
  o.type = Obstacle::Type::Mesh;
  o.center = center, o.orientation = orientation, o.mesh = std::move(mesh), o.name = name;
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
