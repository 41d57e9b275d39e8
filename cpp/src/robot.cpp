#include "simpnet/robot.h"

#include <console_bridge/console.h>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>

#include "mesh_path.h"
#include "robot_impl.h"
#include "skip_cache.h"
#include "srdf.h"
#include "urdf_structure.h"
#include "simpnet/resources.h"

namespace simpnet {
namespace {

bool within_extent(const Eigen::Vector3d& v) { return v.cwiseAbs().maxCoeff() <= kMaxExtent; }

Eigen::Isometry3d to_isometry(const KDL::Frame& f) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    t.translation()[r] = f.p[r];
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = f.M(r, c);
  }
  return t;
}

/// The collision shapes of one URDF link, posed in the link frame; meshes read from the files
/// `roots` resolve their filenames to.
std::vector<Shape> link_shapes(const urdf::Link& link, const detail::MeshPathRoots& roots,
                               const std::string& source) {
  std::vector<Shape> shapes;
  for (const auto& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    Shape shape;
    const urdf::Pose& origin = collision->origin;
    shape.center << origin.position.x, origin.position.y, origin.position.z;
    shape.orientation = Eigen::Quaterniond(origin.rotation.w, origin.rotation.x,
                                           origin.rotation.y, origin.rotation.z).normalized();
    switch (collision->geometry->type) {
      case urdf::Geometry::BOX: {
        auto box = std::static_pointer_cast<urdf::Box>(collision->geometry);
        shape.type = Shape::Type::Box;
        shape.size << box->dim.x, box->dim.y, box->dim.z;
        break;
      }
      case urdf::Geometry::CYLINDER: {
        auto cyl = std::static_pointer_cast<urdf::Cylinder>(collision->geometry);
        shape.type = Shape::Type::Cylinder;
        shape.radius = cyl->radius;
        shape.length = cyl->length;
        break;
      }
      case urdf::Geometry::SPHERE: {
        auto sph = std::static_pointer_cast<urdf::Sphere>(collision->geometry);
        shape.type = Shape::Type::Sphere;
        shape.radius = sph->radius;
        break;
      }
      case urdf::Geometry::MESH: {
        auto mesh = std::static_pointer_cast<urdf::Mesh>(collision->geometry);
        const std::string context = source + ": link '" + link.name + "': ";
        shape.type = Shape::Type::Mesh;
        shape.mesh = load_mesh(detail::resolve_mesh_path(mesh->filename, roots, context),
                               Eigen::Vector3d(mesh->scale.x, mesh->scale.y, mesh->scale.z),
                               context);
        break;
      }
      default:
        throw std::invalid_argument(source + ": link '" + link.name +
                                    "' has collision geometry of an unknown type; expected box, "
                                    "cylinder, sphere or mesh");
    }
    const bool positive =
        shape.type == Shape::Type::Mesh ||  // load_mesh checked it
        (shape.type == Shape::Type::Box
             ? (shape.size.array() > 0).all() && shape.size.allFinite()
             : shape.radius > 0 && std::isfinite(shape.radius) &&
                   (shape.type != Shape::Type::Cylinder ||
                    (shape.length > 0 && std::isfinite(shape.length))));
    if (!positive)
      throw std::invalid_argument(source + ": link '" + link.name +
                                  "' has a collision primitive with a non-positive size");
    if (!within_extent(shape.center) || !within_extent(shape.size) ||
        shape.radius > kMaxExtent || shape.length > kMaxExtent)
      throw std::invalid_argument(source + ": link '" + link.name +
                                  "' has a collision primitive larger or farther than 1e6 m");
    shapes.push_back(shape);
  }
  return shapes;
}

bool is_moving(const urdf::Joint& joint) {
  return joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS ||
         joint.type == urdf::Joint::PRISMATIC;
}

