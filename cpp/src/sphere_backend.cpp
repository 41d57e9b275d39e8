// The spheres collision backend: builds the kernels' structure-of-arrays data from a Robot (its
// collision spheres, sphere_model.h) and a Scene, with the rounding margins that keep float32
// conservative, and serves CollisionChecker through the CollisionBackend interface, in one of two
// modes. Exact ("spheres"): the verdicts are FCL's, a sphere contact counts only when an inner
// sphere makes it certain or FCL confirms it on the exact primitives (a mesh obstacle is screened
// as its bounding box, and each contact with it is confirmed against its triangles, FCL BVH).
// Cover ("cover", VAMP's model): every sphere contact counts, with no confirmation, so a state is
// never valid where FCL finds a contact, and some that FCL calls valid are rejected.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "collision_backend.h"
#include "fcl_shapes.h"
#include "pair_tables.h"
#include "robot_impl.h"
#include "separation.h"
#include "simpnet/sphere_model.h"
#include "sphere_kernels.h"

namespace simpnet::detail {
namespace {

/// Relative rounding margin: float32 carries about 6e-8 relative error per operation and a
/// test takes a dozen; every radius and size grows by this times the magnitudes involved.
constexpr double kRelativeMargin = 1e-5;
/// Far-away filler for the padded obstacle arrays (its squares stay finite in float).
constexpr float kFar = 1e15f;

void store_matrix(const Eigen::Matrix3d& m, double* out) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = m(r, c);
}

/// Whether a link that no joint moves (frame `frame`) touches an obstacle: FCL, exact.
bool static_link_touches(const Link& link, const Eigen::Isometry3d& frame, const Scene& scene) {
  for (const auto& shape : link.shapes) {
    fcl::CollisionObjectd part(make_geometry(shape));
    const Eigen::Isometry3d pose = frame * shape.pose();
    part.setTransform(pose.linear(), pose.translation());
    part.computeAABB();
    for (const auto& o : scene.obstacles()) {
      fcl::CollisionObjectd obstacle(make_geometry(o));
      obstacle.setTransform(o.orientation.toRotationMatrix(), o.center);
      obstacle.computeAABB();
      if (objects_touch(part, obstacle)) return true;
    }
  }
  return false;
}

/// Spheres inside `shape` (its link frame): a row along a cylinder's axis or a box's longest
/// side, radius the inscribed one; a sphere is itself. Few and coarse: they only spare exact
/// confirmations of deep contacts.
std::vector<Sphere> inner_spheres(const Shape& shape) {
  std::vector<Sphere> out;
  if (shape.type == Shape::Type::Mesh) return out;  // none: a mesh's inside is not known
  // Along the shape's inner capsule (separation.h), so both kinds of certainty share one shape.
  const Capsule c = transformed(local_bound(*make_geometry(shape)), shape.pose()).inner;
  const double length = (c.b - c.a).norm();
  const int n = std::min(16, 1 + static_cast<int>(std::ceil(length / std::max(c.radius, 1e-9))));
  for (int i = 0; i < n; ++i) {
    const double t = n == 1 ? 0.5 : static_cast<double>(i) / (n - 1);
    out.push_back({c.a + t * (c.b - c.a), c.radius});
  }
  return out;
}

/// Model::speed and pair_speed. A revolute joint of segment s turns links s + 1 on about an
/// axis through link s + 1's origin, so it moves a point at most as fast as the point is far
/// from that axis: for link s + 1 itself exactly that (its sphere centres' distances from the
/// axis); beyond, at most the part of the next translation off the axis, plus the chain's later
/// translations (a prismatic joint's farthest travel added), plus the point's distance from its
/// link's origin. A prismatic joint moves every point of links s + 1 on at its own speed.
void set_speed_bounds(const Robot& robot, spheres::Model& m) {
  const auto& segments = robot.impl().segments;
  const int links = m.links, dof = m.dof;
  const auto centre = [&m](int s) { return Eigen::Vector3d(m.local[3 * s], m.local[3 * s + 1], m.local[3 * s + 2]); };
  std::vector<double> far(links, 0.0), length(segments.size(), 0.0);  // length: segment s's translation
  for (int l = 0; l < links; ++l)
    for (int s = m.first[l]; s < m.first[l + 1]; ++s) far[l] = std::max(far[l], centre(s).norm());
  const auto travel = [&robot](const Robot::Impl::Segment& seg) {
    return seg.motion == Robot::Impl::Segment::Motion::Prismatic
               ? std::max(std::abs(robot.lower()[seg.joint]), std::abs(robot.upper()[seg.joint]))
               : 0.0;
  };
  for (std::size_t s = 0; s < segments.size(); ++s) length[s] = segments[s].origin.translation().norm() + travel(segments[s]);
  // Joint speeds on link l from segment `from` on (segments [from, l - 1] move it), into out[j].
  const auto bound = [&](int l, int from, double* out) {
    for (int s = from; s < l; ++s) {
      const auto& seg = segments[s];
      if (seg.joint < 0) continue;
      if (seg.motion == Robot::Impl::Segment::Motion::Prismatic) {
        out[seg.joint] += 1.0;
        continue;
      }
      const auto off_axis = [&seg](const Eigen::Vector3d& v) { return (v - v.dot(seg.axis) * seg.axis).norm(); };
      double arm = 0;
      if (l == s + 1) {
        for (int k = m.first[l]; k < m.first[l + 1]; ++k) arm = std::max(arm, off_axis(centre(k)));
      } else {
        arm = off_axis(segments[s + 1].origin.translation()) + travel(segments[s + 1]) + far[l];
        for (int k = s + 2; k < l; ++k) arm += length[k];
      }
      out[seg.joint] += arm;
    }
  };
  m.speed.assign(static_cast<std::size_t>(links) * dof, 0.0);
  for (int l = 0; l < links; ++l) bound(l, 0, &m.speed[static_cast<std::size_t>(l) * dof]);
  m.pair_speed.assign(m.pair_a.size() * dof, 0.0);
  for (std::size_t p = 0; p < m.pair_a.size(); ++p) bound(m.pair_b[p], m.pair_a[p], &m.pair_speed[p * dof]);
}

/// For a rotation m whose every column has exactly one entry above `tolerance` in magnitude (a
/// signed permutation, up to such entries): that entry's row, per column; else nothing.
std::optional<std::array<int, 3>> permutation_rows(const Eigen::Matrix3d& m, double tolerance) {
  std::array<int, 3> rows{};
  for (int c = 0; c < 3; ++c) {
    int row = -1;
    for (int r = 0; r < 3; ++r)
      if (std::abs(m(r, c)) > tolerance) {
        if (row >= 0) return std::nullopt;
        row = r;
      }
    if (row < 0) return std::nullopt;
    rows[c] = row;
  }
  return rows;
}

/// Marks segment s permuted when its origin rotation o is a signed permutation to within 1e-12
/// (spheres::Segment::permuted): column c of o is perm_sign[c] times unit axis perm[c]. Its p0
/// becomes that permutation exactly (entries 0 and +-1, where o has 6e-17 for a quarter turn's
/// zeros), so the matrix product of the batched kinematics and the one-state shortcut give the
/// same floats, and a motion check agrees with is_valid to the last bit.
void set_permutation(const Eigen::Matrix3d& o, spheres::Segment& s) {
  constexpr double kTolerance = 1e-12;
  const auto rows = permutation_rows(o, kTolerance);
  if (!rows) return;
  for (int c = 0; c < 3; ++c) {
    const double v = o((*rows)[c], c);
    if (std::abs(std::abs(v) - 1) > kTolerance) return;
    s.perm[c] = (*rows)[c];
    s.perm_sign[c] = v > 0 ? 1 : -1;
  }
  s.permuted = true;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s.p0[3 * r + c] = s.perm[c] == r ? s.perm_sign[c] : 0.0;
}

/// Appends the groups of one link's spheres (`spheres`, stored from index `first` on) to m
/// (spheres::Model::group_first): none for a link of kGroupedSpheres or fewer, else runs of
/// kGroupSize, each bound by the ball about its centres' mean that holds its spheres, grown by
/// twice the rounding margin.
void add_groups(const std::vector<Sphere>& spheres, std::size_t first, double margin, spheres::Model& m) {
  const int n = static_cast<int>(spheres.size());
  if (n > spheres::kGroupedSpheres)
    for (int a = 0; a < n; a += spheres::kGroupSize) {
      const int b = std::min(n, a + spheres::kGroupSize);
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (int s = a; s < b; ++s) centre += spheres[s].center;
      centre /= b - a;
      double radius = 0;
      for (int s = a; s < b; ++s) radius = std::max(radius, (spheres[s].center - centre).norm() + spheres[s].radius);
      for (int e = 0; e < 3; ++e) m.group_local.push_back(static_cast<float>(centre[e]));
      m.group_radius.push_back(static_cast<float>(radius + 2 * margin));
      m.group_begin.push_back(static_cast<int>(first) + a);
      m.group_end.push_back(static_cast<int>(first) + b);
    }
  m.group_first.push_back(static_cast<int>(m.group_radius.size()));
}

/// `exact`: the model of the backend that confirms contacts exactly (double kinematics, link
/// frames kept for the confirmations); else the cover's (float kinematics, no frames).
spheres::Model build_model(const Robot& robot, const Scene& scene, double obstacle_margin, bool exact) {
  const auto& impl = robot.impl();
  const auto cover = collision_spheres(robot);
  spheres::Model m;
  m.dof = robot.dof();
  m.links = static_cast<int>(robot.links().size());
  double reach = 0;
  for (const auto& seg : impl.segments) {
    spheres::Segment s;
    const Eigen::Matrix3d o = seg.origin.linear();
    store_matrix(o, s.p0);
    for (int e = 0; e < 3; ++e) s.t[e] = seg.origin.translation()[e];
    reach += seg.origin.translation().norm();
    s.joint = seg.joint;
    using Motion = Robot::Impl::Segment::Motion;
    if (seg.motion == Motion::Revolute) {
      s.motion = spheres::Segment::kRevolute;
      const Eigen::Vector3d a = seg.axis;
      Eigen::Matrix3d cross;
      cross << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
      store_matrix(o * cross, s.p1);
      store_matrix(o * (a * a.transpose()), s.p2);
      if (a.x() == 0 && a.y() == 0 && std::abs(a.z()) == 1) {
        s.z_axis = a.z() > 0 ? 1 : -1;
        set_permutation(o, s);
      }
    } else if (seg.motion == Motion::Prismatic) {
      s.motion = spheres::Segment::kPrismatic;
      const Eigen::Vector3d axis = o * seg.axis;
      for (int e = 0; e < 3; ++e) s.axis[e] = axis[e];
      reach += std::max(std::abs(robot.lower()[seg.joint]), std::abs(robot.upper()[seg.joint]));
    }
    m.segments.push_back(s);
  }
  double local_reach = 0;
  for (const auto& link : *cover)
    for (const auto& s : link.spheres) local_reach = std::max(local_reach, s.center.norm() + s.radius);
  const double margin = kRelativeMargin * (1 + reach + local_reach);
  m.first.push_back(0);
  m.group_first.push_back(0);
  m.lane_first.push_back(0);
  for (const auto& link : *cover) {
    // Farthest from the link's origin (its joint) first: a link's far end sweeps the most
    // space, so a one-state test that stops at the first touching sphere finds it sooner.
    // (std::sort on indices, ties in cover order: stable_sort's temporary buffer trips
    // AddressSanitizer's alloc-dealloc check in GCC 12's libstdc++.)
    std::vector<int> by_reach(link.spheres.size());
    for (std::size_t s = 0; s < by_reach.size(); ++s) by_reach[s] = static_cast<int>(s);
    std::sort(by_reach.begin(), by_reach.end(), [&link](int a, int b) {
      const double ra = link.spheres[a].center.norm(), rb = link.spheres[b].center.norm();
      return ra > rb || (ra == rb && a < b);
    });
    std::vector<Sphere> order;
    for (int s : by_reach) order.push_back(link.spheres[s]);
    for (const auto& s : order) {
      for (int e = 0; e < 3; ++e) m.local.push_back(s.center[e]);
      for (int e = 0; e < 3; ++e) m.local_f.push_back(static_cast<float>(s.center[e]));
      m.radius.push_back(static_cast<float>(s.radius + margin));
    }
    add_groups(order, m.radius.size() - order.size(), margin, m);
    // The same spheres in lanes (Model::lane_x...), the last one repeated to fill the last lanes.
    const auto to_lanes = [&m](std::size_t s) {
      m.lane_x.push_back(m.local_f[3 * s]), m.lane_y.push_back(m.local_f[3 * s + 1]);
      m.lane_z.push_back(m.local_f[3 * s + 2]), m.lane_r.push_back(m.radius[s]);
    };
    for (std::size_t s = m.radius.size() - order.size(); s < m.radius.size(); ++s) to_lanes(s);
    while (m.lane_r.size() % spheres::kLanes != 0) to_lanes(m.radius.size() - 1);
    m.lane_first.push_back(static_cast<int>(m.lane_r.size()));
    m.first.push_back(static_cast<int>(m.radius.size()));
    for (int e = 0; e < 3; ++e) m.bound_local.push_back(link.bound.center[e]);
    m.bound_radius.push_back(link.spheres.empty() ? -1.f
                                                  : static_cast<float>(link.bound.radius + margin));
  }
  // Inner spheres, shrunk by every rounding margin (the obstacles' too): certain contacts.
  m.inner_first.push_back(0);
  for (const auto& link : robot.links()) {
    for (const auto& shape : link.shapes)
      for (const auto& s : inner_spheres(shape)) {
        const double r = s.radius - 3 * (margin + obstacle_margin);
        if (r <= 0) continue;
        for (int e = 0; e < 3; ++e) m.inner_local.push_back(s.center[e]);
        m.inner_radius.push_back(static_cast<float>(r));
      }
    m.inner_first.push_back(static_cast<int>(m.inner_radius.size()));
  }
  // Static links: the base and the links fixed to it before the first joint.
  m.moves.assign(m.links, 1);
  m.moves[0] = 0;
  for (std::size_t s = 0; s < impl.segments.size() && impl.segments[s].joint < 0; ++s)
    m.moves[s + 1] = 0;
  std::vector<Eigen::Isometry3d> frames(m.links);
  const Config zero = Config::Zero(m.dof);
  robot.link_frames(zero.data(), frames.data());
  for (int l = 0; l < m.links; ++l)
    if (!m.moves[l] && static_link_touches(robot.links()[l], frames[l], scene)) m.static_scene_hit = true;
  const auto& skip = robot.self_collision_skip();
  for (int a = 0; a < m.links; ++a)
    for (int b = a + 1; b < m.links; ++b)
      if (m.bound_radius[a] >= 0 && m.bound_radius[b] >= 0 &&
          !std::binary_search(skip.begin(), skip.end(), std::make_pair(a, b))) {
        m.pair_a.push_back(a);
        m.pair_b.push_back(b);
      }
  m.free_tables = free_tables(robot, m.pair_a, m.pair_b);
  m.pair_table.assign(m.pair_a.size(), -1);
  for (std::size_t t = 0; t < m.tables().size(); ++t) m.pair_table[m.tables()[t].pair] = static_cast<int>(t);
  set_speed_bounds(robot, m);
  m.keep_frames = exact;
  if (!exact)
    for (const auto& seg : m.segments) m.segments_f.push_back(seg.as<float>());
  return m;
}

/// Appends the padding entries that bring every array of one obstacle type to a multiple of
/// spheres::kLanes: field f gets fill[f] (a far-away centre, a valid frame, zero size).
void pad(const std::vector<std::vector<float>*>& fields, const std::vector<float>& fill) {
  while (fields[0]->size() % spheres::kLanes != 0)
    for (std::size_t f = 0; f < fields.size(); ++f) fields[f]->push_back(fill[f]);
}

/// The box that holds mesh obstacle `ob`'s triangles: its mesh-frame bounds, posed. Centre
/// (world frame) and half extents; the orientation is the obstacle's.
std::pair<Eigen::Vector3d, Eigen::Vector3d> mesh_box(const Obstacle& ob) {
  const auto [lo, hi] = mesh_bounds(*ob.mesh);
  return {ob.pose() * ((lo + hi) / 2), (hi - lo) / 2};
}

/// The rounding margin of obstacle `ob` (its sizes grow by it in the kernels' arrays).
double obstacle_margin(const Obstacle& ob) {
  double extent = std::max({ob.size.maxCoeff(), ob.radius, ob.length});
  double center = ob.center.cwiseAbs().maxCoeff();
  if (ob.type == Shape::Type::Mesh) {
    const auto [box_center, half] = mesh_box(ob);
    extent = 2 * half.maxCoeff();
    center = std::max(center, box_center.cwiseAbs().maxCoeff());
  }
  return kRelativeMargin * (1 + center + extent);
}

double max_obstacle_margin(const Scene& scene) {
  double m = 0;
  for (const auto& ob : scene.obstacles()) m = std::max(m, obstacle_margin(ob));
  return m;
}

/// Largest off-axis entry treated as zero: a box turned by a quarter turn about a world axis has
/// entries of about 1e-16 where its matrix should have zeros.
constexpr double kAxisTolerance = 1e-9;

/// For a box whose axes are the world's in some order (signs free, each off-axis entry of its
/// rotation at most kAxisTolerance): its half extents `half` along the world axes, grown by
/// what the off-axis entries can add (so the box stays inside); else nothing.
std::optional<Eigen::Vector3d> world_half_extents(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& half) {
  // Row c of the rotation (column c of its transpose): the box axis along world axis c.
  const auto axes = permutation_rows(rotation.transpose(), kAxisTolerance);
  if (!axes) return std::nullopt;
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) {  // world axis c: (R u)_c = sum_r R(c, r) u_r, |u_r| <= half_r
    const int aligned = (*axes)[c];
    out[c] = half[aligned];
    for (int r = 0; r < 3; ++r)
      if (r != aligned) out[c] += std::abs(rotation(c, r)) * half[r];
  }
  return out;
}

