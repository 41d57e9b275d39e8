#include "mesh_cover.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_set>

namespace simpnet::detail {
namespace {

/// Whether triangle (v0, v1, v2) meets the axis-aligned box of centre `c`, half side `h`: the 13
/// separating axes of Akenine-Moller's test (the box's 3 normals, the triangle's normal and the 9
/// edge cross products). Degenerate triangles fall back on the box-normal tests: conservative.
bool triangle_meets_box(Eigen::Vector3d v0, Eigen::Vector3d v1, Eigen::Vector3d v2,
                        const Eigen::Vector3d& c, double h) {
  v0 -= c, v1 -= c, v2 -= c;
  for (int k = 0; k < 3; ++k)
    if (std::min({v0[k], v1[k], v2[k]}) > h || std::max({v0[k], v1[k], v2[k]}) < -h) return false;
  const Eigen::Vector3d e[3] = {v1 - v0, v2 - v1, v0 - v2};
  const Eigen::Vector3d n = e[0].cross(e[1]);
  if (std::abs(n.dot(v0)) > h * n.cwiseAbs().sum()) return false;
  for (const auto& edge : e)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Unit(k).cross(edge);
      const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
      const double r = h * axis.cwiseAbs().sum();
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  return true;
}

/// Half the side of the cells the overlap test uses: grown, so that a point on a cell's face
/// counts for the cell whatever the rounding.
double grown_half(double cell) { return cell / 2 * (1 + 1e-9) + 1e-12; }

/// The cells of side `cell` (grid anchored at `origin`) that the triangles touch, or nothing
/// once more than `limit` are found.
bool touched_cells(const TriangleMesh& mesh, const Eigen::Vector3d& origin, double cell,
                   std::size_t limit, std::unordered_set<std::uint64_t>& out) {
  out.clear();
  const double half = grown_half(cell);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    Eigen::Array3i i0, i1;
    for (int k = 0; k < 3; ++k) {
      i0[k] = std::max(0, static_cast<int>(std::floor((lo[k] - origin[k]) / cell)) - 1);
      i1[k] = static_cast<int>(std::floor((hi[k] - origin[k]) / cell)) + 1;
    }
    for (int x = i0[0]; x <= i1[0]; ++x)
      for (int y = i0[1]; y <= i1[1]; ++y)
        for (int z = i0[2]; z <= i1[2]; ++z) {
          const std::uint64_t key = (static_cast<std::uint64_t>(x) << 42) |
                                    (static_cast<std::uint64_t>(y) << 21) |
                                    static_cast<std::uint64_t>(z);
          if (out.count(key)) continue;
          const Eigen::Vector3d centre = origin + cell * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
          if (!triangle_meets_box(a, b, c, centre, half)) continue;
          out.insert(key);
          if (out.size() > limit) return false;
        }
  }
  return true;
}

double total_area(const TriangleMesh& mesh) {
  double area = 0;
  for (const auto& t : mesh.triangles)
    area += (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]])
                .norm() / 2;
  return area;
}

}  // namespace

MeshCover mesh_cover(const TriangleMesh& mesh, double overshoot, int max_spheres) {
  const auto [lo, hi] = mesh_bounds(mesh);
  const double span = (hi - lo).maxCoeff();
  // Cells index in 21 bits per axis; and a plane crosses at most ~3 cells per cell^2 of its
  // area, so fewer than area / (3 cell^2) cells cannot hold it: start no finer than that.
  double cell = std::max({overshoot / std::sqrt(3.0), span / 1e6,
                          std::sqrt(total_area(mesh) / (3.0 * max_spheres))});
  if (!(cell > 0)) cell = std::max(overshoot / std::sqrt(3.0), 1e-9);  // a point-like mesh
  const Eigen::Vector3d origin = lo - Eigen::Vector3d::Constant(cell);  // a margin of one cell
  std::unordered_set<std::uint64_t> cells;
  while (!touched_cells(mesh, origin, cell, static_cast<std::size_t>(max_spheres), cells))
    cell *= 1.25;
  MeshCover cover;
  cover.cell = cell;
  cover.overshoot = cell * std::sqrt(3.0);
  const double radius = grown_half(cell) * std::sqrt(3.0);  // the grown cell's half diagonal
  std::vector<std::uint64_t> sorted(cells.begin(), cells.end());
  std::sort(sorted.begin(), sorted.end());  // deterministic order
  const std::uint64_t mask = (std::uint64_t(1) << 21) - 1;
  for (const std::uint64_t key : sorted) {
    const Eigen::Vector3d index(static_cast<double>(key >> 42), static_cast<double>((key >> 21) & mask),
                                static_cast<double>(key & mask));
    cover.spheres.push_back({origin + cell * (index.array() + 0.5).matrix(), radius});
  }
  return cover;
}

}  // namespace simpnet::detail
