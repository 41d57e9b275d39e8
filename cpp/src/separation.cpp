#include "separation.h"

#include <cmath>

namespace simpnet::detail {
namespace {

double clamp01(double x) { return x < 0 ? 0 : (x > 1 ? 1 : x); }

bool finite(const Obb& b) { return b.half.allFinite(); }

/// Separating-axis test of the segment a-b against `box` with every half extent grown by
/// `grow` (negative: shrunk); false when the segment certainly misses it (Ericson 5.3.3).
bool segment_may_hit_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Obb& box, double grow) {
  const Eigen::Vector3d e = box.half.array() + grow;
  if ((e.array() <= 0).any()) return false;
  const Eigen::Matrix3d to_local = box.axes.transpose();
  const Eigen::Vector3d m = to_local * ((a + b) / 2 - box.center);
  const Eigen::Vector3d d = to_local * ((b - a) / 2);
  Eigen::Vector3d ad = d.cwiseAbs();
  if ((m.cwiseAbs().array() > (e + ad).array()).any()) return false;
  ad.array() += 1e-12;  // near-axis-parallel segments: keep the cross-axis tests honest
  if (std::abs(m.y() * d.z() - m.z() * d.y()) > e.y() * ad.z() + e.z() * ad.y()) return false;
  if (std::abs(m.z() * d.x() - m.x() * d.z()) > e.x() * ad.z() + e.z() * ad.x()) return false;
  if (std::abs(m.x() * d.y() - m.y() * d.x()) > e.x() * ad.y() + e.y() * ad.x()) return false;
  return true;
}

}  // namespace

PrimitiveBound local_bound(const fcl::CollisionGeometryd& geometry) {
  PrimitiveBound bound;
  auto& c = bound.capsule;
  switch (geometry.getNodeType()) {
    case fcl::GEOM_CYLINDER: {
      const auto& cylinder = static_cast<const fcl::Cylinderd&>(geometry);
      c.a = Eigen::Vector3d(0, 0, cylinder.lz / 2), c.b = -c.a;
      c.radius = cylinder.radius;
      bound.obb.half = Eigen::Vector3d(cylinder.radius, cylinder.radius, cylinder.lz / 2);
      break;
    }
    case fcl::GEOM_SPHERE: {
      const double r = static_cast<const fcl::Sphered&>(geometry).radius;
      c.radius = r;
      bound.obb.half = Eigen::Vector3d::Constant(r);
      bound.is_sphere = true;
      break;
    }
    case fcl::GEOM_BOX: {
      // The capsule along the longest side, through the middle of the other two.
      const Eigen::Vector3d half = static_cast<const fcl::Boxd&>(geometry).side / 2;
      Eigen::Index k;
      half.maxCoeff(&k);
      c.a[k] = half[k], c.b[k] = -half[k];
      c.radius = std::sqrt(half.squaredNorm() - half[k] * half[k]);
      bound.obb.half = half;
      bound.is_box = true;
      break;
    }
    default:
      // A mesh (BVH): its local bounding box, and the capsule along that box's longest side.
      if (geometry.getObjectType() == fcl::OT_BVH) {
        const Eigen::Vector3d centre = geometry.aabb_local.center();
        const Eigen::Vector3d half = (geometry.aabb_local.max_ - geometry.aabb_local.min_) / 2;
        Eigen::Index k;
        half.maxCoeff(&k);
        c.a = centre, c.b = centre;
        c.a[k] += half[k], c.b[k] -= half[k];
        c.radius = std::sqrt(half.squaredNorm() - half[k] * half[k]);
        bound.obb.center = centre;
        bound.obb.half = half;
        bound.is_mesh = true;
      }
      break;
  }
  return bound;
}

PrimitiveBound transformed(const PrimitiveBound& bound, const Eigen::Isometry3d& pose) {
  PrimitiveBound out = bound;
  out.capsule.a = pose * bound.capsule.a;
  out.capsule.b = pose * bound.capsule.b;
  out.obb.center = pose * bound.obb.center;
  out.obb.axes = pose.linear() * bound.obb.axes;
  return out;
}

