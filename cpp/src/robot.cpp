#include "simpnet/robot.h"

#include <console_bridge/console.h>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <sstream>

#include "robot_impl.h"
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

std::vector<Shape> link_shapes(const urdf::LinkConstSharedPtr& link, const std::string& source) {
  std::vector<Shape> shapes;
  if (!link) return shapes;
  for (const auto& collision : link->collision_array) {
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
      default:
        throw std::invalid_argument(source + ": link '" + link->name +
                                    "' has mesh collision geometry; expected box, cylinder or "
                                    "sphere primitives");
    }
    const bool positive = shape.type == Shape::Type::Box
                              ? (shape.size.array() > 0).all() && shape.size.allFinite()
                              : shape.radius > 0 && std::isfinite(shape.radius) &&
                                    (shape.type != Shape::Type::Cylinder ||
                                     (shape.length > 0 && std::isfinite(shape.length)));
    if (!positive)
      throw std::invalid_argument(source + ": link '" + link->name +
                                  "' has a collision primitive with a non-positive size");
    if (!within_extent(shape.center) || !within_extent(shape.size) ||
        shape.radius > kMaxExtent || shape.length > kMaxExtent)
      throw std::invalid_argument(source + ": link '" + link->name +
                                  "' has a collision primitive larger or farther than 1e6 m");
    shapes.push_back(shape);
  }
  return shapes;
}

/// The deepest leaf below `root`; throws if two leaves tie.
std::string deepest_leaf(const urdf::ModelInterface& model, const std::string& root,
                         const std::string& source) {
  std::string best;
  int best_depth = -1;
  bool tie = false;
  std::function<void(const urdf::LinkConstSharedPtr&, int)> visit =
      [&](const urdf::LinkConstSharedPtr& link, int depth) {
        if (link->child_links.empty()) {
          if (depth > best_depth) {
            best = link->name, best_depth = depth, tie = false;
          } else if (depth == best_depth) {
            tie = true;
          }
        }
        for (const auto& child : link->child_links) visit(child, depth + 1);
      };
  visit(model.getLink(root), 0);
  if (tie)
    throw std::invalid_argument(source + ": the URDF has several leaf links at the same depth; "
                                "pass tip_link to choose the chain's end");
  return best;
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

}  // namespace

Robot::Robot(std::shared_ptr<const Impl> impl)
    : impl_(std::move(impl)), lower_(impl_->default_lower), upper_(impl_->default_upper) {}

Robot Robot::from_urdf(const std::string& path, const std::string& base_link,
                       const std::string& tip_link, const SelfCollisionOptions& self_collision) {
  Robot robot = from_urdf_string(read_file(path), base_link, tip_link, self_collision, path);
  auto impl = std::make_shared<Impl>(*robot.impl_);
  impl->urdf_path = path;
  return Robot(std::move(impl));
}

