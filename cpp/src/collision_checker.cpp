#include "simpnet/collision_checker.h"

#include <atomic>
#include <cmath>
#include <mutex>
#include <vector>

#include "collision_backend.h"
#include "simpnet/interrupt.h"
#include "simpnet/motion.h"

namespace simpnet {
namespace {

/// Scratch space for one check in flight: the backend's and a buffer of batch states.
struct Context {
  std::unique_ptr<detail::BackendScratch> backend;
  std::vector<double> states;  ///< batch_width x dof, row-major
};

std::unique_ptr<detail::CollisionBackend> make_backend(const Robot& robot, const Scene& scene,
                                                       const std::string& name) {
  if (name == "fcl") return detail::make_fcl_backend(robot, scene);
  if (name == "spheres") return detail::make_sphere_backend(robot, scene);
  throw std::invalid_argument("backend: expected 'fcl' or 'spheres', got '" + name + "'");
}

}  // namespace

struct CollisionChecker::Impl {
  Robot robot;
  Scene scene;
  std::string backend_name;
  std::unique_ptr<detail::CollisionBackend> backend;
  int width;
  mutable std::mutex pool_mutex;
  mutable std::vector<std::unique_ptr<Context>> pool;
  mutable std::atomic<std::uint64_t> state_checks{0}, motion_checks{0};

  Impl(const Robot& r, const Scene& s, const std::string& name)
      : robot(r), scene(s), backend_name(name), backend(make_backend(robot, scene, name)),
        width(backend->batch_width()) {}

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
      if (!context_) {
        context_ = std::make_unique<Context>();
        context_->backend = impl_.backend->make_scratch();
        context_->states.resize(static_cast<std::size_t>(impl_.width) * impl_.robot.dof());
      }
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

  bool in_bounds(const double* q) const {
    const Config& lo = robot.lower();
    const Config& hi = robot.upper();
    for (int j = 0; j < robot.dof(); ++j)
      if (!(q[j] >= lo[j] && q[j] <= hi[j])) return false;  // NaN fails too
    return true;
  }

  /// State i of the posed batch: counted, then decided by the backend's screen of the batch
  /// or, for its suspects, by the obstacle then the self tests.
  bool posed_valid(Context& c, int i, const detail::CollisionBackend::Screen& screen = {~0u, 0u}) const {
    state_checks.fetch_add(1, std::memory_order_relaxed);
    if ((screen.invalid >> i) & 1u) return false;
    return !((screen.suspects >> i) & 1u) ||
           (backend->scene_free(*c.backend, i) && backend->self_free(*c.backend, i));
  }