spheres::Obstacles build_obstacles(const Scene& scene) {
  spheres::Obstacles o;
  for (std::size_t index = 0; index < scene.obstacles().size(); ++index) {
    const auto& ob = scene.obstacles()[index];
    const Eigen::Matrix3d rotation = ob.orientation.toRotationMatrix();
    const double margin = obstacle_margin(ob);
    const auto f = [](double v) { return static_cast<float>(v); };
    switch (ob.type) {
      case Shape::Type::Box:
        if (const auto half = world_half_extents(rotation, ob.size / 2)) {
          o.ux.push_back(f(ob.center.x())), o.uy.push_back(f(ob.center.y())), o.uz.push_back(f(ob.center.z()));
          o.uhx.push_back(f(half->x() + margin));
          o.uhy.push_back(f(half->y() + margin));
          o.uhz.push_back(f(half->z() + margin));
          o.aabb_index.push_back(static_cast<int>(index));
          break;
        }
        [[fallthrough]];
      case Shape::Type::Mesh: {  // a mesh: its bound, a box that is not solid
        const bool solid = ob.type == Shape::Type::Box;
        const auto [center, half] = solid ? std::pair{ob.center, Eigen::Vector3d(ob.size / 2)} : mesh_box(ob);
        o.bx.push_back(f(center.x())), o.by.push_back(f(center.y())), o.bz.push_back(f(center.z()));
        const Eigen::Matrix3d to_box = rotation.transpose();
        std::vector<float>* rows[9] = {&o.r00, &o.r01, &o.r02, &o.r10, &o.r11, &o.r12, &o.r20, &o.r21, &o.r22};
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) rows[3 * r + c]->push_back(f(to_box(r, c)));
        o.hx.push_back(f(half.x() + margin));
        o.hy.push_back(f(half.y() + margin));
        o.hz.push_back(f(half.z() + margin));
        o.box_index.push_back(static_cast<int>(index));
        o.box_solid.push_back(solid);
        break;
      }
      case Shape::Type::Cylinder: {
        const Eigen::Vector3d axis = rotation.col(2);
        o.cx.push_back(f(ob.center.x())), o.cy.push_back(f(ob.center.y())), o.cz.push_back(f(ob.center.z()));
        o.ax.push_back(f(axis.x())), o.ay.push_back(f(axis.y())), o.az.push_back(f(axis.z()));
        o.chl.push_back(f(ob.length / 2 + margin));
        o.cr.push_back(f(ob.radius + margin));
        o.cylinder_index.push_back(static_cast<int>(index));
        break;
      }
      case Shape::Type::Sphere:
        o.sx.push_back(f(ob.center.x())), o.sy.push_back(f(ob.center.y())), o.sz.push_back(f(ob.center.z()));
        o.sr.push_back(f(ob.radius + margin));
        o.sphere_index.push_back(static_cast<int>(index));
        break;
    }
  }
  pad({&o.ux, &o.uy, &o.uz, &o.uhx, &o.uhy, &o.uhz}, {kFar, kFar, kFar, 0, 0, 0});
  pad({&o.bx, &o.by, &o.bz, &o.r00, &o.r01, &o.r02, &o.r10, &o.r11, &o.r12, &o.r20, &o.r21, &o.r22,
       &o.hx, &o.hy, &o.hz},
      {kFar, kFar, kFar, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0});
  pad({&o.cx, &o.cy, &o.cz, &o.ax, &o.ay, &o.az, &o.chl, &o.cr}, {kFar, kFar, kFar, 0, 0, 1, 0, 0});
  pad({&o.sx, &o.sy, &o.sz, &o.sr}, {kFar, kFar, kFar, 0});
  for (auto* index : {&o.aabb_index, &o.box_index, &o.cylinder_index, &o.sphere_index})
    while (index->size() % spheres::kLanes != 0) index->push_back(-1);
  o.box_solid.resize(o.box_index.size(), 1);
  return o;
}