Robot Robot::from_urdf_string(const std::string& xml, const std::string& base_link,
                              const std::string& tip_link,
                              const SelfCollisionOptions& self_collision,
                              const std::string& source) {
  if (self_collision.samples < 0)
    throw std::invalid_argument("self_collision.samples: expected >= 0");
  // A built robot depends only on these inputs: cache it, since computing the self-collision
  // pairs samples thousands of configurations.
  static std::mutex cache_mutex;
  static std::map<std::string, std::shared_ptr<const Impl>> cache;
  const std::string key = xml + '\0' + base_link + '\0' + tip_link + '\0' +
                          std::to_string(self_collision.samples) + '\0' +
                          std::to_string(self_collision.seed);
  {
    std::lock_guard<std::mutex> lock(cache_mutex);
    auto it = cache.find(key);
    if (it != cache.end()) return Robot(it->second);
  }

  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  urdf::ModelInterfaceSharedPtr model;
  // urdfdom links hold shared_ptrs to their child links and parent joint: a URDF with a loop
  // (a link that is its own child) is a reference cycle, leaked when the model is dropped
  // (found by fuzz/fuzz_urdf under LeakSanitizer). Break the links apart on the way out.
  struct BreakCycles {
    const urdf::ModelInterfaceSharedPtr& model;
    ~BreakCycles() {
      if (!model) return;
      for (auto& entry : model->links_) {
        if (!entry.second) continue;
        entry.second->child_links.clear();
        entry.second->child_joints.clear();
        entry.second->parent_joint.reset();
      }
    }
  } break_cycles{model};
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    throw std::invalid_argument(source + ": malformed URDF: " + e.what());
  }
  if (!model || !model->getRoot())
    throw std::invalid_argument(source + ": malformed URDF (urdfdom could not parse it)");

  auto impl = std::make_shared<Impl>();
  impl->name = model->getName();
  impl->base_link = base_link.empty() ? model->getRoot()->name : base_link;
  if (!model->getLink(impl->base_link))
    throw std::invalid_argument("base_link: no link named '" + impl->base_link + "' in " + source);
  impl->tip_link = tip_link.empty() ? deepest_leaf(*model, impl->base_link, source) : tip_link;
  if (!model->getLink(impl->tip_link))
    throw std::invalid_argument("tip_link: no link named '" + impl->tip_link + "' in " + source);

  bool below = false;
  for (auto link = model->getLink(impl->tip_link); link; link = link->getParent())
    if (link->name == impl->base_link) { below = true; break; }
  if (!below)
    throw std::invalid_argument("tip_link: '" + impl->tip_link + "' is not below base_link '" +
                                impl->base_link + "' in " + source);

  KDL::Tree tree;
  if (!kdl_parser::treeFromUrdfModel(*model, tree))
    throw std::invalid_argument(source + ": kdl_parser could not build a kinematic tree");
  if (!tree.getChain(impl->base_link, impl->tip_link, impl->chain) ||
      impl->chain.getNrOfSegments() == 0)
    throw std::invalid_argument("tip_link: '" + impl->tip_link + "' is not below base_link '" +
                                impl->base_link + "' in " + source);

  impl->links.push_back({impl->base_link, link_shapes(model->getLink(impl->base_link), source)});
  std::vector<double> lo, hi;
  for (unsigned s = 0; s < impl->chain.getNrOfSegments(); ++s) {
    const KDL::Segment& seg = impl->chain.getSegment(s);
    const KDL::Joint& joint = seg.getJoint();
    impl->links.push_back({seg.getName(), link_shapes(model->getLink(seg.getName()), source)});
    Impl::Segment plain;
    // kdl_parser builds each segment with its tip at the URDF joint origin and the joint axis
    // expressed in the parent frame; pose(0) is therefore the origin (zero offset, unit scale).
    plain.origin = to_isometry(seg.pose(0.0));
    // urdfdom accepts <axis xyz="0 0 0">; kdl_parser then builds NaN frames (and NaN poses
    // collide with nothing).
    if (joint.getType() != KDL::Joint::None &&
        (!(joint.JointAxis().Norm() > 1e-12) || !std::isfinite(joint.JointAxis().Norm())))
      throw std::invalid_argument(source + ": joint '" + joint.getName() +
                                  "' has a zero or non-finite axis; expected a direction");
    if (!within_extent(plain.origin.translation()))
      throw std::invalid_argument(source + ": joint '" + joint.getName() +
                                  "' has an origin farther than 1e6 m (or not finite)");
    if (joint.getType() == KDL::Joint::None) {
      impl->segments.push_back(plain);
      continue;
    }
    const KDL::Vector axis = joint.JointAxis();
    plain.axis = plain.origin.linear().transpose() * Eigen::Vector3d(axis.x(), axis.y(), axis.z());
    plain.axis.normalize();
    const bool prismatic = joint.getType() == KDL::Joint::TransAxis ||
                           joint.getType() == KDL::Joint::TransX ||
                           joint.getType() == KDL::Joint::TransY ||
                           joint.getType() == KDL::Joint::TransZ;
    plain.motion = prismatic ? Impl::Segment::Motion::Prismatic : Impl::Segment::Motion::Revolute;
    plain.joint = static_cast<int>(impl->joint_names.size());
    impl->segments.push_back(plain);
    impl->joint_names.push_back(joint.getName());
    auto urdf_joint = model->getJoint(joint.getName());
    double l = -kPi, u = kPi;
    if (urdf_joint && urdf_joint->type != urdf::Joint::CONTINUOUS && urdf_joint->limits) {
      l = urdf_joint->limits->lower;
      u = urdf_joint->limits->upper;
    }
    if (!(l < u))
      throw std::invalid_argument(source + ": joint '" + joint.getName() +
                                  "' has limits lower >= upper");
    // A span beyond double range (e.g. +-1e308) breaks uniform sampling and step counts.
    if (!std::isfinite(u - l) || (prismatic && std::max(std::abs(l), std::abs(u)) > kMaxExtent))
      throw std::invalid_argument(source + ": joint '" + joint.getName() +
                                  "' has limits too far apart (upper - lower not finite, or "
                                  "prismatic travel beyond 1e6 m)");
    lo.push_back(l);
    hi.push_back(u);
  }
  const int dof = static_cast<int>(lo.size());
  if (dof == 0) throw std::invalid_argument(source + ": the chain has no movable joint");
  impl->hard_lower = Eigen::Map<Eigen::VectorXd>(lo.data(), dof);
  impl->hard_upper = Eigen::Map<Eigen::VectorXd>(hi.data(), dof);
  impl->default_lower = impl->hard_lower;
  impl->default_upper = impl->hard_upper;
  for (int j = 0; j < dof; ++j) {
    const auto* urdf_joint = model->getJoint(impl->joint_names[j]).get();
    if (urdf_joint->type != urdf::Joint::PRISMATIC) {
      impl->default_lower[j] = std::max(impl->hard_lower[j], -kPi);
      impl->default_upper[j] = std::min(impl->hard_upper[j], kPi);
    }
  }

  for (int l = 0; l < static_cast<int>(impl->links.size()); ++l)
    for (const auto& shape : impl->links[l].shapes)
      impl->primitives.push_back({l, shape.pose(), detail::make_geometry(shape)});
  impl->skip_links = compute_skip_pairs(*impl, self_collision);
  for (int a = 0; a < static_cast<int>(impl->primitives.size()); ++a)
    for (int b = a + 1; b < static_cast<int>(impl->primitives.size()); ++b) {
      const std::pair<int, int> links(impl->primitives[a].link, impl->primitives[b].link);
      if (links.first != links.second &&
          !std::binary_search(impl->skip_links.begin(), impl->skip_links.end(), links))
        impl->self_pairs.emplace_back(a, b);
    }

  std::lock_guard<std::mutex> lock(cache_mutex);
  if (cache.size() >= 64) cache.clear();  // bounded: a process loading many URDFs must not grow
  cache.emplace(key, impl);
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
const std::vector<std::pair<int, int>>& Robot::self_collision_skip() const {
  return impl_->skip_links;
}

void Robot::set_bounds(const Config& lower, const Config& upper) {
  check_config(lower, "lower");
  check_config(upper, "upper");
  for (int j = 0; j < dof(); ++j)
    if (!(lower[j] < upper[j]))
      throw std::invalid_argument("lower, upper: expected lower < upper for every joint, joint " +
                                  impl_->joint_names[j] + " has " + std::to_string(lower[j]) +
                                  " >= " + std::to_string(upper[j]));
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
  std::vector<Eigen::Isometry3d> frames(impl_->links.size());
  compute_link_frames(*impl_, q.data(), frames.data());
  return frames.back().translation();
}

void Robot::link_frames(const double* q, Eigen::Isometry3d* frames) const {
  compute_link_frames(*impl_, q, frames);
}

}  // namespace simpnet
