// Certified-free tables of self-collision link pairs (pair_tables.h, spheres::FreeTable).
//
// The relative pose of links a < b of a serial chain depends only on the joints between them.
// A first joint that turns link a about an axis its primitives are symmetric about (every
// primitive a sphere centred on it or a cylinder along it) cannot change their distance, nor can
// a last joint that turns link b about such an axis of its own; those are set aside. With at
// most two joints left, a grid over them (one turn each) is filled by subdivision: the exact
// distance d between the pairs' primitives (FCL) at a block's centre, and the bound
// |d(q) - d(q')| <= sum_j r_j |q_j - q'_j|, r_j the farthest any primitive of b can be from
// joint j's axis, prove a whole block apart when d exceeds sum_j r_j h_j (h: the block's half
// widths) plus kFreeTableMargin, and a whole block touching when d is below minus that; only
// blocks that are neither are split, down to single cells.
#include "pair_tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>

#include "cache_key.h"
#include "fcl_shapes.h"
#include "robot_impl.h"
#include "separation.h"
#include "skip_cache.h"

namespace simpnet::detail {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;
/// Added to every half width: the cell a lookup places q in may be off by rounding of
/// q / (2 pi) for |q| <= 1e6 (spheres::FreeTable's lookup), far below this.
constexpr double kCellSlack = 1e-9;
/// Axis tests (metres, and the sine of an angle).
constexpr double kSymmetryTolerance = 1e-12;

using Segment = Robot::Impl::Segment;

/// Whether every shape of `shapes` (link frame) is unchanged by turning about the line through
/// `point` along unit `dir`.
bool symmetric_about(const std::vector<Shape>& shapes, const Eigen::Vector3d& point, const Eigen::Vector3d& dir) {
  for (const auto& s : shapes) {
    const Eigen::Vector3d offset = s.center - point;
    const bool on_axis = (offset - offset.dot(dir) * dir).norm() <= kSymmetryTolerance * (1 + offset.norm());
    if (!on_axis) return false;
    if (s.type == Shape::Type::Sphere) continue;
    if (s.type != Shape::Type::Cylinder) return false;
    const Eigen::Vector3d axis = s.orientation.toRotationMatrix().col(2);
    if (axis.cross(dir).norm() > kSymmetryTolerance) return false;
  }
  return true;
}

/// The farthest point of `shape` from its link frame's origin.
double reach(const Shape& s) {
  switch (s.type) {
    case Shape::Type::Box: return s.center.norm() + s.size.norm() / 2;
    case Shape::Type::Cylinder: return s.center.norm() + std::hypot(s.radius, s.length / 2);
    case Shape::Type::Sphere: return s.center.norm() + s.radius;
    case Shape::Type::Mesh: break;
  }
  return std::numeric_limits<double>::infinity();
}

/// One pair's geometry and the kinematics between its links.
class PairDistance {
 public:
  PairDistance(const Robot::Impl& impl, int a, int b) : impl_(impl), a_(a), b_(b) {
    for (const auto& s : impl.links[a].shapes) {
      a_parts_.push_back(object(s));
      a_bounds_.push_back(transformed(local_bound(*a_parts_.back().collisionGeometry()), s.pose()));
    }
    for (const auto& s : impl.links[b].shapes) {
      b_parts_.push_back(object(s));
      b_local_.push_back(s.pose());
      b_bounds_.push_back(transformed(local_bound(*b_parts_.back().collisionGeometry()), s.pose()));
    }
    posed_.assign(b_parts_.size(), 0);
  }