/// Scratch of one check: the posed spheres and link frames and, for the exact
/// confirmations, the link frames of one state, the robot primitives' bounds in it and their
/// FCL objects (posed only when a filter cannot decide).
struct SphereScratch : BackendScratch {
  spheres::Posed posed;
  std::vector<Eigen::Isometry3d> frames;
  int frames_of = -1;  ///< the state `frames` and `bounds` hold, -1: none
  /// Per link, for the state frames_of: `frames` holds its frame.
  std::vector<unsigned char> frame_set;
  std::vector<PrimitiveBound> bounds;                          ///< per robot primitive
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> parts;  ///< per robot primitive
  /// Per primitive, for the state frames_of: bit 0 `bounds`, bit 1 `parts` posed.
  std::vector<unsigned char> posed_flags;
  /// Off: every contact of the cover counts, as in "cover" (CollisionBackend::set_confirmations).
  bool confirmations = true;
};

/// The sphere cover decides every free state and pair. With `exact`, a contact it reports is
/// confirmed on the exact primitives (link vs obstacle, link vs link): first the separation
/// filters, then FCL where they cannot decide. So the backend answers as FCL does while GJK runs
/// only where the spheres touch and no filter proves the primitives apart. Without, the contact
/// stands (the static links' scene contact and the free tables stay exact proofs).
class SphereBackend final : public CollisionBackend {
 public:
  SphereBackend(const Robot& robot, const Scene& scene, bool exact)
      : robot_(robot), exact_(exact), model_(build_model(robot, scene, max_obstacle_margin(scene), exact)),
        obstacles_(build_obstacles(scene)) {
    if (!exact_) return;  // no confirmations: no FCL objects
    for (const auto& o : scene.obstacles()) {
      auto object = std::make_unique<fcl::CollisionObjectd>(make_geometry(o));
      object->setTransform(o.orientation.toRotationMatrix(), o.center);
      object->computeAABB();
      scene_bounds_.push_back(transformed(local_bound(*object->collisionGeometry()), o.pose()));
      scene_objects_.push_back(std::move(object));
    }
    const auto& prims = robot_.impl().primitives;
    link_parts_.resize(model_.links);
    for (std::size_t p = 0; p < prims.size(); ++p) {
      link_parts_[prims[p].link].push_back(static_cast<int>(p));
      part_bounds_.push_back(transformed(local_bound(*prims[p].geometry), prims[p].origin));
    }
  }

