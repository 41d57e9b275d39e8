#include "simpnet/collision_checker.h"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>

#include <atomic>
#include <mutex>

#include "fcl_shapes.h"
#include "robot_impl.h"
#include "simpnet/motion.h"

namespace simpnet {
namespace {

/// Scratch space for one check in flight: posed robot primitives, link frames, a state buffer.
struct Context {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<Eigen::Isometry3d> frames;
  Config state;
};

struct SceneHit {
  bool hit = false;
};

bool scene_callback(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
  auto* result = static_cast<SceneHit*>(data);
  if (!result->hit && detail::objects_touch(*a, *b)) result->hit = true;
  return result->hit;  // true stops the broadphase traversal
}

}  // namespace

struct CollisionChecker::Impl {
  Robot robot;
  Scene scene;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  mutable std::mutex pool_mutex;
  mutable std::vector<std::unique_ptr<Context>> pool;
  mutable std::atomic<std::uint64_t> state_checks{0}, motion_checks{0};

  Impl(const Robot& r, const Scene& s) : robot(r), scene(s) {
    std::vector<fcl::CollisionObjectd*> raw;
    for (const auto& o : scene.obstacles()) {
      auto object = std::make_unique<fcl::CollisionObjectd>(detail::make_geometry(o));
      object->setTransform(o.orientation.toRotationMatrix(), o.center);
      object->computeAABB();
      raw.push_back(object.get());
      obstacles.push_back(std::move(object));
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
    }
  }

  bool scene_free(Context& c) const {
    if (obstacles.empty()) return true;
    for (auto& object : c.objects) {
      SceneHit hit;
      manager.collide(object.get(), &hit, scene_callback);
      if (hit.hit) return false;
    }
    return true;
  }

  bool self_free(Context& c) const {
    for (const auto& [a, b] : robot.impl().self_pairs) {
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
    double sq = 0;
    for (int j = 0; j < dof; ++j) sq += (b[j] - a[j]) * (b[j] - a[j]);
    const int n = segment_steps(std::sqrt(sq), resolution);
    if (!valid(c, a) || !valid(c, b)) return false;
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
  check_positive(resolution, "resolution");
  Impl::Lease context(*impl_);
  return impl_->motion_valid(*context, a.data(), b.data(), resolution);
}

int CollisionChecker::first_invalid_segment(const Path& path, double resolution) const {
  check_path_shape(path, impl_->robot.dof(), "path");
  check_positive(resolution, "resolution");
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
