#include "mesh_cover.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

namespace simpnet::detail {
namespace {

/// Whether triangle (v0, v1, v2) meets the axis-aligned box of centre `c` and half extents `h`:
/// the 13 separating axes of Akenine-Moller's test (the box's 3 normals, the triangle's normal and
/// the 9 edge cross products). Degenerate triangles fall back on the box-normal tests:
/// conservative.
bool triangle_meets_box(Eigen::Vector3d v0, Eigen::Vector3d v1, Eigen::Vector3d v2,
                        const Eigen::Vector3d& c, const Eigen::Vector3d& h) {
  v0 -= c, v1 -= c, v2 -= c;
  for (int k = 0; k < 3; ++k)
    if (std::min({v0[k], v1[k], v2[k]}) > h[k] || std::max({v0[k], v1[k], v2[k]}) < -h[k])
      return false;
  const Eigen::Vector3d e[3] = {v1 - v0, v2 - v1, v0 - v2};
  const Eigen::Vector3d n = e[0].cross(e[1]);
  if (std::abs(n.dot(v0)) > n.cwiseAbs().dot(h)) return false;
  for (const auto& edge : e)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Unit(k).cross(edge);
      const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
      const double r = axis.cwiseAbs().dot(h);
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  return true;
}

/// Grown half extents: a point on a cell's face counts for the cell whatever the rounding.
Eigen::Vector3d grown(const Eigen::Vector3d& half) {
  return half * (1 + 1e-9) + Eigen::Vector3d::Constant(1e-12);
}

/// A box around the mesh: `rotation` (columns: its axes in the mesh frame), centre and half
/// extents along those axes.
struct Frame {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d center = Eigen::Vector3d::Zero(), half = Eigen::Vector3d::Zero();
};

Frame fit(const TriangleMesh& mesh, const Eigen::Matrix3d& rotation) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& t : mesh.triangles)
    for (int i : t) {
      const Eigen::Vector3d p = rotation.transpose() * mesh.vertices[i];
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
  Frame f;
  f.rotation = rotation;
  f.center = rotation * ((lo + hi) / 2);
  f.half = (hi - lo) / 2;
  return f;
}

/// The smaller of the mesh-frame box and the box along the principal axes of the triangles
/// (area-weighted centroids): an L-shaped part is tightest in its own frame, a tilted bar along
/// its axes.
Frame bounding_frame(const TriangleMesh& mesh) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  double total = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const double w = (b - a).cross(c - a).norm() + 1e-300;
    const Eigen::Vector3d m = (a + b + c) / 3;
    mean += w * m, second += w * m * m.transpose(), total += w;
  }
  mean /= total;
  const Eigen::Matrix3d covariance = second / total - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  Eigen::Matrix3d axes = solver.eigenvectors();
  if (axes.determinant() < 0) axes.col(0) = -axes.col(0);
  const Frame own = fit(mesh, Eigen::Matrix3d::Identity());
  const Frame principal = fit(mesh, axes);
  const auto volume = [](const Frame& f) { return (f.half.array() + 1e-9).prod(); };
  return principal.half.allFinite() && volume(principal) < 0.999 * volume(own) ? principal : own;
}

}  // namespace

MeshCover mesh_cover(const TriangleMesh& mesh, double overshoot, int max_spheres) {
  const Frame frame = bounding_frame(mesh);
  // Box axes by decreasing extent: the columns span the thinnest one (index order[2]).
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int j) { return frame.half[i] > frame.half[j]; });
  const double a = frame.half[order[0]], b = frame.half[order[1]], c = frame.half[order[2]];
  // The triangles in the box frame, centred.
  std::vector<Eigen::Vector3d> local(mesh.vertices.size());
  for (std::size_t v = 0; v < local.size(); ++v) {
    const Eigen::Vector3d p = frame.rotation.transpose() * (mesh.vertices[v] - frame.center);
    local[v] = Eigen::Vector3d(p[order[0]], p[order[1]], p[order[2]]);
  }
  // Columns of half side `cell` reach at most `overshoot` beyond the box's large faces (as
  // sphere_cover's box cells do).
  const double cell = std::sqrt((2 * c * overshoot + overshoot * overshoot) / 2);
  int na = std::max(1, static_cast<int>(std::ceil(a / cell)));
  int nb = std::max(1, static_cast<int>(std::ceil(b / cell)));
  na = std::min(na, 4096), nb = std::min(nb, 4096);
  MeshCover cover;
  while (true) {
    const double ha = a / na, hb = b / nb;
    const Eigen::Vector3d half = grown(Eigen::Vector3d(ha, hb, c));
    // Per column, whether a triangle meets it: each triangle visits the columns its bounds span.
    std::vector<char> touched(static_cast<std::size_t>(na) * nb, 0);
    for (const auto& t : mesh.triangles) {
      const Eigen::Vector3d &p = local[t[0]], &q = local[t[1]], &r = local[t[2]];
      const Eigen::Vector3d lo = p.cwiseMin(q).cwiseMin(r), hi = p.cwiseMax(q).cwiseMax(r);
      const int i0 = std::clamp(static_cast<int>(std::floor((lo.x() + a) / (2 * ha))) - 1, 0, na - 1);
      const int i1 = std::clamp(static_cast<int>(std::floor((hi.x() + a) / (2 * ha))) + 1, 0, na - 1);
      const int j0 = std::clamp(static_cast<int>(std::floor((lo.y() + b) / (2 * hb))) - 1, 0, nb - 1);
      const int j1 = std::clamp(static_cast<int>(std::floor((hi.y() + b) / (2 * hb))) + 1, 0, nb - 1);
      for (int i = i0; i <= i1; ++i)
        for (int j = j0; j <= j1; ++j) {
          char& hit = touched[static_cast<std::size_t>(i) * nb + j];
          if (!hit)
            hit = triangle_meets_box(p, q, r,
                                     Eigen::Vector3d(-a + (2 * i + 1) * ha, -b + (2 * j + 1) * hb, 0), half);
        }
    }
    const long kept = std::count(touched.begin(), touched.end(), 1);
    if (kept <= max_spheres || (na == 1 && nb == 1)) {
      const double radius = half.norm();
      cover.overshoot = radius - c;
      for (int i = 0; i < na; ++i)
        for (int j = 0; j < nb; ++j) {
          if (!touched[static_cast<std::size_t>(i) * nb + j]) continue;
          const Eigen::Vector3d centre_sorted(-a + (2 * i + 1) * ha, -b + (2 * j + 1) * hb, 0);
          Eigen::Vector3d centre_box;
          for (int k = 0; k < 3; ++k) centre_box[order[k]] = centre_sorted[k];
          cover.spheres.push_back({frame.center + frame.rotation * centre_box, radius});
        }
      return cover;
    }
    na = std::max(1, static_cast<int>(std::ceil(na / 1.25)));
    nb = std::max(1, static_cast<int>(std::ceil(nb / 1.25)));
  }
}

}  // namespace simpnet::detail