  int batch_width() const override { return spheres::kBatch; }

  std::unique_ptr<BackendScratch> make_scratch() const override {
    auto scratch = std::make_unique<SphereScratch>();
    scratch->posed.resize(model_, obstacles_);
    scratch->frames.resize(model_.links);
    scratch->frame_set.assign(model_.links, 0);
    if (!exact_) return scratch;
    for (const auto& prim : robot_.impl().primitives)
      scratch->parts.push_back(std::make_unique<fcl::CollisionObjectd>(prim.geometry));
    scratch->bounds.resize(scratch->parts.size());
    scratch->posed_flags.assign(scratch->parts.size(), 0);
    return scratch;
  }

  void pose(BackendScratch& scratch, const double* states, int count) const override {
    auto& c = static_cast<SphereScratch&>(scratch);
    c.frames_of = -1;
    spheres::pose(model_, states, count, c.posed);
  }

  bool scene_free(BackendScratch& scratch, int i) const override {
    auto& c = static_cast<SphereScratch&>(scratch);
    Query query{this, &c};
    return spheres::scene_free(model_, obstacles_, c.posed, i, query.confirm());
  }

  bool pose_scene_free(BackendScratch& scratch, const double* q) const override {
    auto& c = static_cast<SphereScratch&>(scratch);
    c.frames_of = -1;
    Query query{this, &c};
    return spheres::pose_scene_free(model_, obstacles_, q, c.posed, query.confirm());
  }

