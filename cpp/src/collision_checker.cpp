#include "simpnet/collision_checker.h"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

#include "fcl_shapes.h"
#include "robot_impl.h"
#include "simpnet/motion.h"

namespace simpnet {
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

/// Scratch space for one check in flight: posed robot primitives and their bounding capsules,
/// link frames, a state buffer.
struct Context {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<Capsule> capsules;
  std::vector<Eigen::Isometry3d> frames;
  Config state;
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
  if (!query->hit && (!bound || bound->may_touch(*query->capsule)) && detail::objects_touch(*a, *b))
    query->hit = true;
  return query->hit;  // true stops the broadphase traversal
}

}  // namespace

struct CollisionChecker::Impl {
  Robot robot;
  Scene scene;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;
  std::vector<ObstacleBound> obstacle_bounds;  ///< user data of `obstacles`, same order
  std::vector<Capsule> local_capsules;         ///< per robot primitive, in its link frame
  fcl::DynamicAABBTreeCollisionManagerd manager;
  mutable std::mutex pool_mutex;
  mutable std::vector<std::unique_ptr<Context>> pool;
  mutable std::atomic<std::uint64_t> state_checks{0}, motion_checks{0};

  Impl(const Robot& r, const Scene& s) : robot(r), scene(s) {
    std::vector<fcl::CollisionObjectd*> raw;
    obstacle_bounds.reserve(scene.obstacles().size());  // stable addresses for the user data
    for (const auto& o : scene.obstacles()) {
      auto object = std::make_unique<fcl::CollisionObjectd>(detail::make_geometry(o));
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

  /// RAII loan of a scratch context from the pool.
  class Lease {
   public:
    explicit Lease(const Impl& impl) : impl_(impl) {
      {
        std::lock_guard<std::mutex> lock(impl_.pool_mutex);
        if (!impl_.pool.empty()) {
          context_ = std::move(impl_.pool.back());
          impl_.pool.pop_back();
        }
      }
      if (!context_) context_ = impl_.make_context();
    }
    ~Lease() {
      std::lock_guard<std::mutex> lock(impl_.pool_mutex);
      impl_.pool.push_back(std::move(context_));
    }
    Context& operator*() { return *context_; }
    Context* operator->() { return context_.get(); }

   private:
    const Impl& impl_;
    std::unique_ptr<Context> context_;
  };

  std::unique_ptr<Context> make_context() const {
    auto context = std::make_unique<Context>();
    for (const auto& prim : robot.impl().primitives)
      context->objects.push_back(std::make_unique<fcl::CollisionObjectd>(prim.geometry));
    context->capsules.resize(local_capsules.size());
    context->frames.resize(robot.links().size());
    context->state.resize(robot.dof());
    return context;
  }

  void pose_robot(Context& c, const double* q) const {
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

  bool scene_free(Context& c) const {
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

  bool self_free(Context& c) const {
    for (const auto& [a, b] : robot.impl().self_pairs) {
      if (!capsules_may_touch(c.capsules[a], c.capsules[b])) continue;
      const auto& oa = *c.objects[a];
      const auto& ob = *c.objects[b];
      if (oa.getAABB().overlap(ob.getAABB()) && detail::objects_touch(oa, ob)) return false;
    }
    return true;
  }

  bool in_bounds(const double* q) const {
    const Config& lo = robot.lower();
    const Config& hi = robot.upper();
    for (int j = 0; j < robot.dof(); ++j)
      if (!(q[j] >= lo[j] && q[j] <= hi[j])) return false;  // NaN fails too
    return true;
  }

  bool valid(Context& c, const double* q) const {
    state_checks.fetch_add(1, std::memory_order_relaxed);
    if (!in_bounds(q)) return false;
    pose_robot(c, q);
    return scene_free(c) && self_free(c);
  }

  /// States k = 0..n of a -> b in bisection order (both ends first), no allocation.
  bool motion_valid(Context& c, const double* a, const double* b, double resolution) const {
    motion_checks.fetch_add(1, std::memory_order_relaxed);
    const int dof = robot.dof();
    // Ends first: a valid end is inside the bounds, so the step count below stays finite even
    // when an end is far out (e.g. a sampler's wild proposal).
    if (!valid(c, a) || !valid(c, b)) return false;
    double sq = 0;
    for (int j = 0; j < dof; ++j) sq += (b[j] - a[j]) * (b[j] - a[j]);
    const int n = segment_steps(std::sqrt(sq), resolution);
    int stride = 1;
    while (stride * 2 < n) stride *= 2;
    for (; stride >= 1; stride /= 2)
      for (int k = stride; k < n; k += 2 * stride) {  // odd multiples of stride: not yet seen
        const double t = static_cast<double>(k) / n;
        for (int j = 0; j < dof; ++j) c.state[j] = a[j] + t * (b[j] - a[j]);
        if (!valid(c, c.state.data())) return false;
      }
    return true;
  }
};

CollisionChecker::CollisionChecker(const Robot& robot, const Scene& scene)
    : impl_(std::make_unique<Impl>(robot, scene)) {}
CollisionChecker::~CollisionChecker() = default;

const Robot& CollisionChecker::robot() const { return impl_->robot; }
const Scene& CollisionChecker::scene() const { return impl_->scene; }

bool CollisionChecker::is_valid(const double* q) const {
  Impl::Lease context(*impl_);
  return impl_->valid(*context, q);
}

bool CollisionChecker::is_valid(const Config& q) const {
  impl_->robot.check_config(q, "q");
  return is_valid(q.data());
}

bool CollisionChecker::is_collision_free_with_scene(const Config& q) const {
  impl_->robot.check_config(q, "q");
  Impl::Lease context(*impl_);
  impl_->pose_robot(*context, q.data());
  return impl_->scene_free(*context);
}

bool CollisionChecker::is_self_collision_free(const Config& q) const {
  impl_->robot.check_config(q, "q");
  Impl::Lease context(*impl_);
  impl_->pose_robot(*context, q.data());
  return impl_->self_free(*context);
}

std::vector<bool> CollisionChecker::is_valid_batch(const RowMatrix& qs) const {
  check_path_shape(qs, impl_->robot.dof(), "q");
  Impl::Lease context(*impl_);
  std::vector<bool> out(qs.rows());
  for (Eigen::Index i = 0; i < qs.rows(); ++i) out[i] = impl_->valid(*context, qs.row(i).data());
  return out;
}

bool CollisionChecker::check_motion(const Config& a, const Config& b, double resolution) const {
  impl_->robot.check_config(a, "q0");
  impl_->robot.check_config(b, "q1");
  check_resolution(resolution, "resolution");
  Impl::Lease context(*impl_);
  return impl_->motion_valid(*context, a.data(), b.data(), resolution);
}

int CollisionChecker::first_invalid_segment(const Path& path, double resolution) const {
  check_path_shape(path, impl_->robot.dof(), "path");
  check_resolution(resolution, "resolution");
  Impl::Lease context(*impl_);
  if (path.rows() == 1) return impl_->valid(*context, path.row(0).data()) ? -1 : 0;
  for (Eigen::Index i = 1; i < path.rows(); ++i)
    if (!impl_->motion_valid(*context, path.row(i - 1).data(), path.row(i).data(), resolution))
      return static_cast<int>(i - 1);
  return -1;
}

bool CollisionChecker::check_path(const Path& path, double resolution) const {
  return first_invalid_segment(path, resolution) < 0;
}

CheckCounters CollisionChecker::counters() const {
  return {impl_->state_checks.load(), impl_->motion_checks.load()};
}

void CollisionChecker::reset_counters() {
  impl_->state_checks = 0;
  impl_->motion_checks = 0;
}

}  // namespace simpnet