  /// The distance (negative: an estimate of the depth, or 0 when FCL gives none) between the
  /// links' primitives with the joints `joint[d]` at q[d] and every other joint at 0, or a lower
  /// bound of it above `enough`: a primitive pair whose enclosing capsules (separation.h) are
  /// more than `enough` apart needs no FCL call.
  double operator()(const int* joint, const double* q, int dims, double enough) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int s = a_; s < b_; ++s) {
      const Segment& seg = impl_.segments[s];
      double angle = 0;
      for (int d = 0; d < dims; ++d)
        if (seg.joint == joint[d]) angle = q[d];
      t = t * seg.origin;
      if (seg.motion == Segment::Motion::Revolute) t.rotate(Eigen::AngleAxisd(angle, seg.axis));
    }
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < b_parts_.size(); ++k) {
      const PrimitiveBound bk = transformed(b_bounds_[k], t);
      const Capsule &cb = bk.capsule, &ib = bk.inner;
      for (std::size_t i = 0; i < a_parts_.size(); ++i) {
        const Capsule& ca = a_bounds_[i].capsule;
        const double lower = std::sqrt(segment_distance_sq(ca.a, ca.b, cb.a, cb.b)) - ca.radius - cb.radius;
        if (lower > enough) {
          best = std::min(best, lower);
          continue;
        }
        const Capsule& ia = a_bounds_[i].inner;
        const double deep = ia.radius + ib.radius - std::sqrt(segment_distance_sq(ia.a, ia.b, ib.a, ib.b));
        if (deep > 0) {  // the inner capsules overlap: the primitives do, at least this deep
          best = std::min(best, -deep);
          continue;
        }
        if (!posed_[k]) {
          const Eigen::Isometry3d pose = t * b_local_[k];
          b_parts_[k].setTransform(pose.linear(), pose.translation());
          b_parts_[k].computeAABB();
          posed_[k] = 1;
        }
        best = std::min(best, exact(a_parts_[i], b_parts_[k]));
      }
    }
    std::fill(posed_.begin(), posed_.end(), 0);
    return best;
  }

 private:
  /// Shape `s` as an FCL object posed in its link's frame.
  static fcl::CollisionObjectd object(const Shape& s) {
    fcl::CollisionObjectd out(make_geometry(s));
    out.setTransform(s.pose().linear(), s.pose().translation());
    out.computeAABB();
    return out;
  }

  /// FCL's distance of two primitives; 0 when they touch (no depth: such a block is split).
  static double exact(const fcl::CollisionObjectd& x, const fcl::CollisionObjectd& y) {
    if (objects_touch_either(x, y)) return 0;
    fcl::DistanceRequestd request;
    request.gjk_solver_type = fcl::GST_INDEP;
    fcl::DistanceResultd result;
    fcl::distance(&x, &y, request, result);
    return std::max(result.min_distance, 0.0);
  }

  const Robot::Impl& impl_;
  int a_, b_;
  std::vector<fcl::CollisionObjectd> a_parts_, b_parts_;
  std::vector<Eigen::Isometry3d> b_local_;
  std::vector<PrimitiveBound> a_bounds_, b_bounds_;  ///< link frames
  std::vector<char> posed_;
};

/// The table of links a < b, or none (dims < 0) when the pair does not allow one. Each distance
/// evaluation spends one of `budget`; once it is spent the blocks left stay uncertified.
spheres::FreeTable build_table(const Robot::Impl& impl, int a, int b, long& budget) {
  spheres::FreeTable table;
  table.dims = -1;
  const auto& la = impl.links[a].shapes;
  const auto& lb = impl.links[b].shapes;
  if (la.empty() || lb.empty()) return table;
  for (const auto* shapes : {&la, &lb})
    for (const auto& s : *shapes)
      if (s.type == Shape::Type::Mesh) return table;
  std::vector<int> moving;  // segments a..b-1 that move
  for (int s = a; s < b; ++s) {
    const Segment& seg = impl.segments[s];
    if (seg.motion == Segment::Motion::Prismatic) return table;
    if (seg.motion == Segment::Motion::Revolute) moving.push_back(s);
  }
  if (!moving.empty()) {
    // The first moving joint's axis in link a's frame (fixed segments before it compose in).
    Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
    for (int s = a; s <= moving.front(); ++s) f = f * impl.segments[s].origin;
    const bool drop_first = symmetric_about(la, f.translation(), f.linear() * impl.segments[moving.front()].axis);
    // The last moving joint's axis in link b's frame: b = J * G, G the fixed segments after it.
    Eigen::Isometry3d g = Eigen::Isometry3d::Identity();
    for (int s = moving.back() + 1; s < b; ++s) g = g * impl.segments[s].origin;
    const Eigen::Isometry3d gi = g.inverse();
    const bool drop_last =
        symmetric_about(lb, gi.translation(), gi.linear() * impl.segments[moving.back()].axis);
    if (drop_last) moving.pop_back();
    if (drop_first && !moving.empty()) moving.erase(moving.begin());
  }
  if (moving.size() > 2) return table;
  table.dims = static_cast<int>(moving.size());
  double b_reach = 0;
  for (const auto& s : lb) b_reach = std::max(b_reach, reach(s));
  double r[2] = {0, 0};
  for (int d = 0; d < table.dims; ++d) {
    table.joint[d] = impl.segments[moving[d]].joint;
    table.cells[d] = table.dims == 1 ? kFreeTableCells1 : kFreeTableCells2;
    r[d] = b_reach;
    for (int s = moving[d] + 1; s < b; ++s) r[d] += impl.segments[s].origin.translation().norm();
  }
  const std::size_t cells = static_cast<std::size_t>(table.cells[0]) * table.cells[1];
  table.bits.assign((cells + 63) / 64, 0);
  PairDistance distance(impl, a, b);
  const double width[2] = {kTwoPi / table.cells[0], kTwoPi / table.cells[1]};
  // Blocks [lo, hi) of cells, split along their longer side until decided or one cell.
  struct Block {
    int lo[2], hi[2];
  };
  std::vector<Block> todo{{{0, 0}, {table.cells[0], table.cells[1]}}};
  while (!todo.empty() && budget > 0) {
    --budget;
    const Block blk = todo.back();
    todo.pop_back();
    double q[2] = {0, 0}, bound = kFreeTableMargin;
    for (int d = 0; d < table.dims; ++d) {
      q[d] = (blk.lo[d] + blk.hi[d]) * 0.5 * width[d];
      bound += r[d] * ((blk.hi[d] - blk.lo[d]) * 0.5 * width[d] + kCellSlack);
    }
    const double dist = distance(table.joint, q, table.dims, bound);
    if (dist > bound) {
      for (int j = blk.lo[1]; j < blk.hi[1]; ++j)
        for (int i = blk.lo[0]; i < blk.hi[0]; ++i) {
          const std::size_t c = static_cast<std::size_t>(i) + static_cast<std::size_t>(table.cells[0]) * j;
          table.bits[c >> 6] |= std::uint64_t{1} << (c & 63);
        }
      continue;
    }
    if (dist < -bound) continue;  // touching throughout
    const int span0 = blk.hi[0] - blk.lo[0], span1 = blk.hi[1] - blk.lo[1];
    if (span0 <= 1 && span1 <= 1) continue;  // one cell, undecided
    const int d = span0 >= span1 ? 0 : 1;
    const int mid = (blk.lo[d] + blk.hi[d]) / 2;
    Block left = blk, right = blk;
    left.hi[d] = mid;
    right.lo[d] = mid;
    todo.push_back(left);
    todo.push_back(right);
  }
  return table;
}

