#pragma once
// Private: conservative separation tests of posed primitives, in double precision. Each is a
// few dozen flops and answers "certainly apart" or "may touch"; the exact FCL narrow phase
// (GJK) runs only on pairs that may touch, so a filter never changes a verdict. Both collision
// backends use them: the FCL backend in front of every narrow-phase call, the spheres backend
// in front of the exact confirmation of a sphere contact.
#include <fcl/fcl.h>

#include <limits>

#include "simpnet/types.h"

namespace simpnet::detail {

/// Clearance below which the filters defer to FCL (well above the rounding of the tests here,
/// and above GJK's own tolerance, so FCL's verdict on near-touching pairs is kept).
inline constexpr double kFilterMargin = 1e-5;

/// The points within `radius` of the segment a-b. Infinite radius: an unknown shape.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = std::numeric_limits<double>::infinity();
};

/// An oriented box: centre, the box's axes as the columns of `axes`, half extents. Infinite
/// half extents: an unknown shape.
struct Obb {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
};

/// What the filters know of one primitive: a capsule and a box that contain it, and whether it
/// is a box (then `obb` is the primitive itself and a capsule is tested against it exactly).
struct PrimitiveBound {
  Capsule capsule;
  /// A capsule inside the primitive (a sphere: itself; a cylinder: along its axis, its radius
  /// or half its length if less, ends pulled in by that radius; a box: along its longest side,
  /// its smallest half extent): a contact of two of them, or of one with a box, is certain.
  /// Radius < 0: none known (a mesh, an unknown shape).
  Capsule inner{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), -1};
  Obb obb;
  bool is_box = false;
  bool is_sphere = false;
  bool is_cylinder = false;  ///< then `capsule` is its axis and radius, `obb` its box
  /// A mesh: the capsule's segment need not lie inside it (an L's bounding-box mid-line runs
  /// through empty space), so it never makes a contact certain.
  bool is_mesh = false;
};

/// The bound of an FCL primitive in its own frame (box, cylinder and sphere known; a mesh gets
/// its bounding box; any other geometry the infinite bound: always "may touch").
PrimitiveBound local_bound(const fcl::CollisionGeometryd& geometry);
/// `bound` carried into the frame `pose`.
PrimitiveBound transformed(const PrimitiveBound& bound, const Eigen::Isometry3d& pose);

/// Distance from the segment a-b to `box` (0 when they meet), to within about 1e-5 of the
/// segment's length, never below the true distance (it is the distance of a point on it).
double segment_box_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Obb& box);
/// Squared distance between the segments p1-q1 and p2-q2.
double segment_distance_sq(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                           const Eigen::Vector3d& p2, const Eigen::Vector3d& q2);
bool capsules_may_touch(const Capsule& x, const Capsule& y);
/// The capsule against the box grown by the capsule radius on every side (a superset of their
/// Minkowski sum): a separating-axis test of a segment and a box.
bool capsule_may_touch_box(const Capsule& c, const Obb& box);
/// Separating-axis test of two oriented boxes (15 axes).
bool obbs_may_touch(const Obb& x, const Obb& y);
/// False only when some filter proves the two primitives apart.
bool may_touch(const PrimitiveBound& x, const PrimitiveBound& y);
/// True only when the two primitives certainly overlap (by more than kFilterMargin): the
/// segment of x's capsule (inside x: a cylinder's axis, a sphere's centre, a box's mid-line)
/// passes through box y shrunk by the margin, or their inner capsules overlap, or x's inner
/// capsule reaches into box y (either way round), or a support point of one (the point of it
/// farthest towards the other, along the line between their nearest axis points and, against
/// a box, along the box's axes) lies inside the other shrunk by the margin. Decides most
/// contacts without GJK: inner capsules the deep ones along a side, support points the shallow
/// ones at an end cap's rim or a box's face.
bool certainly_touch(const PrimitiveBound& x, const PrimitiveBound& y);

}  // namespace simpnet::detail