// Ericson, Real-Time Collision Detection, 5.1.9.
double segment_distance_sq(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                           const Eigen::Vector3d& p2, const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kTiny = 1e-18;
  double s = 0, t = 0;
  if (a <= kTiny && e <= kTiny) return r.squaredNorm();
  if (a <= kTiny) {
    t = clamp01(f / e);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = clamp01(-c / a);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      // Near-parallel segments: any s does, the distance hardly varies along them.
      s = denom > 1e-12 * a * e ? clamp01((b * f - c * e) / denom) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0, s = clamp01(-c / a);
      } else if (t > 1) {
        t = 1, s = clamp01((b - c) / a);
      }
    }
  }
  return (p1 + s * d1 - p2 - t * d2).squaredNorm();
}

bool capsules_may_touch(const Capsule& x, const Capsule& y) {
  const double reach = x.radius + y.radius + kFilterMargin;
  return !(reach < std::numeric_limits<double>::infinity()) ||
         segment_distance_sq(x.a, x.b, y.a, y.b) <= reach * reach;
}

bool capsule_may_touch_box(const Capsule& c, const Obb& box) {
  if (!std::isfinite(c.radius) || !finite(box)) return true;
  return segment_may_hit_box(c.a, c.b, box, c.radius + kFilterMargin);
}

bool certainly_touch(const PrimitiveBound& x, const PrimitiveBound& y) {
  // An unknown shape or a mesh: no segment known to lie inside it.
  if (!std::isfinite(x.capsule.radius) || x.is_mesh) return false;
  // The segment test is conservative towards "hit" only through its 1e-12 guard, far below
  // the margin the box was shrunk by.
  if (y.is_box) return finite(y.obb) && segment_may_hit_box(x.capsule.a, x.capsule.b, y.obb, -kFilterMargin);
  if (y.is_sphere) {
    const double reach = y.capsule.radius - kFilterMargin;
    return reach > 0 && segment_distance_sq(x.capsule.a, x.capsule.b, y.capsule.a, y.capsule.a) < reach * reach;
  }
  return false;
}

// Ericson 4.4.1: the 15 candidate axes, each with the margin added to the projected radii.
bool obbs_may_touch(const Obb& x, const Obb& y) {
  if (!finite(x) || !finite(y)) return true;
  const Eigen::Matrix3d R = x.axes.transpose() * y.axes;  // y's axes in x's frame
  const Eigen::Vector3d t = x.axes.transpose() * (y.center - x.center);
  // The epsilon keeps the edge-edge axes honest when two edges are near parallel (their cross
  // product is near zero and the test degenerates).
  const Eigen::Matrix3d A = R.cwiseAbs().array() + 1e-9;
  const Eigen::Vector3d& a = x.half;
  const Eigen::Vector3d& b = y.half;
  constexpr double m = kFilterMargin;
  for (int i = 0; i < 3; ++i)
    if (std::abs(t[i]) > a[i] + b.dot(A.row(i)) + m) return false;
  for (int j = 0; j < 3; ++j)
    if (std::abs(t.dot(R.col(j))) > a.dot(A.col(j)) + b[j] + m) return false;
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = a[i1] * A(i2, j) + a[i2] * A(i1, j);
      const double rb = b[j1] * A(i, j2) + b[j2] * A(i, j1);
      if (std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j)) > ra + rb + m) return false;
    }
  }
  return true;
}

bool may_touch(const PrimitiveBound& x, const PrimitiveBound& y) {
  if (!capsules_may_touch(x.capsule, y.capsule)) return false;
  if (y.is_box && !capsule_may_touch_box(x.capsule, y.obb)) return false;
  if (x.is_box && !capsule_may_touch_box(y.capsule, x.obb)) return false;
  return obbs_may_touch(x.obb, y.obb);
}

}  // namespace simpnet::detail
