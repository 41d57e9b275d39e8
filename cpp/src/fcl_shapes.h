#pragma once
// Private: FCL geometry for shapes (link primitives and obstacles), and the one narrow-phase
// request every check uses.
#include <fcl/fcl.h>

#include <memory>

#include "simpnet/shape.h"

namespace simpnet::detail {

std::shared_ptr<fcl::CollisionGeometryd> make_geometry(const Shape& shape);

/// Boolean request: first contact only, the libccd-free GJK solver.
inline fcl::CollisionRequestd boolean_request() {
  fcl::CollisionRequestd request(1, false);
  request.gjk_solver_type = fcl::GST_INDEP;
  return request;
}

/// True when the two posed objects touch.
inline bool objects_touch(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  static const fcl::CollisionRequestd request = boolean_request();
  fcl::CollisionResultd result;
  return fcl::collide(&a, &b, request, result) > 0;
}

/// objects_touch in either argument order. GJK may differ on a grazing contact (< 1 um deep)
/// with the order, and the FCL backend's broadphase passes either; a contact either order sees
/// counts.
inline bool objects_touch_either(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  return objects_touch(a, b) || objects_touch(b, a);
}

}  // namespace simpnet::detail