const char* joint_type_name(const urdf::Joint& joint) {
  switch (joint.type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

/// Every link of the subtree below `root` (root first, parents before children). Iterative:
/// check_urdf_structure has made the graph a tree of at most kMaxUrdfLinks links.
std::vector<urdf::LinkConstSharedPtr> subtree(const urdf::LinkConstSharedPtr& root) {
  std::vector<urdf::LinkConstSharedPtr> order{root};
  for (std::size_t i = 0; i < order.size(); ++i)
    for (const auto& child : order[i]->child_links) order.push_back(child);
  return order;
}

/// Refuses joints the planner cannot move or hold (floating, planar, unknown) below `base`:
/// kdl_parser would turn them into fixed joints without a word.
void check_joint_types(const std::vector<urdf::LinkConstSharedPtr>& links, const std::string& source) {
  for (const auto& link : links)
    for (const auto& joint : link->child_joints)
      if (!is_moving(*joint) && joint->type != urdf::Joint::FIXED)
        throw std::invalid_argument(source + ": joint '" + joint->name + "' is " +
                                    joint_type_name(*joint) +
                                    "; expected revolute, continuous, prismatic or fixed joints");
}

/// The default tip: below the last moving joint of the one chain the moving joints form, down
/// its fixed joints as long as they do not branch. Throws when there is no moving joint or
/// the moving joints end in several branches (the tip is then the user's choice).
std::string default_tip(const urdf::ModelInterface& model,
                        const std::vector<urdf::LinkConstSharedPtr>& links,
                        const std::string& base, const std::string& source) {
  // A moving joint is the chain's last when no moving joint lies below it.
  std::map<std::string, bool> moving_below;  // link -> a moving joint in its subtree
  for (auto it = links.rbegin(); it != links.rend(); ++it) {
    bool below = false;
    for (const auto& joint : (*it)->child_joints)
      below = below || is_moving(*joint) || moving_below[joint->child_link_name];
    moving_below[(*it)->name] = below;
  }
  std::vector<std::string> last;  // joints that end a chain of moving joints
  for (const auto& link : links)
    for (const auto& joint : link->child_joints)
      if (is_moving(*joint) && !moving_below[joint->child_link_name]) last.push_back(joint->name);
  if (last.empty())
    throw std::invalid_argument(
        source + (model.joints_.empty() ? ": the URDF has no joints"
                                        : ": no movable joint below base_link '" + base + "'") +
        "; a robot needs at least one revolute, continuous or prismatic joint");
  if (last.size() > 1)
    throw std::invalid_argument(source + ": the moving joints below base_link '" + base +
                                "' end in several branches (joints '" + last[0] + "' and '" +
                                last[1] + "'); pass tip_link to choose the chain's end");
  urdf::LinkConstSharedPtr tip = model.getLink(model.getJoint(last[0])->child_link_name);
  while (tip->child_links.size() == 1) tip = tip->child_links[0];
  return tip->name;
}

/// The links from `base` down to `tip`, base first; throws unless tip lies below base and a
/// moving joint lies between them.
std::vector<std::string> chain_links(const urdf::ModelInterface& model, const std::string& base,
                                     const std::string& tip, const std::string& source) {
  std::vector<std::string> chain;
  bool moves = false;
  for (auto link = model.getLink(tip); link; link = link->getParent()) {
    chain.push_back(link->name);
    if (link->name == base) {
      if (!moves)
        throw std::invalid_argument(source + ": the chain from base_link '" + base +
                                    "' to tip_link '" + tip + "' has no movable joint");
      std::reverse(chain.begin(), chain.end());
      return chain;
    }
    moves = moves || (link->parent_joint && is_moving(*link->parent_joint));
  }
  throw std::invalid_argument("tip_link: '" + tip + "' is not below base_link '" + base +
                              "' in " + source);
}

/// The joint's motion for value q, in the joint frame.
Eigen::Isometry3d joint_motion(const Robot::Impl::Segment& seg, double q) {
  using Motion = Robot::Impl::Segment::Motion;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (seg.motion == Motion::Revolute)
    t.linear() = Eigen::AngleAxisd(q, seg.axis).toRotationMatrix();
  else if (seg.motion == Motion::Prismatic)
    t.translation() = q * seg.axis;
  return t;
}

/// Forward kinematics over the plain segments: link frames (links() order, may be null) and
/// joint-origin positions (dof x 3 row-major, may be null). Allocation-free and thread-safe.
void forward_kinematics(const Robot::Impl& impl, const double* q, Eigen::Isometry3d* frames,
                        double* joint_origins) {
  Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
  if (frames) frames[0] = f;
  for (std::size_t s = 0; s < impl.segments.size(); ++s) {
    const auto& seg = impl.segments[s];
    f = f * seg.origin;
    if (seg.joint >= 0) {
      if (joint_origins) Eigen::Map<Eigen::Vector3d>(joint_origins + 3 * seg.joint) = f.translation();
      f = f * joint_motion(seg, q[seg.joint]);
    }
    if (frames) frames[s + 1] = f;
  }
}

void compute_link_frames(const Robot::Impl& impl, const double* q, Eigen::Isometry3d* frames) {
  forward_kinematics(impl, q, frames, nullptr);
}

/// Link pairs to skip: adjacent, always touching, or never touching over the samples.
std::vector<std::pair<int, int>> compute_skip_pairs(const Robot::Impl& impl,
                                                     const SelfCollisionOptions& options) {
  const int n_links = static_cast<int>(impl.links.size());
  std::vector<std::vector<int>> prims_of(n_links);
  for (int p = 0; p < static_cast<int>(impl.primitives.size()); ++p)
    prims_of[impl.primitives[p].link].push_back(p);

  std::vector<std::pair<int, int>> skip;
  struct Candidate { int a, b, hits = 0, tested = 0; };
  std::vector<Candidate> candidates;
  for (int a = 0; a < n_links; ++a)
    for (int b = a + 1; b < n_links; ++b) {
      if (b == a + 1 || prims_of[a].empty() || prims_of[b].empty())
        skip.emplace_back(a, b);  // adjacent, or one side has nothing to collide
      else
        candidates.push_back({a, b});
    }

  std::vector<fcl::CollisionObjectd> objects;
  objects.reserve(impl.primitives.size());
  for (const auto& prim : impl.primitives) objects.emplace_back(prim.geometry);
  std::vector<Eigen::Isometry3d> frames(n_links);
  std::mt19937 rng(options.seed);
  const int dof = static_cast<int>(impl.joint_names.size());
  std::vector<double> q(dof);
  std::vector<Candidate*> open;
  for (auto& c : candidates) open.push_back(&c);
  for (int sample = 0; sample < options.samples && !open.empty(); ++sample) {
    for (int j = 0; j < dof; ++j)
      q[j] = std::uniform_real_distribution<double>(impl.default_lower[j], impl.default_upper[j])(rng);
    compute_link_frames(impl, q.data(), frames.data());
    for (std::size_t p = 0; p < objects.size(); ++p) {
      const auto& prim = impl.primitives[p];
      const Eigen::Isometry3d pose = frames[prim.link] * prim.origin;
      objects[p].setTransform(pose.linear(), pose.translation());
      objects[p].computeAABB();
    }
    std::vector<Candidate*> still_open;
    for (Candidate* c : open) {
      bool touch = false;
      for (int pa : prims_of[c->a]) {
        for (int pb : prims_of[c->b])
          if (detail::objects_touch(objects[pa], objects[pb])) { touch = true; break; }
        if (touch) break;
      }
      c->hits += touch;
      c->tested += 1;
      if (c->hits == 0 || c->hits == c->tested) still_open.push_back(c);  // never or always so far
    }
    open.swap(still_open);
  }
  for (Candidate* c : open) skip.emplace_back(c->a, c->b);
  std::sort(skip.begin(), skip.end());
  return skip;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileNotFoundError("urdf: no such file: '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The urdfdom model of `xml`, its link/joint graph checked to be a tree first.
urdf::ModelInterfaceSharedPtr parse_model(const std::string& xml, const std::string& source) {
  detail::check_urdf_structure(xml, source);
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    throw std::invalid_argument(source + ": malformed URDF: " + e.what());
  }
  if (!model || !model->getRoot())
    throw std::invalid_argument(source + ": malformed URDF (urdfdom could not parse it)");
  return model;
}

/// The URDF joint origin (parent link -> joint frame) of the joint above `child`, from
/// kdl_parser's segment: kdl_parser builds each segment with its tip at the URDF joint origin and
/// the joint axis expressed in the parent frame, so pose(0) is the origin (zero offset, unit
/// scale). Sets `axis` to the joint axis in the joint frame (meaningless for a fixed joint).
Eigen::Isometry3d joint_origin(const KDL::Tree& tree, const urdf::Joint& joint,
                               Eigen::Vector3d* axis, const std::string& source) {
  const auto it = tree.getSegments().find(joint.child_link_name);
  if (it == tree.getSegments().end())
    throw std::invalid_argument(source + ": kdl_parser built no segment for joint '" + joint.name + "'");
  const KDL::Segment& seg = GetTreeElementSegment(it->second);
  const KDL::Vector a = seg.getJoint().JointAxis();
  // urdfdom accepts <axis xyz="0 0 0">; kdl_parser then builds NaN frames (and NaN poses
  // collide with nothing).
  if (is_moving(joint) && (!(a.Norm() > 1e-12) || !std::isfinite(a.Norm())))
    throw std::invalid_argument(source + ": joint '" + joint.name +
                                "' has a zero or non-finite axis; expected a direction");
  const Eigen::Isometry3d origin = to_isometry(seg.pose(0.0));
  if (!within_extent(origin.translation()))
    throw std::invalid_argument(source + ": joint '" + joint.name +
                                "' has an origin farther than 1e6 m (or not finite)");
  *axis = (origin.linear().transpose() * Eigen::Vector3d(a.x(), a.y(), a.z())).normalized();
  return origin;
}

/// The joint's hard limits ([-pi, pi] for a continuous joint or one without limits).
std::pair<double, double> joint_limits(const urdf::Joint& joint, const std::string& source) {
  double l = -kPi, u = kPi;
  if (joint.type != urdf::Joint::CONTINUOUS && joint.limits) {
    l = joint.limits->lower;
    u = joint.limits->upper;
  }
  if (!(l < u))
    throw std::invalid_argument(source + ": joint '" + joint.name + "' has limits lower >= upper");
  // A span beyond double range (e.g. +-1e308) breaks uniform sampling and step counts.
  if (!std::isfinite(u - l) ||
      (joint.type == urdf::Joint::PRISMATIC && std::max(std::abs(l), std::abs(u)) > kMaxExtent))
    throw std::invalid_argument(source + ": joint '" + joint.name +
                                "' has limits too far apart (upper - lower not finite, or "
                                "prismatic travel beyond 1e6 m)");
  return {l, u};
}

/// Appends the moving joint `joint` (its origin already in the previous moving link's frame) to
/// the chain: a segment, a link, a joint name and its bounds.
void add_moving_joint(const urdf::Joint& joint, const Eigen::Isometry3d& origin,
                      const Eigen::Vector3d& axis, Robot::Impl& impl, const std::string& source) {
  using Segment = Robot::Impl::Segment;
  Segment seg;
  seg.motion = joint.type == urdf::Joint::PRISMATIC ? Segment::Motion::Prismatic
                                                     : Segment::Motion::Revolute;
  seg.joint = static_cast<int>(impl.joint_names.size());
  seg.origin = origin;
  seg.axis = axis;
  impl.segments.push_back(seg);
  impl.links.push_back({joint.child_link_name, {}, {}});
  impl.joint_names.push_back(joint.name);
  const auto [l, u] = joint_limits(joint, source);
  const int dof = static_cast<int>(impl.joint_names.size());
  impl.hard_lower.conservativeResize(dof), impl.hard_upper.conservativeResize(dof);
  impl.default_lower.conservativeResize(dof), impl.default_upper.conservativeResize(dof);
  impl.hard_lower[dof - 1] = l, impl.hard_upper[dof - 1] = u;
  impl.max_velocity.conservativeResize(dof);
  impl.max_velocity[dof - 1] =
      joint.limits && joint.limits->velocity > 0 && std::isfinite(joint.limits->velocity)
          ? joint.limits->velocity
          : std::numeric_limits<double>::quiet_NaN();
  // Planning bounds: revolute joints clipped to one turn, prismatic ones to kMaxBound.
  const double clip = joint.type == urdf::Joint::PRISMATIC ? kMaxBound : kPi;
  impl.default_lower[dof - 1] = std::max(l, -clip);
  impl.default_upper[dof - 1] = std::min(u, clip);
}

/// Walks the robot (base_link's subtree) from the base: every moving joint on the base -> tip
/// chain starts a link of impl.links; every link on a fixed joint rides on its nearest moving
/// ancestor, its shapes posed there by the composed fixed transforms. A moving joint off the
/// chain is refused: the checker could not pose what it moves.
void build_links(const urdf::ModelInterface& model, const KDL::Tree& tree,
                 const std::vector<std::string>& chain, const detail::MeshPathRoots& roots,
                 Robot::Impl& impl, const std::string& source) {
  const std::set<std::string> on_chain(chain.begin(), chain.end());
  struct Rider {
    urdf::LinkConstSharedPtr link;
    int owner;               ///< index into impl.links
    Eigen::Isometry3d pose;  ///< link frame in the owner's frame
    bool at_owner;           ///< pose is the identity (the owner itself): nothing to compose
  };
  impl.links = {{impl.base_link, {}, {}}};
  std::vector<Rider> todo{{model.getLink(impl.base_link), 0, Eigen::Isometry3d::Identity(), true}};
  while (!todo.empty()) {
    const Rider r = todo.back();
    todo.pop_back();
    const std::string owner = impl.links[r.owner].name;  // (links grows below)
    impl.link_index[r.link->name] = r.owner;
    for (Shape shape : link_shapes(*r.link, roots, source)) {
      if (!r.at_owner) {
        const Eigen::Isometry3d pose = r.pose * shape.pose();
        shape.center = pose.translation();
        shape.orientation = Eigen::Quaterniond(pose.linear()).normalized();
        if (!within_extent(shape.center))
          throw std::invalid_argument(source + ": link '" + r.link->name +
                                      "' has a collision primitive farther than 1e6 m from link '" +
                                      owner + "'");
      }
      impl.links[r.owner].shapes.push_back(shape);
      impl.links[r.owner].shape_links.push_back(r.link->name);
    }
    if (r.link->name == impl.tip_link) impl.tip_offset = r.pose;
    for (const auto& joint : r.link->child_joints) {
      Eigen::Vector3d axis;
      const Eigen::Isometry3d origin = joint_origin(tree, *joint, &axis, source);
      const Eigen::Isometry3d pose = r.at_owner ? origin : r.pose * origin;
      const auto child = model.getLink(joint->child_link_name);
      if (!is_moving(*joint)) {
        if (!within_extent(pose.translation()))
          throw std::invalid_argument(source + ": link '" + child->name +
                                      "' lies farther than 1e6 m from link '" + owner + "'");
        todo.push_back({child, r.owner, pose, false});
        continue;
      }
      if (!on_chain.count(child->name))
        throw std::invalid_argument(
            source + ": joint '" + joint->name + "' (" + joint_type_name(*joint) +
            ") moves link '" + child->name + "' off the chain from base_link '" + impl.base_link +
            "' to tip_link '" + impl.tip_link +
            "'; every moving joint must lie on the chain (links on fixed joints ride on their "
            "moving parent): choose a tip_link below it, or make it fixed");
      if (r.owner + 1 != static_cast<int>(impl.links.size()))
        throw std::logic_error("build_links: chain joints out of order");
      if (!within_extent(pose.translation()))
        throw std::invalid_argument(source + ": joint '" + joint->name +
                                    "' lies farther than 1e6 m from link '" + owner + "'");
      add_moving_joint(*joint, pose, axis, impl, source);
      todo.push_back({child, static_cast<int>(impl.links.size()) - 1,
                      Eigen::Isometry3d::Identity(), true});
    }
  }
}

/// The link pairs an SRDF disables, as links indices (sorted, a < b). Links above base_link
/// are not part of the robot: their pairs are dropped; a name the URDF lacks is refused.
std::vector<std::pair<int, int>> srdf_skip_pairs(const Robot::Impl& impl,
                                                 const urdf::ModelInterface& model,
                                                 const detail::SrdfCollisions& srdf,
                                                 const std::string& source) {
  // -1: in the URDF, not in the robot.
  auto index = [&](const std::string& name) {
    if (!model.getLink(name))
      throw std::invalid_argument("srdf: names link '" + name + "', which " + source +
                                  " does not have");
    const auto it = impl.link_index.find(name);
    return it == impl.link_index.end() ? -1 : it->second;
  };
  auto ordered = [](int a, int b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
  const int n_links = static_cast<int>(impl.links.size());
  std::set<std::pair<int, int>> skip;
  for (const auto& [a, b] : srdf.disabled) {
    const int ia = index(a), ib = index(b);
    if (ia >= 0 && ib >= 0 && ia != ib) skip.insert(ordered(ia, ib));
  }
  for (const auto& name : srdf.disabled_default) {
    const int i = index(name);
    if (i < 0) continue;
    for (int j = 0; j < n_links; ++j)
      if (j != i) skip.insert(ordered(i, j));
  }
  // enable_collisions wins: for links merged onto one moving link it turns the merged pair
  // back on (checking more is the safe side).
  for (const auto& [a, b] : srdf.enabled) {
    const int ia = index(a), ib = index(b);
    if (ia >= 0 && ib >= 0) skip.erase(ordered(ia, ib));
  }
  return {skip.begin(), skip.end()};
}

/// Adds the pairs where one side has no shapes (nothing to check): kept in the skip list so
/// that it reads the same whichever way it was made.
void add_empty_pairs(const Robot::Impl& impl, std::vector<std::pair<int, int>>& skip) {
  const int n_links = static_cast<int>(impl.links.size());
  for (int a = 0; a < n_links; ++a)
    for (int b = a + 1; b < n_links; ++b)
      if (impl.links[a].shapes.empty() || impl.links[b].shapes.empty()) skip.emplace_back(a, b);
  std::sort(skip.begin(), skip.end());
  skip.erase(std::unique(skip.begin(), skip.end()), skip.end());
}

/// The skip pairs without an SRDF: from the disk cache under `cache_key`, else computed and
/// stored there.
std::vector<std::pair<int, int>> computed_skip_pairs(Robot::Impl& impl,
                                                     const SelfCollisionOptions& options,
                                                     const std::string& cache_key) {
  // Bump the version when compute_skip_pairs changes what it returns.
  const std::uint64_t key = detail::fnv1a64("skip-pairs v1\0" + cache_key);
  std::vector<std::string> names;
  for (const auto& link : impl.links) names.push_back(link.name);
  const std::string dir = detail::skip_cache_dir();
  if (auto cached = detail::load_skip_cache(dir, key, names)) {
    impl.skip_source = "cache";
    return *cached;
  }
  auto skip = compute_skip_pairs(impl, options);
  impl.skip_source = "computed";
  detail::store_skip_cache(dir, key, names, skip);
  return skip;
}

/// The primitives of every link, the link pairs self-collision skips (from the SRDF when one
/// is given, else computed or cached) and the primitive pairs it checks.
void build_self_collision(Robot::Impl& impl, const SelfCollisionOptions& options,
                          const urdf::ModelInterface& model, const detail::SrdfCollisions* srdf,
                          const std::string& cache_key, const std::string& source) {
  for (int l = 0; l < static_cast<int>(impl.links.size()); ++l)
    for (const auto& shape : impl.links[l].shapes)
      impl.primitives.push_back({l, shape.pose(), detail::make_geometry(shape)});
  if (srdf) {
    impl.skip_links = srdf_skip_pairs(impl, model, *srdf, source);
    impl.skip_source = "srdf";
  } else {
    impl.skip_links = computed_skip_pairs(impl, options, cache_key);
  }
  add_empty_pairs(impl, impl.skip_links);
  for (int a = 0; a < static_cast<int>(impl.primitives.size()); ++a)
    for (int b = a + 1; b < static_cast<int>(impl.primitives.size()); ++b) {
      const std::pair<int, int> links(impl.primitives[a].link, impl.primitives[b].link);
      if (links.first != links.second &&
          !std::binary_search(impl.skip_links.begin(), impl.skip_links.end(), links))
        impl.self_pairs.emplace_back(a, b);
    }
}

/// The files and exact triangles of every mesh the robot checks, hashed: what the built robot
/// depends on beyond the URDF text.
std::string mesh_digest(const Robot::Impl& impl) {
  std::string digest;
  for (const auto& link : impl.links)
    for (const auto& shape : link.shapes) {
      if (shape.type != Shape::Type::Mesh) continue;
      const auto& mesh = *shape.mesh;
      std::string bytes = mesh.file + '\0';
      bytes.append(reinterpret_cast<const char*>(mesh.vertices.data()),
                   mesh.vertices.size() * sizeof(Eigen::Vector3d));
      bytes.append(reinterpret_cast<const char*>(mesh.triangles.data()),
                   mesh.triangles.size() * sizeof(mesh.triangles[0]));
      digest += "\0mesh " + std::to_string(detail::fnv1a64(bytes));
    }
  return digest;
}

/// Built robots by their inputs: computing the self-collision pairs samples thousands of
/// configurations. Bounded: a process loading many URDFs must not grow.
class RobotCache {
 public:
  std::shared_ptr<const Robot::Impl> find(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = robots_.find(key);
    return it == robots_.end() ? nullptr : it->second;
  }
  void add(const std::string& key, std::shared_ptr<const Robot::Impl> impl) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (robots_.size() >= 64) robots_.clear();
    robots_.emplace(key, std::move(impl));
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const Robot::Impl>> robots_;
};

}  // namespace

Robot::Robot(std::shared_ptr<const Impl> impl)
    : impl_(std::move(impl)), lower_(impl_->default_lower), upper_(impl_->default_upper) {}

Robot Robot::from_urdf(const std::string& path, const std::string& base_link,
                       const std::string& tip_link, const SelfCollisionOptions& self_collision,
                       const std::string& srdf, const PackageDirs& package_dirs) {
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  Robot robot = from_urdf_string(read_file(path), base_link, tip_link, self_collision, path, srdf,
                                 package_dirs, dir);
  auto impl = std::make_shared<Impl>(*robot.impl_);
  impl->urdf_path = path;
  return Robot(std::move(impl));
}

Robot Robot::from_urdf_string(const std::string& xml, const std::string& base_link,
                              const std::string& tip_link,
                              const SelfCollisionOptions& self_collision,
                              const std::string& source, const std::string& srdf,
                              const PackageDirs& package_dirs, const std::string& base_dir) {
  if (self_collision.samples < 0)
    throw std::invalid_argument("self_collision.samples: expected >= 0");
  detail::check_package_dirs(package_dirs);
  std::string srdf_text;
  std::optional<detail::SrdfCollisions> srdf_collisions;
  if (!srdf.empty()) srdf_collisions = detail::read_srdf_collisions(srdf, &srdf_text);
  static RobotCache cache;
  // What the skip pairs depend on (the disk cache's key), then the SRDF (the memory cache's).
  std::string inputs = xml + '\0' + base_link + '\0' + tip_link + '\0' +
                       std::to_string(self_collision.samples) + '\0' +
                       std::to_string(self_collision.seed);
  const auto cache_key = [&] { return inputs + '\0' + (srdf_collisions ? "srdf\0" + srdf_text : ""); };
  // Text naming no <mesh> is all the robot depends on; otherwise the mesh files are read first
  // and their contents join the keys (an edited mesh file must not be served from a cache).
  const bool may_have_meshes = xml.find("<mesh") != std::string::npos;
  if (!may_have_meshes)
    if (auto cached = cache.find(cache_key())) return Robot(cached);

  const urdf::ModelInterfaceSharedPtr model = parse_model(xml, source);
  auto impl = std::make_shared<Impl>();
  impl->name = model->getName();
  impl->base_link = base_link.empty() ? model->getRoot()->name : base_link;
  if (!model->getLink(impl->base_link))
    throw std::invalid_argument("base_link: no link named '" + impl->base_link + "' in " + source);
  const auto robot_links = subtree(model->getLink(impl->base_link));
  check_joint_types(robot_links, source);
  impl->tip_link = tip_link.empty() ? default_tip(*model, robot_links, impl->base_link, source)
                                    : tip_link;
  if (!model->getLink(impl->tip_link))
    throw std::invalid_argument("tip_link: no link named '" + impl->tip_link + "' in " + source);
  const std::vector<std::string> chain =
      chain_links(*model, impl->base_link, impl->tip_link, source);

  KDL::Tree tree;
  if (!kdl_parser::treeFromUrdfModel(*model, tree))
    throw std::invalid_argument(source + ": kdl_parser could not build a kinematic tree");
  build_links(*model, tree, chain, {base_dir, package_dirs}, *impl, source);
  if (may_have_meshes) {
    inputs += mesh_digest(*impl);
    if (auto cached = cache.find(cache_key())) return Robot(cached);
  }
  build_self_collision(*impl, self_collision, *model,
                       srdf_collisions ? &*srdf_collisions : nullptr, inputs, source);
  cache.add(cache_key(), impl);
  return Robot(impl);
}

Robot Robot::ur5e() { return from_urdf(find_data_file("robots/ur5e.urdf")); }

const std::string& Robot::name() const { return impl_->name; }
int Robot::dof() const { return static_cast<int>(impl_->joint_names.size()); }
const std::vector<std::string>& Robot::joint_names() const { return impl_->joint_names; }
const std::string& Robot::base_link() const { return impl_->base_link; }
const std::string& Robot::tip_link() const { return impl_->tip_link; }
const std::string& Robot::urdf_path() const { return impl_->urdf_path; }
const Config& Robot::lower() const { return lower_; }
const Config& Robot::upper() const { return upper_; }
const std::vector<Link>& Robot::links() const { return impl_->links; }

std::vector<CollisionShape> Robot::collision_shapes() const {
  std::vector<CollisionShape> out;
  for (int l = 0; l < static_cast<int>(impl_->links.size()); ++l) {
    const Link& link = impl_->links[l];
    for (std::size_t k = 0; k < link.shapes.size(); ++k)
      out.push_back({l, link.shape_links[k], link.shapes[k]});
  }
  return out;
}
const std::vector<std::pair<int, int>>& Robot::self_collision_skip() const {
  return impl_->skip_links;
}

void Robot::set_bounds(const Config& lower, const Config& upper) {
  check_config(lower, "lower");
  check_config(upper, "upper");
  for (int j = 0; j < dof(); ++j) {
    if (std::max(std::abs(lower[j]), std::abs(upper[j])) > kMaxBound)
      throw std::invalid_argument("lower, upper: expected bounds within +-1000 (radians or metres, "
                                  "kMaxBound), joint " + impl_->joint_names[j] + " has [" +
                                  std::to_string(lower[j]) + ", " + std::to_string(upper[j]) + "]");
    if (!(lower[j] < upper[j]))
      throw std::invalid_argument("lower, upper: expected lower < upper for every joint, joint " +
                                  impl_->joint_names[j] + " has " + std::to_string(lower[j]) +
                                  " >= " + std::to_string(upper[j]));
  }
  lower_ = lower;
  upper_ = upper;
}

bool Robot::in_bounds(const Config& q) const {
  return (q.array() >= lower_.array()).all() && (q.array() <= upper_.array()).all();
}

void Robot::check_config(const Config& q, const char* argument) const {
  if (q.size() != dof())
    throw std::invalid_argument(std::string(argument) + ": expected " + std::to_string(dof()) +
                                " joint values, got " + std::to_string(q.size()));
  if (!q.allFinite())
    throw std::invalid_argument(std::string(argument) + ": expected finite joint values (NaN or inf given)");
}

void Robot::joint_positions(const double* q, double* out) const {
  forward_kinematics(*impl_, q, nullptr, out);
}

RowMatrix Robot::joint_positions(const Config& q) const {
  check_config(q, "q");
  RowMatrix out(dof(), 3);
  joint_positions(q.data(), out.data());
  return out;
}

RowMatrix Robot::joint_positions_batch(const RowMatrix& qs) const {
  if (qs.cols() != dof())
    throw std::invalid_argument("q: expected shape (N, " + std::to_string(dof()) + "), got (" +
                                std::to_string(qs.rows()) + ", " + std::to_string(qs.cols()) + ")");
  if (!qs.allFinite()) throw std::invalid_argument("q: expected finite joint values (NaN or inf given)");
  RowMatrix out(qs.rows(), 3 * dof());
  for (Eigen::Index i = 0; i < qs.rows(); ++i) joint_positions(qs.row(i).data(), out.row(i).data());
  return out;
}

Eigen::Vector3d Robot::ee_position(const Config& q) const {
  check_config(q, "q");
  return ee_pose(q).translation();
}

Eigen::Isometry3d Robot::ee_pose(const Config& q) const {
  check_config(q, "q");
  std::vector<Eigen::Isometry3d> frames(impl_->links.size());
  compute_link_frames(*impl_, q.data(), frames.data());
  return frames.back() * impl_->tip_offset;
}

const Config& Robot::max_velocity() const { return impl_->max_velocity; }

const std::string& Robot::self_collision_source() const { return impl_->skip_source; }

void Robot::link_frames(const double* q, Eigen::Isometry3d* frames) const {
  compute_link_frames(*impl_, q, frames);
}

}  // namespace simpnet
