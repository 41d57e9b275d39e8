#include "simpnet/collision_checker.h"

#include <atomic>
#include <cmath>
#include <mutex>
#include <vector>

#include "collision_backend.h"
#include "motion_schedule.h"
#include "simpnet/interrupt.h"
#include "simpnet/motion.h"
#include "sphere_kernels.h"

namespace simpnet {
namespace {

/// Scratch space for one check in flight: the backend's and a buffer of batch states.
struct Context {
  std::unique_ptr<detail::BackendScratch> backend;
  std::vector<double> states;  ///< batch_width x dof, row-major
  /// The states of the window range_valid is deciding that are decided valid already (tested,
  /// or covered by a clearance certificate), one bit per state (sized per window; it only grows).
  std::vector<std::uint64_t> certified;
  std::vector<double> delta;  ///< the motion's b - a
  /// Counts of the call in flight, added to the checker's counters when its lease ends (one
  /// atomic add per call, not one per state).
  std::uint64_t checked = 0, certified_count = 0;
};

std::unique_ptr<detail::CollisionBackend> make_backend(const Robot& robot, const Scene& scene,
                                                       const std::string& name) {
  if (name == "fcl") return detail::make_fcl_backend(robot, scene);
  if (name == "spheres") return detail::make_sphere_backend(robot, scene, /*exact=*/true);
  if (name == "cover") return detail::make_sphere_backend(robot, scene, /*exact=*/false);
  throw std::invalid_argument("backend: expected 'spheres', 'cover' or 'fcl', got '" + name + "'");
}

}  // namespace

struct CollisionChecker::Impl {
  Robot robot;
  Scene scene;
  std::string backend_name;
  std::unique_ptr<detail::CollisionBackend> backend;
  int width;
  int dof;  ///< robot.dof(), read in every check
  mutable std::mutex pool_mutex;
  mutable std::vector<std::unique_ptr<Context>> pool;
  /// One context kept beside the pool, taken and given back by one atomic exchange each, so a
  /// caller on one thread (the common case) never takes the pool's mutex.
  mutable std::atomic<Context*> spare{nullptr};
  mutable std::atomic<std::uint64_t> state_checks{0}, motion_checks{0}, certified_states{0};