constexpr const char* kCacheHeader = "simpnet-free-tables 1";
constexpr const char* kCachePrefix = "free_tables_";

/// The cache file's body: header, key, the pairs, then per table its pair, grid and bits.
std::string cache_body(std::uint64_t key, const std::vector<int>& pair_a, const std::vector<int>& pair_b,
                       const std::vector<spheres::FreeTable>& tables) {
  std::ostringstream out;
  out << kCacheHeader << "\nkey " << hex64(key) << "\npairs " << pair_a.size() << '\n';
  for (std::size_t k = 0; k < pair_a.size(); ++k) out << pair_a[k] << ' ' << pair_b[k] << '\n';
  out << "tables " << tables.size() << '\n';
  for (const auto& t : tables) {
    out << "table " << t.pair << ' ' << t.dims << ' ' << t.joint[0] << ' ' << t.joint[1] << ' ' << t.cells[0]
        << ' ' << t.cells[1] << ' ' << t.bits.size() << '\n';
    for (auto word : t.bits) out << hex64(word) << '\n';
  }
  return out.str();
}

/// The tables stored under `key`, or nothing when the file is missing or does not check out
/// (checksum, header, key, pairs, a grid other than build_table's, a bit count that does not
/// match): the caller rebuilds and stores again.
std::optional<std::vector<spheres::FreeTable>> load_cached(const std::string& dir, std::uint64_t key,
                                                           const std::vector<int>& pair_a,
                                                           const std::vector<int>& pair_b, int dof) {
  const auto text = load_cache_text(dir, kCachePrefix, key);
  if (!text) return std::nullopt;
  // The checksum guards against truncation and edits; the body must also be exactly what
  // cache_body writes for what was read (which rejects any field out of range below).
  std::istringstream in(*text);
  std::string line;
  if (!std::getline(in, line) || line != kCacheHeader) return std::nullopt;
  if (!std::getline(in, line) || line != "key " + hex64(key)) return std::nullopt;
  std::size_t count = 0;
  if (!(in >> line >> count) || line != "pairs" || count != pair_a.size()) return std::nullopt;
  for (std::size_t k = 0; k < count; ++k) {
    int a = -1, b = -1;
    if (!(in >> a >> b) || a != pair_a[k] || b != pair_b[k]) return std::nullopt;
  }
  if (!(in >> line >> count) || line != "tables" || count > pair_a.size()) return std::nullopt;
  std::vector<spheres::FreeTable> tables(count);
  for (auto& t : tables) {
    std::size_t words = 0;
    if (!(in >> line >> t.pair >> t.dims >> t.joint[0] >> t.joint[1] >> t.cells[0] >> t.cells[1] >> words) ||
        line != "table" || t.pair < 0 || t.pair >= static_cast<int>(pair_a.size()) || t.dims < 0 || t.dims > 2)
      return std::nullopt;
    for (int d = 0; d < 2; ++d) {
      const int want = d >= t.dims ? 1 : t.dims == 1 ? kFreeTableCells1 : kFreeTableCells2;
      if (t.cells[d] != want || (d < t.dims ? t.joint[d] < 0 || t.joint[d] >= dof : t.joint[d] != -1))
        return std::nullopt;
    }
    const std::size_t cells = static_cast<std::size_t>(t.cells[0]) * t.cells[1];
    if (words != (cells + 63) / 64) return std::nullopt;
    t.bits.resize(words);
    for (auto& word : t.bits) {
      if (!(in >> line) || line.size() != 16) return std::nullopt;
      unsigned long long v = 0;
      if (std::sscanf(line.c_str(), "%16llx", &v) != 1 || hex64(v) != line) return std::nullopt;
      word = v;
    }
  }
  if (in >> line) return std::nullopt;  // trailing content
  if (cache_body(key, pair_a, pair_b, tables) != *text) return std::nullopt;
  return tables;
}

