// The exact collision backend: FCL narrow phase against the URDF primitives, a dynamic AABB
// tree over the obstacles, and a conservative capsule filter in front of both.
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>

#include <cmath>
#include <limits>

#include "collision_backend.h"
#include "fcl_shapes.h"
#include "robot_impl.h"

namespace simpnet::detail {
namespace {

/// A capsule (the points within `radius` of the segment a-b) that contains a primitive. Testing
/// two of them is a few dozen flops, so the exact FCL narrow phase runs only on pairs that may
/// touch: a conservative filter, it never changes a verdict.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = std::numeric_limits<double>::infinity();  // unknown shape: always "may touch"
};

/// Clearance below which the filter defers to FCL (well above the rounding of the tests here,
/// and above GJK's own tolerance, so FCL's verdict on near-touching pairs is kept).
constexpr double kFilterMargin = 1e-5;

/// The bounding capsule of a primitive in its own frame (a box: along its longest side).
Capsule local_capsule(const fcl::CollisionGeometryd& geometry) {
  Capsule c;
  switch (geometry.getNodeType()) {
    case fcl::GEOM_CYLINDER: {
      const auto& cylinder = static_cast<const fcl::Cylinderd&>(geometry);
      c.a = Eigen::Vector3d(0, 0, cylinder.lz / 2), c.b = -c.a;
      c.radius = cylinder.radius;
      break;
    }
    case fcl::GEOM_SPHERE:
      c.radius = static_cast<const fcl::Sphered&>(geometry).radius;
      break;
    case fcl::GEOM_BOX: {
      const Eigen::Vector3d half = static_cast<const fcl::Boxd&>(geometry).side / 2;
      Eigen::Index k;
      half.maxCoeff(&k);
      c.a[k] = half[k], c.b[k] = -half[k];
      c.radius = std::sqrt(half.squaredNorm() - half[k] * half[k]);
      break;
    }
    default:
      break;
  }
  return c;
}

double clamp01(double x) { return x < 0 ? 0 : (x > 1 ? 1 : x); }

/// Squared distance between the segments p1-q1 and p2-q2 (Ericson, Real-Time Collision
/// Detection, 5.1.9).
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

/// What the filter knows of an obstacle: a box is tested exactly in its own frame (the capsule
/// against the box grown by the capsule radius), the other shapes by their bounding capsule.
struct ObstacleBound {
  bool is_box = false;
  Eigen::Matrix3d to_local = Eigen::Matrix3d::Identity();
  Eigen::Vector3d center = Eigen::Vector3d::Zero(), half = Eigen::Vector3d::Zero();
  Capsule capsule;

  /// False only when the capsule certainly misses the obstacle.
  bool may_touch(const Capsule& c) const {
    if (!is_box) return capsules_may_touch(capsule, c);
    if (!std::isfinite(c.radius)) return true;
    // Separating-axis test of a segment against an axis-aligned box (Ericson 5.3.3), in the
    // box frame, the box grown by the capsule radius on every side.
    const Eigen::Vector3d e = half.array() + (c.radius + kFilterMargin);
    const Eigen::Vector3d m = to_local * ((c.a + c.b) / 2 - center);
    const Eigen::Vector3d d = to_local * ((c.b - c.a) / 2);
    Eigen::Vector3d ad = d.cwiseAbs();
    if ((m.cwiseAbs().array() > (e + ad).array()).any()) return false;
    ad.array() += 1e-12;  // near-axis-parallel segments: keep the cross-axis tests honest
    if (std::abs(m.y() * d.z() - m.z() * d.y()) > e.y() * ad.z() + e.z() * ad.y()) return false;
    if (std::abs(m.z() * d.x() - m.x() * d.z()) > e.x() * ad.z() + e.z() * ad.x()) return false;
    if (std::abs(m.x() * d.y() - m.y() * d.x()) > e.x() * ad.y() + e.y() * ad.x()) return false;
    return true;
  }
};

ObstacleBound obstacle_bound(const Obstacle& o, const fcl::CollisionGeometryd& geometry) {
  ObstacleBound bound;
  const Eigen::Matrix3d rotation = o.orientation.toRotationMatrix();
  if (o.type == Obstacle::Type::Box) {
    bound.is_box = true;
    bound.to_local = rotation.transpose();
    bound.center = o.center;
    bound.half = o.size / 2;
  } else {
    const Capsule local = local_capsule(geometry);
    bound.capsule.a = rotation * local.a + o.center;
    bound.capsule.b = rotation * local.b + o.center;
    bound.capsule.radius = local.radius;
  }
  return bound;
}

/// Scratch space for one check in flight: posed robot primitives, their bounding capsules and
/// the link frames.
struct FclScratch : BackendScratch {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<Capsule> capsules;
  std::vector<Eigen::Isometry3d> frames;
};

/// One robot primitive against the broadphase of obstacles (each carries its ObstacleBound as
/// FCL user data).
struct SceneQuery {
  const fcl::CollisionObjectd* robot_object = nullptr;
  const Capsule* capsule = nullptr;
  bool hit = false;
};

bool scene_callback(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
  auto* query = static_cast<SceneQuery*>(data);
  const fcl::CollisionObjectd* obstacle = a == query->robot_object ? b : a;
  const auto* bound = static_cast<const ObstacleBound*>(obstacle->getUserData());
  if (!query->hit && (!bound || bound->may_touch(*query->capsule)) && objects_touch(*a, *b))
    query->hit = true;
  return query->hit;  // true stops the broadphase traversal
}


class FclBackend final : public CollisionBackend {
 public:
  FclBackend(const Robot& r, const Scene& scene) : robot(r) {
    std::vector<fcl::CollisionObjectd*> raw;
    obstacle_bounds.reserve(scene.obstacles().size());  // stable addresses for the user data
    for (const auto& o : scene.obstacles()) {
      auto object = std::make_unique<fcl::CollisionObjectd>(make_geometry(o));
      object->setTransform(o.orientation.toRotationMatrix(), o.center);
      object->computeAABB();
      obstacle_bounds.push_back(obstacle_bound(o, *object->collisionGeometry()));
      object->setUserData(&obstacle_bounds.back());
      raw.push_back(object.get());
      obstacles.push_back(std::move(object));
    }
    for (const auto& prim : robot.impl().primitives) {
      Capsule c = local_capsule(*prim.geometry);
      c.a = prim.origin * c.a, c.b = prim.origin * c.b;
      local_capsules.push_back(c);
    }
    manager.registerObjects(raw);
    manager.setup();
  }