  Screen screen(BackendScratch& scratch, int count) const override {
    auto& c = static_cast<SphereScratch&>(scratch);
    if (count == 1) return {1u, 0u};  // one state: the per-state tests are as cheap as the screen
    Query query{this, &c};
    Screen out;
    out.suspects = spheres::suspects(model_, obstacles_, c.posed, count, query.confirm(), &out.invalid);
    return out;
  }

  bool self_free(BackendScratch& scratch, int i) const override {
    auto& c = static_cast<SphereScratch&>(scratch);
    Query query{this, &c};
    return spheres::self_free(model_, c.posed, i, query.confirm());
  }

  bool confirms() const override { return exact_; }

  void set_confirmations(BackendScratch& scratch, bool on) const override {
    static_cast<SphereScratch&>(scratch).confirmations = on;
  }

  bool certifies() const override { return true; }

  void certify(BackendScratch& scratch, int count, const double* delta, double* tau) const override {
    spheres::certify(model_, obstacles_, static_cast<SphereScratch&>(scratch).posed, count, delta, tau);
  }

 private:
  /// What the kernels' confirmation callbacks see.
  struct Query {
    const SphereBackend* backend;
    SphereScratch* scratch;
    spheres::Confirm confirm() {
      spheres::Confirm out;
      if (!backend->exact_ || !scratch->confirmations) return out;  // every sphere contact counts
      out.scene = &scene_contact;
      out.self = &self_contact;
      out.context = this;
      return out;
    }
  };

