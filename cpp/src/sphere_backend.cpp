// The spheres collision backend: builds the kernels' structure-of-arrays data from a Robot (its
// collision spheres, sphere_model.h) and a Scene, with the rounding margins that keep float32
// conservative, and serves CollisionChecker through the CollisionBackend interface.
#include <algorithm>
#include <cmath>

#include "collision_backend.h"
#include "fcl_shapes.h"
#include "robot_impl.h"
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

spheres::Model build_model(const Robot& robot, const Scene& scene) {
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
  for (const auto& link : *cover) {
    for (const auto& s : link.spheres) {
      for (int e = 0; e < 3; ++e) m.local.push_back(s.center[e]);
      m.radius.push_back(static_cast<float>(s.radius + margin));
    }
    m.first.push_back(static_cast<int>(m.radius.size()));
    for (int e = 0; e < 3; ++e) m.bound_local.push_back(link.bound.center[e]);
    m.bound_radius.push_back(link.spheres.empty() ? -1.f
                                                  : static_cast<float>(link.bound.radius + margin));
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
  return m;
}

/// Appends the padding entries that bring every array of one obstacle type to a multiple of
/// spheres::kLanes: field f gets fill[f] (a far-away centre, a valid frame, zero size).
void pad(const std::vector<std::vector<float>*>& fields, const std::vector<float>& fill) {
  while (fields[0]->size() % spheres::kLanes != 0)
    for (std::size_t f = 0; f < fields.size(); ++f) fields[f]->push_back(fill[f]);
}

spheres::Obstacles build_obstacles(const Scene& scene) {
  spheres::Obstacles o;
  for (const auto& ob : scene.obstacles()) {
    const Eigen::Matrix3d rotation = ob.orientation.toRotationMatrix();
    const double extent = std::max({ob.size.maxCoeff(), ob.radius, ob.length});
    const double margin = kRelativeMargin * (1 + ob.center.cwiseAbs().maxCoeff() + extent);
    const auto f = [](double v) { return static_cast<float>(v); };
    switch (ob.type) {
      case Shape::Type::Box: {
        o.bx.push_back(f(ob.center.x())), o.by.push_back(f(ob.center.y())), o.bz.push_back(f(ob.center.z()));
        const Eigen::Matrix3d to_box = rotation.transpose();
        std::vector<float>* rows[9] = {&o.r00, &o.r01, &o.r02, &o.r10, &o.r11, &o.r12, &o.r20, &o.r21, &o.r22};
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) rows[3 * r + c]->push_back(f(to_box(r, c)));
        o.hx.push_back(f(ob.size.x() / 2 + margin));
        o.hy.push_back(f(ob.size.y() / 2 + margin));
        o.hz.push_back(f(ob.size.z() / 2 + margin));
        break;
      }
      case Shape::Type::Cylinder: {
        const Eigen::Vector3d axis = rotation.col(2);
        o.cx.push_back(f(ob.center.x())), o.cy.push_back(f(ob.center.y())), o.cz.push_back(f(ob.center.z()));
        o.ax.push_back(f(axis.x())), o.ay.push_back(f(axis.y())), o.az.push_back(f(axis.z()));
        o.chl.push_back(f(ob.length / 2 + margin));
        o.cr.push_back(f(ob.radius + margin));
        break;
      }
      case Shape::Type::Sphere:
        o.sx.push_back(f(ob.center.x())), o.sy.push_back(f(ob.center.y())), o.sz.push_back(f(ob.center.z()));
        o.sr.push_back(f(ob.radius + margin));
        break;
    }
  }
  pad({&o.bx, &o.by, &o.bz, &o.r00, &o.r01, &o.r02, &o.r10, &o.r11, &o.r12, &o.r20, &o.r21, &o.r22,
       &o.hx, &o.hy, &o.hz},
      {kFar, kFar, kFar, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0});
  pad({&o.cx, &o.cy, &o.cz, &o.ax, &o.ay, &o.az, &o.chl, &o.cr}, {kFar, kFar, kFar, 0, 0, 1, 0, 0});
  pad({&o.sx, &o.sy, &o.sz, &o.sr}, {kFar, kFar, kFar, 0});
  return o;
}

struct SphereScratch : BackendScratch {
  spheres::Posed posed;
};

class SphereBackend final : public CollisionBackend {
 public:
  SphereBackend(const Robot& robot, const Scene& scene)
      : model_(build_model(robot, scene)), obstacles_(build_obstacles(scene)) {}

  int batch_width() const override { return spheres::kBatch; }

  std::unique_ptr<BackendScratch> make_scratch() const override {
    auto scratch = std::make_unique<SphereScratch>();
    scratch->posed.resize(model_, obstacles_);
    return scratch;
  }

  void pose(BackendScratch& scratch, const double* states, int count) const override {
    spheres::pose(model_, states, count, static_cast<SphereScratch&>(scratch).posed);
  }

  bool scene_free(BackendScratch& scratch, int i) const override {
    return spheres::scene_free(model_, obstacles_, static_cast<SphereScratch&>(scratch).posed, i);
  }

  bool self_free(BackendScratch& scratch, int i) const override {
    return spheres::self_free(model_, static_cast<SphereScratch&>(scratch).posed, i);
  }

 private:
  spheres::Model model_;
  spheres::Obstacles obstacles_;
};

}  // namespace

std::unique_ptr<CollisionBackend> make_sphere_backend(const Robot& robot, const Scene& scene) {
  return std::make_unique<SphereBackend>(robot, scene);
}

}  // namespace simpnet::detail