  int batch_width() const override { return 1; }

  std::unique_ptr<BackendScratch> make_scratch() const override {
    auto scratch = std::make_unique<FclScratch>();
    for (const auto& prim : robot.impl().primitives)
      scratch->objects.push_back(std::make_unique<fcl::CollisionObjectd>(prim.geometry));
    scratch->capsules.resize(local_capsules.size());
    scratch->frames.resize(robot.links().size());
    return scratch;
  }

  void pose(BackendScratch& scratch, const double* q, int /*count: always 1*/) const override {
    auto& c = static_cast<FclScratch&>(scratch);
    robot.link_frames(q, c.frames.data());
    const auto& prims = robot.impl().primitives;
    for (std::size_t p = 0; p < prims.size(); ++p) {
      const Eigen::Isometry3d pose = c.frames[prims[p].link] * prims[p].origin;
      c.objects[p]->setTransform(pose.linear(), pose.translation());
      c.objects[p]->computeAABB();
      const Eigen::Isometry3d& frame = c.frames[prims[p].link];
      c.capsules[p].a = frame * local_capsules[p].a;
      c.capsules[p].b = frame * local_capsules[p].b;
      c.capsules[p].radius = local_capsules[p].radius;
    }
  }

  bool scene_free(BackendScratch& scratch, int /*i*/) const override {
    auto& c = static_cast<FclScratch&>(scratch);
    if (obstacles.empty()) return true;
    for (std::size_t p = 0; p < c.objects.size(); ++p) {
      SceneQuery query;
      query.robot_object = c.objects[p].get();
      query.capsule = &c.capsules[p];
      manager.collide(c.objects[p].get(), &query, scene_callback);
      if (query.hit) return false;
    }
    return true;
  }

  bool self_free(BackendScratch& scratch, int /*i*/) const override {
    auto& c = static_cast<FclScratch&>(scratch);
    for (const auto& [a, b] : robot.impl().self_pairs) {
      if (!capsules_may_touch(c.capsules[a], c.capsules[b])) continue;
      const auto& oa = *c.objects[a];
      const auto& ob = *c.objects[b];
      if (oa.getAABB().overlap(ob.getAABB()) && objects_touch(oa, ob)) return false;
    }
    return true;
  }

 private:
  Robot robot;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;
  std::vector<ObstacleBound> obstacle_bounds;  ///< user data of `obstacles`, same order
  std::vector<Capsule> local_capsules;         ///< per robot primitive, in its link frame
  // The broadphase's collide() is const and reads only: shared by every thread.
  fcl::DynamicAABBTreeCollisionManagerd manager;
};

}  // namespace

std::unique_ptr<CollisionBackend> make_fcl_backend(const Robot& robot, const Scene& scene) {
  return std::make_unique<FclBackend>(robot, scene);
}

}  // namespace simpnet::detail
