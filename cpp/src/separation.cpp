#include "separation.h"

#include <algorithm>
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

/// Distance from point p (the box's frame) to the axis-aligned box of half extents h.
double point_box_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
  return (p.cwiseAbs() - h).cwiseMax(0.0).norm();
}

/// The inner capsule (PrimitiveBound::inner) along `axis` of a shape of half length `half` and
/// radius `radius` about its origin.
Capsule inner_along(const Eigen::Vector3d& axis, double half, double radius) {
  const double r = std::min(radius, half);
  return {(half - r) * axis, -(half - r) * axis, r};
}

}  // namespace

double segment_box_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Obb& box) {
  const Eigen::Matrix3d to_local = box.axes.transpose();
  const Eigen::Vector3d p = to_local * (a - box.center), d = to_local * (b - a);
  // The distance along the segment is convex: golden-section search; every value it takes is a
  // true point's distance, so the least is never below the minimum.
  constexpr double kGolden = 0.61803398874989484820;
  constexpr int kSteps = 24;  // the bracket shrinks to 1e-5 of the segment
  double lo = 0, hi = 1, x1 = hi - kGolden * (hi - lo), x2 = lo + kGolden * (hi - lo);
  double f1 = point_box_distance(p + x1 * d, box.half), f2 = point_box_distance(p + x2 * d, box.half);
  double best = std::min({point_box_distance(p, box.half), point_box_distance(p + d, box.half), f1, f2});
  for (int i = 0; i < kSteps && best > 0; ++i) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - kGolden * (hi - lo);
      f1 = point_box_distance(p + x1 * d, box.half);
      best = std::min(best, f1);
    } else {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + kGolden * (hi - lo);
      f2 = point_box_distance(p + x2 * d, box.half);
      best = std::min(best, f2);
    }
  }
  return best;
}

PrimitiveBound local_bound(const fcl::CollisionGeometryd& geometry) {
  PrimitiveBound bound;
  auto& c = bound.capsule;
  switch (geometry.getNodeType()) {
    case fcl::GEOM_CYLINDER: {
      const auto& cylinder = static_cast<const fcl::Cylinderd&>(geometry);
      c.a = Eigen::Vector3d(0, 0, cylinder.lz / 2), c.b = -c.a;
      c.radius = cylinder.radius;
      bound.obb.half = Eigen::Vector3d(cylinder.radius, cylinder.radius, cylinder.lz / 2);
      bound.inner = inner_along(Eigen::Vector3d::UnitZ(), cylinder.lz / 2, cylinder.radius);
      bound.is_cylinder = true;
      break;
    }
    case fcl::GEOM_SPHERE: {
      const double r = static_cast<const fcl::Sphered&>(geometry).radius;
      c.radius = r;
      bound.obb.half = Eigen::Vector3d::Constant(r);
      bound.inner = c;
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
      bound.inner = inner_along(Eigen::Vector3d::Unit(k), half[k], half.minCoeff());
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
  out.inner.a = pose * bound.inner.a;
  out.inner.b = pose * bound.inner.b;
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

namespace {

/// Whether x's inner capsule reaches more than the margin into box y.
bool inner_in_box(const PrimitiveBound& x, const PrimitiveBound& y) {
  const double reach = x.inner.radius - kFilterMargin;
  return y.is_box && finite(y.obb) && reach > 0 && segment_box_distance(x.inner.a, x.inner.b, y.obb) < reach;
}

/// The point of primitive x (a box, cylinder or sphere) farthest along unit direction u.
Eigen::Vector3d support(const PrimitiveBound& x, const Eigen::Vector3d& u) {
  if (x.is_sphere) return x.capsule.a + x.capsule.radius * u;
  if (x.is_box) {
    Eigen::Vector3d p = x.obb.center;
    for (int k = 0; k < 3; ++k) p += (u.dot(x.obb.axes.col(k)) >= 0 ? 1.0 : -1.0) * x.obb.half[k] * x.obb.axes.col(k);
    return p;
  }
  // A cylinder: the end its axis points towards, then its rim towards u.
  const Eigen::Vector3d axis = x.obb.axes.col(2);
  const Eigen::Vector3d end = x.obb.center + (u.dot(axis) >= 0 ? 1.0 : -1.0) * x.obb.half.z() * axis;
  const Eigen::Vector3d across = u - u.dot(axis) * axis;
  const double n = across.norm();
  return n > 1e-12 ? Eigen::Vector3d(end + x.capsule.radius / n * across) : end;
}

/// Whether point p lies inside primitive y (a box, cylinder or sphere) by more than the margin.
bool deep_inside(const PrimitiveBound& y, const Eigen::Vector3d& p) {
  const Eigen::Vector3d local = y.obb.axes.transpose() * (p - y.obb.center);
  if (y.is_box) return ((local.cwiseAbs() - y.obb.half).array() < -kFilterMargin).all();
  if (y.is_sphere) return local.norm() < y.capsule.radius - kFilterMargin;
  return std::abs(local.z()) < y.obb.half.z() - kFilterMargin &&
         std::hypot(local.x(), local.y()) < y.capsule.radius - kFilterMargin;
}

bool convex_known(const PrimitiveBound& x) { return (x.is_box || x.is_sphere || x.is_cylinder) && finite(x.obb); }

/// A support point of x towards y inside y: towards y's nearest axis point, and along y's box
/// axes (the faces x may press on).
bool support_inside(const PrimitiveBound& x, const PrimitiveBound& y) {
  // The nearest points of the two axis segments (a box's: its longest mid-line).
  const Eigen::Vector3d dx = x.capsule.b - x.capsule.a, dy = y.capsule.b - y.capsule.a;
  const Eigen::Vector3d towards = (y.capsule.a + 0.5 * dy) - (x.capsule.a + 0.5 * dx);
  const double n = towards.norm();
  if (n > 1e-12 && deep_inside(y, support(x, towards / n))) return true;
  if (y.is_box)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d axis = y.obb.axes.col(k);
      if (deep_inside(y, support(x, axis.dot(towards) >= 0 ? axis : Eigen::Vector3d(-axis)))) return true;
    }
  return false;
}

}  // namespace

bool certainly_touch(const PrimitiveBound& x, const PrimitiveBound& y) {
  if (convex_known(x) && convex_known(y) && (support_inside(x, y) || support_inside(y, x))) return true;
  if (x.inner.radius >= 0 && y.inner.radius >= 0) {
    const double reach = x.inner.radius + y.inner.radius - kFilterMargin;
    if (reach > 0 && segment_distance_sq(x.inner.a, x.inner.b, y.inner.a, y.inner.b) < reach * reach) return true;
  }
  if (inner_in_box(x, y) || inner_in_box(y, x)) return true;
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
