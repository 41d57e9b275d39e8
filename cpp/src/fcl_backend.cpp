// The exact collision backend: FCL narrow phase against the URDF primitives, a dynamic AABB
// tree over the obstacles, and the conservative separation filters (separation.h) in front of
// every narrow-phase call.
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>

#include "collision_backend.h"
#include "fcl_shapes.h"
#include "robot_impl.h"
#include "separation.h"

namespace simpnet::detail {
namespace {

/// Scratch space for one check in flight: posed robot primitives, their bounds and the link
/// frames.
struct FclScratch : BackendScratch {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<PrimitiveBound> bounds;
  std::vector<Eigen::Isometry3d> frames;
};

/// One robot primitive against the broadphase of obstacles (each carries its PrimitiveBound,
/// world frame, as FCL user data).
struct SceneQuery {
  const fcl::CollisionObjectd* robot_object = nullptr;
  const PrimitiveBound* bound = nullptr;
  bool hit = false;
};

bool scene_callback(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
  auto* query = static_cast<SceneQuery*>(data);
  const fcl::CollisionObjectd* obstacle = a == query->robot_object ? b : a;
  const auto* bound = static_cast<const PrimitiveBound*>(obstacle->getUserData());
  // The filters first (most broadphase pairs are apart), then the certain contacts, then GJK.
  if (!query->hit) {
    if (!bound)
      query->hit = objects_touch(*a, *b);
    else if (may_touch(*query->bound, *bound))
      query->hit = certainly_touch(*query->bound, *bound) || objects_touch(*a, *b);
  }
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
      obstacle_bounds.push_back(transformed(local_bound(*object->collisionGeometry()), o.pose()));
      object->setUserData(&obstacle_bounds.back());
      raw.push_back(object.get());
      obstacles.push_back(std::move(object));
    }
    for (const auto& prim : robot.impl().primitives)
      local_bounds.push_back(transformed(local_bound(*prim.geometry), prim.origin));
    manager.registerObjects(raw);
    manager.setup();
  }

  int batch_width() const override { return 1; }

  std::unique_ptr<BackendScratch> make_scratch() const override {
    auto scratch = std::make_unique<FclScratch>();
    for (const auto& prim : robot.impl().primitives)
      scratch->objects.push_back(std::make_unique<fcl::CollisionObjectd>(prim.geometry));
    scratch->bounds.resize(local_bounds.size());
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
      c.bounds[p] = transformed(local_bounds[p], c.frames[prims[p].link]);
    }
  }

  bool scene_free(BackendScratch& scratch, int /*i*/) const override {
    auto& c = static_cast<FclScratch&>(scratch);
    if (obstacles.empty()) return true;
    for (std::size_t p = 0; p < c.objects.size(); ++p) {
      SceneQuery query;
      query.robot_object = c.objects[p].get();
      query.bound = &c.bounds[p];
      manager.collide(c.objects[p].get(), &query, scene_callback);
      if (query.hit) return false;
    }
    return true;
  }

  bool self_free(BackendScratch& scratch, int /*i*/) const override {
    auto& c = static_cast<FclScratch&>(scratch);
    for (const auto& [a, b] : robot.impl().self_pairs) {
      if (!may_touch(c.bounds[a], c.bounds[b])) continue;
      if (certainly_touch(c.bounds[a], c.bounds[b])) return false;
      const auto& oa = *c.objects[a];
      const auto& ob = *c.objects[b];
      if (oa.getAABB().overlap(ob.getAABB()) && objects_touch(oa, ob)) return false;
    }
    return true;
  }

 private:
  Robot robot;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;
  std::vector<PrimitiveBound> obstacle_bounds;  ///< user data of `obstacles`, same order
  std::vector<PrimitiveBound> local_bounds;     ///< per robot primitive, in its link frame
  // The broadphase's collide() is const and reads only: shared by every thread.
  fcl::DynamicAABBTreeCollisionManagerd manager;
};

}  // namespace

std::unique_ptr<CollisionBackend> make_fcl_backend(const Robot& robot, const Scene& scene) {
  return std::make_unique<FclBackend>(robot, scene);
}

}  // namespace simpnet::detail