  Impl(const Robot& r, const Scene& s, const std::string& name)
      : robot(r), scene(s), backend_name(name), backend(make_backend(robot, scene, name)),
        width(backend->batch_width()), dof(robot.dof()) {}
  ~Impl() { delete spare.load(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  /// RAII loan of a scratch context from the pool.
  class Lease {
   public:
    explicit Lease(const Impl& impl) : impl_(impl) {
      context_.reset(impl_.spare.exchange(nullptr, std::memory_order_acquire));
      if (!context_) {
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
      if (context_->checked) impl_.state_checks.fetch_add(context_->checked, std::memory_order_relaxed);
      if (context_->certified_count)
        impl_.certified_states.fetch_add(context_->certified_count, std::memory_order_relaxed);
      context_->checked = context_->certified_count = 0;
      Context* empty = nullptr;
      if (impl_.spare.compare_exchange_strong(empty, context_.get(), std::memory_order_release,
                                              std::memory_order_relaxed)) {
        context_.release();  // the spare slot owns it now
        return;
      }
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
    const double* lo = robot.lower().data();
    const double* hi = robot.upper().data();
    for (int j = 0; j < dof; ++j)
      if (!(q[j] >= lo[j] && q[j] <= hi[j])) return false;  // NaN fails too
    return true;
  }

  /// State i of the posed batch: counted, then decided by the backend's screen of the batch
  /// or, for its suspects, by the obstacle then the self tests.
  bool posed_valid(Context& c, int i, const detail::CollisionBackend::Screen& screen = {~0u, 0u}) const {
    ++c.checked;
    if ((screen.invalid >> i) & 1u) return false;
    return !((screen.suspects >> i) & 1u) ||
           (backend->scene_free(*c.backend, i) && backend->self_free(*c.backend, i));
  }

  bool valid(Context& c, const double* q) const {
    ++c.checked;
    if (!in_bounds(q)) return false;
    // What posed_valid(c, 0) decides after pose(q): the obstacle tests, then the self tests.
    return backend->pose_scene_free(*c.backend, q) && backend->self_free(*c.backend, 0);
  }

  /// States k (of 0..n, t = k / n; k = n is b exactly) listed in `ks`: posed together, tested
  /// in order, stopping at the first invalid one.
  bool batch_valid(Context& c, const double* a, const double* b, int n, const int* ks,
                   int count) const {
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
    if (width > 1 && in_bounds(a) && in_bounds(b)) return batched_valid(c, a, b, resolution);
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

  /// check_motion (`confirm`) or check_motion_conservative: the arguments checked and named,
  /// then the motion on a leased context, with the backend's confirmations off for the
  /// conservative one (back on however the check ends, before the context goes back to the pool).
  bool checked_motion(const Config& a, const Config& b, double resolution, bool confirm) const {
    robot.check_config(a, "q0");
    robot.check_config(b, "q1");
    check_resolution(resolution, "resolution");
    Lease context(*this);
    if (confirm || !backend->confirms()) return motion_valid(*context, a.data(), b.data(), resolution);
    struct Unconfirmed {
      const detail::CollisionBackend& backend;
      detail::BackendScratch& scratch;
      ~Unconfirmed() { backend.set_confirmations(scratch, true); }
    } unconfirmed{*backend, *context->backend};
    backend->set_confirmations(*context->backend, false);
    return motion_valid(*context, a.data(), b.data(), resolution);
  }

  int steps(const double* a, const double* b, double resolution) const {
    double sq = 0;
    for (int j = 0; j < dof; ++j) sq += (b[j] - a[j]) * (b[j] - a[j]);
    return segment_steps(std::sqrt(sq), resolution);
  }

  /// Most states one window of a batched motion check decides at once (its bit set: 8 KiB).
  static constexpr int kWindowStates = 1 << 16;
  static_assert(kWindowStates <= detail::kMaxScheduleStates, "a window the schedule takes");

  /// A batching backend's motion check, both ends in bounds, `width` states to a batch: the
  /// states of a window (the whole motion, or for a motion of more than kWindowStates states
  /// its ends first and then windows of its interior in turn) are decided by range_valid. The
  /// ends are tested, and counted, first, as one at a time would.
  bool batched_valid(Context& c, const double* a, const double* b, double resolution) const {
    const int n = steps(a, b, resolution);
    c.delta.resize(dof);
    for (int j = 0; j < dof; ++j) c.delta[j] = b[j] - a[j];
    if (n < kWindowStates) return range_valid(c, a, b, n, 0, n);
    const int ends[2] = {0, n};
    if (!batch_valid(c, a, b, n, ends, 2)) return false;
    for (int lo = 1; lo < n; lo += kWindowStates) {
      if (stop_requested()) return false;
      if (!range_valid(c, a, b, n, lo, std::min(lo + kWindowStates - 1, n - 1))) return false;
    }
    return true;
  }

  /// States lo..hi of the n-step motion a -> b. The first batch takes lo, hi and the states that
  /// split the range into equal parts (so it samples the whole range, and a collision anywhere
  /// is usually found at once); every later batch takes the states detail::next_batch picks from
  /// the runs of states not yet decided (the middles of the longest, the lanes left over
  /// splitting them further, so a batch is full while states are open). A batch found valid decides its states and, with a backend that
  /// certifies (CollisionBackend::certify), the states within its states' clearance, asking each
  /// for the radius that covers its run. States are counted as they are decided. No allocation
  /// once the context has held a window as long.
  bool range_valid(Context& c, const double* a, const double* b, int n, int lo, int hi) const {
    constexpr int kMaxWidth = detail::kMaxBatchLanes;
    const int lanes = width < kMaxWidth ? width : kMaxWidth;  // >= 2
    const int span = hi - lo;
    c.certified.assign(static_cast<std::size_t>(span) / 64 + 1, 0);
    int ks[kMaxWidth];
    double want[kMaxWidth];
    int count = 0;
    ks[count++] = lo;
    if (hi > lo) ks[count++] = hi;
    const int parts = std::min(lanes - 1, span);  // the interior states that split it in `parts`
    for (int i = 1; i < parts; ++i) ks[count++] = lo + i * span / parts;  // < 64 * 65,536: 32-bit
    for (int i = 0; i < count; ++i) want[i] = (parts > 0 ? 0.5 * span / parts + 1.0 : 1.0) / n;
    int open = span + 1;  // states not yet decided
    for (int batches = 1;; ++batches) {
      if (!batch_valid(c, a, b, n, ks, count)) return false;
      open -= decide(c, n, lo, hi, ks, want, count, open - count > lanes);
      if (batches % kStopPollStates == 0 && stop_requested()) return false;
      double part[kMaxWidth];
      count = detail::next_batch(c.certified.data(), span, lanes, ks, part);
      if (count == 0) return true;
      for (int i = 0; i < count; ++i) ks[i] += lo, want[i] = (0.5 * part[i] + 1.0) / n;
    }
  }

  /// Marks the states of the valid batch ks[0..count) decided and, when `certify`, those of
  /// lo..hi their certificates (radius want[i] in t at most) cover; counts the certified ones.
  /// Returns how many states it decided. (A certificate costs about a batch's tests, so the
  /// caller asks for one only when more than one batch's states are still open.)
  int decide(Context& c, int n, int lo, int hi, const int* ks, const double* want, int count, bool certify) const {
    const auto bit = [&c, lo](int k) -> std::uint64_t& { return c.certified[static_cast<unsigned>(k - lo) >> 6]; };
    const auto mask = [lo](int k) { return std::uint64_t{1} << ((k - lo) & 63); };
    for (int i = 0; i < count; ++i) bit(ks[i]) |= mask(ks[i]);
    if (!certify || !backend->certifies()) return count;
    double tau[64];
    std::copy(want, want + count, tau);
    backend->certify(*c.backend, count, c.delta.data(), tau);
    std::uint64_t added = 0;
    for (int i = 0; i < count; ++i) {
      // States k' with |k' - k| / n <= tau; the product rounded down, and never past the range.
      const int r = static_cast<int>(std::min(tau[i], 1.0) * n * (1 - 1e-12));
      for (int k = std::max(ks[i] - r, lo), last = std::min(ks[i] + r, hi); k <= last; ++k) {
        added += !(bit(k) & mask(k));
        bit(k) |= mask(k);
      }
    }
    c.checked += added;
    c.certified_count += added;
    return count + static_cast<int>(added);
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
      ++context->checked;
      continue;
    }
    rows.push_back(r);
    if (static_cast<int>(rows.size()) == impl.width) flush();
  }
  flush();
  return out;
}

bool CollisionChecker::check_motion(const Config& a, const Config& b, double resolution) const {
  return impl_->checked_motion(a, b, resolution, /*confirm=*/true);
}

bool CollisionChecker::check_motion_conservative(const Config& a, const Config& b, double resolution) const {
  return impl_->checked_motion(a, b, resolution, /*confirm=*/false);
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

const char* sphere_kernels() { return detail::spheres::kernels_in_use(); }

CheckCounters CollisionChecker::counters() const {
  return {impl_->state_checks.load(), impl_->motion_checks.load(), impl_->certified_states.load()};
}

void CollisionChecker::reset_counters() {
  impl_->state_checks = 0;
  impl_->motion_checks = 0;
  impl_->certified_states = 0;
}

}  // namespace simpnet