  bool valid(Context& c, const double* q) const {
    if (!in_bounds(q)) {
      state_checks.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    backend->pose(*c.backend, q, 1);
    return posed_valid(c, 0);
  }

  /// States k (of 0..n, t = k / n; k = n is b exactly) listed in `ks`: posed together, tested
  /// in order, stopping at the first invalid one.
  bool batch_valid(Context& c, const double* a, const double* b, int n, const int* ks,
                   int count) const {
    const int dof = robot.dof();
    for (int i = 0; i < count; ++i) {
      const double t = static_cast<double>(ks[i]) / n;
      double* q = c.states.data() + static_cast<std::size_t>(i) * dof;
      if (ks[i] == n)
        std::copy(b, b + dof, q);
      else
        for (int j = 0; j < dof; ++j) q[j] = a[j] + t * (b[j] - a[j]);
    }
    backend->pose(*c.backend, c.states.data(), count);
    const auto screen = backend->screen(*c.backend, count);
    for (int i = 0; i < count; ++i)
      if (!posed_valid(c, i, screen)) return false;
    return true;
  }

  /// States k = 0..n of a -> b, both ends first, then the interior coarse-to-fine; no
  /// allocation. Every kStopPollStates states (batches) it asks stop_requested(): past the plan
  /// deadline or on an interrupt the motion is reported not valid, never falsely valid.
  bool motion_valid(Context& c, const double* a, const double* b, double resolution) const {
    motion_checks.fetch_add(1, std::memory_order_relaxed);
    // Ends first: ends inside the bounds keep the step count finite even when a sampler's
    // proposal is wild. Interior states lie between two in-bounds ends, so inside the (box)
    // bounds too.
    if (width > 1 && in_bounds(a) && in_bounds(b)) return rake_valid(c, a, b, resolution);
    if (!valid(c, a) || !valid(c, b)) return false;  // here when an end is out of bounds too
    // One state at a time: bisection order, odd multiples of each stride, coarse to fine.
    const int n = steps(a, b, resolution);
    int stride = 1;
    while (stride * 2 < n) stride *= 2;
    int tested = 0;
    for (; stride >= 1; stride /= 2)
      for (int k = stride; k < n; k += 2 * stride) {
        if (!batch_valid(c, a, b, n, &k, 1)) return false;
        if (++tested % kStopPollStates == 0 && stop_requested()) return false;
      }
    return true;
  }

  int steps(const double* a, const double* b, double resolution) const {
    double sq = 0;
    for (int j = 0; j < robot.dof(); ++j) sq += (b[j] - a[j]) * (b[j] - a[j]);
    return segment_steps(std::sqrt(sq), resolution);
  }

  /// A batching backend's motion check, both ends in bounds: the ends, then the interior in
  /// rake order, packed `width` states to a batch (the ends share the first). Rake order: the
  /// n - 1 interior states split into `width` runs of `run` states; pass r takes the r-th state
  /// of every run, so each batch samples the whole segment. States are tested, and counted, in
  /// this order up to the first invalid one, as one at a time would.
  bool rake_valid(Context& c, const double* a, const double* b, double resolution) const {
    constexpr int kMaxWidth = 64;
    const int n = steps(a, b, resolution);
    const int lanes = width < kMaxWidth ? width : kMaxWidth;  // >= 2
    const int interior = n - 1;
    const int run = interior > 0 ? (interior + lanes - 1) / lanes : 0;
    int ks[kMaxWidth];
    int count = 0, batches = 0;
    ks[count++] = 0;
    ks[count++] = n;
    for (int r = 0; r < run; ++r) {
      // Within a run, middle first, then the rest: offsets r' = (r + run/2) mod run.
      const int offset = (r + run / 2) % run;
      for (int lane = 0; lane < lanes; ++lane) {
        const int k = 1 + lane * run + offset;
        if (k >= n) continue;
        ks[count++] = k;
        if (count < lanes) continue;
        if (!batch_valid(c, a, b, n, ks, count)) return false;
        count = 0;
        if (++batches % kStopPollStates == 0 && stop_requested()) return false;
      }
    }
    return count == 0 || batch_valid(c, a, b, n, ks, count);
  }
};

CollisionChecker::CollisionChecker(const Robot& robot, const Scene& scene,
                                   const std::string& backend)
    : impl_(std::make_unique<Impl>(robot, scene, backend)) {}
CollisionChecker::~CollisionChecker() = default;

const Robot& CollisionChecker::robot() const { return impl_->robot; }
const Scene& CollisionChecker::scene() const { return impl_->scene; }
const std::string& CollisionChecker::backend() const { return impl_->backend_name; }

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
  impl_->backend->pose(*context->backend, q.data(), 1);
  return impl_->backend->scene_free(*context->backend, 0);
}

bool CollisionChecker::is_self_collision_free(const Config& q) const {
  impl_->robot.check_config(q, "q");
  Impl::Lease context(*impl_);
  impl_->backend->pose(*context->backend, q.data(), 1);
  return impl_->backend->self_free(*context->backend, 0);
}

std::vector<bool> CollisionChecker::is_valid_batch(const RowMatrix& qs) const {
  check_path_shape(qs, impl_->robot.dof(), "q");
  Impl::Lease context(*impl_);
  const Impl& impl = *impl_;
  const int dof = impl.robot.dof();
  std::vector<bool> out(qs.rows(), false);
  // In-bounds rows are posed batch_width at a time; out-of-bounds rows are invalid as they are.
  std::vector<Eigen::Index> rows;
  rows.reserve(impl.width);
  auto flush = [&] {
    const int count = static_cast<int>(rows.size());
    for (int i = 0; i < count; ++i)
      std::copy(qs.row(rows[i]).data(), qs.row(rows[i]).data() + dof,
                context->states.data() + static_cast<std::size_t>(i) * dof);
    if (count == 0) return;
    impl.backend->pose(*context->backend, context->states.data(), count);
    const auto screen = impl.backend->screen(*context->backend, count);
    for (int i = 0; i < count; ++i) out[rows[i]] = impl.posed_valid(*context, i, screen);
    rows.clear();
  };
  for (Eigen::Index r = 0; r < qs.rows(); ++r) {
    if (!impl.in_bounds(qs.row(r).data())) {
      impl.state_checks.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    rows.push_back(r);
    if (static_cast<int>(rows.size()) == impl.width) flush();
  }
  flush();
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