  /// Makes state i the one whose link frames, primitive bounds and FCL objects are posed (on
  /// first use, from the frames the kernels' kinematics computed, which agree with
  /// Robot::link_frames to rounding).
  void pose_state(SphereScratch& c, int i) const {
    if (c.frames_of == i) return;
    std::fill(c.frame_set.begin(), c.frame_set.end(), 0);
    std::fill(c.posed_flags.begin(), c.posed_flags.end(), 0);
    c.frames_of = i;
  }

  /// Link l's frame in the state pose_state() last took.
  const Eigen::Isometry3d& frame(SphereScratch& c, int l) const {
    if (!c.frame_set[l]) {
      double f[12];
      spheres::link_frame(c.posed, c.frames_of, l, f);
      Eigen::Matrix3d r;
      r << f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8];
      c.frames[l].linear() = r;
      c.frames[l].translation() = Eigen::Vector3d(f[9], f[10], f[11]);
      c.frame_set[l] = 1;
    }
    return c.frames[l];
  }

  /// Primitive p's bound, posed for the state pose_state() last took.
  const PrimitiveBound& bound(SphereScratch& c, int p) const {
    if (!(c.posed_flags[p] & 1)) {
      c.bounds[p] = transformed(part_bounds_[p], frame(c, robot_.impl().primitives[p].link));
      c.posed_flags[p] |= 1;
    }
    return c.bounds[p];
  }

  /// Primitive p's FCL object, posed for the state pose_state() last took.
  const fcl::CollisionObjectd& part(SphereScratch& c, int p) const {
    if (!(c.posed_flags[p] & 2)) {
      const auto& prim = robot_.impl().primitives[p];
      const Eigen::Isometry3d pose = frame(c, prim.link) * prim.origin;
      c.parts[p]->setTransform(pose.linear(), pose.translation());
      c.parts[p]->computeAABB();
      c.posed_flags[p] |= 2;
    }
    return *c.parts[p];
  }

  static bool scene_contact(void* context, int i, int l, int obstacle) {
    auto& q = *static_cast<Query*>(context);
    const SphereBackend& self = *q.backend;
    SphereScratch& c = *q.scratch;
    self.pose_state(c, i);
    const PrimitiveBound& ob = self.scene_bounds_[obstacle];
    for (int p : self.link_parts_[l]) {
      const PrimitiveBound& part = self.bound(c, p);
      if (certainly_touch(part, ob)) return true;
      if (may_touch(part, ob) && objects_touch_either(self.part(c, p), *self.scene_objects_[obstacle]))
        return true;
    }
    return false;
  }

  static bool self_contact(void* context, int i, int a, int b) {
    auto& q = *static_cast<Query*>(context);
    const SphereBackend& self = *q.backend;
    SphereScratch& c = *q.scratch;
    self.pose_state(c, i);
    for (int pa : self.link_parts_[a])
      for (int pb : self.link_parts_[b]) {
        const PrimitiveBound &xa = self.bound(c, pa), &xb = self.bound(c, pb);
        if (certainly_touch(xa, xb)) return true;
        if (may_touch(xa, xb) && objects_touch_either(self.part(c, pa), self.part(c, pb))) return true;
      }
    return false;
  }

  Robot robot_;
  bool exact_;
  spheres::Model model_;
  spheres::Obstacles obstacles_;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> scene_objects_;  ///< scene order
  std::vector<PrimitiveBound> scene_bounds_;  ///< scene order, world frame
  std::vector<std::vector<int>> link_parts_;  ///< per link: its robot primitives
  std::vector<PrimitiveBound> part_bounds_;   ///< per robot primitive, link frame
};

}  // namespace

std::unique_ptr<CollisionBackend> make_sphere_backend(const Robot& robot, const Scene& scene, bool exact) {
  return std::make_unique<SphereBackend>(robot, scene, exact);
}

}  // namespace simpnet::detail
