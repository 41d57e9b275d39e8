#include "simpnet/sphere_model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>

#include "cache_key.h"
#include "mesh_cover.h"

namespace simpnet {
namespace {


/// Spheres on the mid-plane z = 0 covering the box [-a, a] x [-b, b] x [-c, c] (c the thinnest
/// half extent): each covers its (2 ha, 2 hb, 2 c) cell, the cell's half diagonal as radius.
std::vector<Sphere> box_cover(double a, double b, double c, double overshoot) {
  const double cell = std::sqrt((2 * c * overshoot + overshoot * overshoot) / 2);
  int na = std::max(1, static_cast<int>(std::ceil(a / cell)));
  int nb = std::max(1, static_cast<int>(std::ceil(b / cell)));
  while (static_cast<long long>(na) * nb > kMaxSpheresPerShape) {
    na = std::max(1, (na + 1) / 2);
    nb = std::max(1, (nb + 1) / 2);
  }
  const double ha = a / na, hb = b / nb;
  const double radius = std::sqrt(ha * ha + hb * hb + c * c);
  std::vector<Sphere> out;
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j)
      out.push_back({Eigen::Vector3d(-a + (2 * i + 1) * ha, -b + (2 * j + 1) * hb, 0), radius});
  return out;
}

/// Spheres on the z axis covering the cylinder of radius r and length l: each covers a slab of
/// half height h, radius sqrt(r^2 + h^2).
std::vector<Sphere> cylinder_cover(double r, double l, double overshoot) {
  const double h_max = std::sqrt(2 * r * overshoot + overshoot * overshoot);
  const int n = std::min(kMaxSpheresPerShape,
                         std::max(1, static_cast<int>(std::ceil(l / (2 * h_max)))));
  const double h = l / (2 * n);
  const double radius = std::sqrt(r * r + h * h);
  std::vector<Sphere> out;
  for (int i = 0; i < n; ++i) out.push_back({Eigen::Vector3d(0, 0, -l / 2 + (2 * i + 1) * h), radius});
  return out;
}

/// Grows radii by a few ulps: the cover's sqrt and sums are rounded, and containment must hold.
void grow(std::vector<Sphere>& spheres) {
  for (auto& s : spheres) s.radius = s.radius * (1 + 1e-12) + 1e-12;
}

void check_overshoot(double overshoot) {
  if (!(overshoot > 0) || !std::isfinite(overshoot))
    throw std::invalid_argument("overshoot: expected a finite value > 0 (metres), got " +
                                std::to_string(overshoot));
}

/// sphere_cover(), and in `mesh_reach` (when given) a mesh cover's MeshCover::overshoot (0 for
/// the primitives).
std::vector<Sphere> shape_cover(const Shape& shape, double overshoot, double* mesh_reach) {
  check_overshoot(overshoot);
  if (mesh_reach) *mesh_reach = 0;
  std::vector<Sphere> local;
  switch (shape.type) {
    case Shape::Type::Sphere:
      local.push_back({Eigen::Vector3d::Zero(), shape.radius});
      break;
    case Shape::Type::Cylinder:
      local = cylinder_cover(shape.radius, shape.length, overshoot);
      break;
    case Shape::Type::Box: {
      // Cover in a frame whose z is the box's thinnest side, then rotate back.
      const Eigen::Vector3d half = shape.size / 2;
      int order[3] = {0, 1, 2};
      std::sort(order, order + 3, [&](int i, int j) { return half[i] > half[j]; });
      local = box_cover(half[order[0]], half[order[1]], half[order[2]], overshoot);
      for (auto& s : local) {
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        for (int k = 0; k < 3; ++k) p[order[k]] = s.center[k];
        s.center = p;
      }
      break;
    }
    case Shape::Type::Mesh: {
      if (!shape.mesh) throw std::logic_error("sphere_cover: a mesh shape without its mesh");
      auto cover = detail::mesh_cover(*shape.mesh, overshoot, kMaxSpheresPerShape);
      if (mesh_reach) *mesh_reach = cover.overshoot;
      local = std::move(cover.spheres);
      break;
    }
  }
  grow(local);
  for (auto& s : local) s.center = shape.pose() * s.center;
  return local;
}

}  // namespace

std::vector<Sphere> sphere_cover(const Shape& shape, double overshoot) {
  return shape_cover(shape, overshoot, nullptr);
}

Sphere bounding_sphere(const std::vector<Sphere>& spheres) {
  Sphere bound;
  if (spheres.empty()) return bound;
  Eigen::Vector3d lo = spheres[0].center, hi = lo;
  for (const auto& s : spheres) {
    lo = lo.cwiseMin(s.center - Eigen::Vector3d::Constant(s.radius));
    hi = hi.cwiseMax(s.center + Eigen::Vector3d::Constant(s.radius));
  }
  bound.center = (lo + hi) / 2;
  for (const auto& s : spheres)
    bound.radius = std::max(bound.radius, (s.center - bound.center).norm() + s.radius);
  bound.radius = bound.radius * (1 + 1e-12) + 1e-12;
  return bound;
}

std::shared_ptr<const std::vector<LinkSpheres>> collision_spheres(const Robot& robot,
                                                                   double overshoot) {
  check_overshoot(overshoot);
  // The cover depends only on the shapes and the overshoot: key on their exact bytes.
  std::string key;
  detail::append_bytes(key, overshoot);
  for (const auto& link : robot.links()) {
    detail::append_bytes(key, link.shapes.size());
    for (const auto& s : link.shapes) detail::append_shape(key, s);
  }
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const std::vector<LinkSpheres>>> cache;
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
  }
  auto model = std::make_shared<std::vector<LinkSpheres>>();
  for (const auto& link : robot.links()) {
    LinkSpheres ls;
    for (const auto& shape : link.shapes) {
      double mesh_reach = 0;
      const auto cover = shape_cover(shape, overshoot, &mesh_reach);
      ls.spheres.insert(ls.spheres.end(), cover.begin(), cover.end());
      ls.mesh_overshoot = std::max(ls.mesh_overshoot, mesh_reach);
    }
    ls.bound = bounding_sphere(ls.spheres);
    model->push_back(std::move(ls));
  }
  std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() >= 64) cache.clear();  // bounded, as the robot cache
  return cache.emplace(key, model).first->second;
}

}  // namespace simpnet