/// The bytes every table depends on: the kinematics, the shapes, the pairs and the grid.
std::string table_key(const Robot::Impl& impl, const std::vector<int>& pair_a, const std::vector<int>& pair_b) {
  std::string key;
  for (const auto& seg : impl.segments) {
    append_bytes(key, seg.motion);
    append_bytes(key, seg.joint);
    key.append(reinterpret_cast<const char*>(seg.origin.matrix().data()), 16 * sizeof(double));
    append_bytes(key, seg.axis);
  }
  for (const auto& link : impl.links) {
    append_bytes(key, link.shapes.size());
    for (const auto& s : link.shapes) append_shape(key, s);
  }
  for (std::size_t k = 0; k < pair_a.size(); ++k) append_bytes(key, pair_a[k]), append_bytes(key, pair_b[k]);
  append_bytes(key, kFreeTableCells1), append_bytes(key, kFreeTableCells2), append_bytes(key, kFreeTableMargin);
  append_bytes(key, kFreeTableBudget);
  return key;
}

}  // namespace

std::string free_tables_path(const Robot& robot, const std::vector<int>& pair_a, const std::vector<int>& pair_b) {
  const std::string dir = skip_cache_dir();
  return dir.empty() ? dir : cache_file(dir, kCachePrefix, fnv1a64(table_key(robot.impl(), pair_a, pair_b)));
}

std::vector<spheres::FreeTable> load_or_build_free_tables(const Robot& robot, const std::vector<int>& pair_a,
                                                          const std::vector<int>& pair_b) {
  const auto& impl = robot.impl();
  const std::uint64_t hash = fnv1a64(table_key(impl, pair_a, pair_b));
  const std::string dir = skip_cache_dir();
  if (auto cached = load_cached(dir, hash, pair_a, pair_b, robot.dof())) return std::move(*cached);
  std::vector<spheres::FreeTable> tables;
  long budget = kFreeTableBudget;
  for (std::size_t k = 0; k < pair_a.size(); ++k) {
    spheres::FreeTable t = build_table(impl, pair_a[k], pair_b[k], budget);
    if (t.dims < 0) continue;
    t.pair = static_cast<int>(k);
    tables.push_back(std::move(t));
  }
  store_cache_text(dir, kCachePrefix, hash, cache_body(hash, pair_a, pair_b, tables));
  return tables;
}

std::shared_ptr<const std::vector<spheres::FreeTable>> free_tables(const Robot& robot,
                                                                   const std::vector<int>& pair_a,
                                                                   const std::vector<int>& pair_b) {
  const std::string key = table_key(robot.impl(), pair_a, pair_b);
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const std::vector<spheres::FreeTable>>> cache;
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
  }
  auto built = load_or_build_free_tables(robot, pair_a, pair_b);
  for (auto& t : built) t.index_runs();  // derived, not stored in the disk cache
  auto tables = std::make_shared<const std::vector<spheres::FreeTable>>(std::move(built));
  std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() >= 64) cache.clear();  // bounded, as the sphere cover's cache
  return cache.emplace(key, tables).first->second;
}

}  // namespace simpnet::detail
