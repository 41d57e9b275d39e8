#pragma once
// Robot collision spheres: a conservative sphere cover of every link's collision primitives,
// the robot model of the "spheres" collision backend.
#include <memory>
#include <vector>

#include "simpnet/robot.h"
#include "simpnet/shape.h"

namespace simpnet {

struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// The spheres of one link, in the link frame, and one sphere that contains them all (radius 0
/// and no spheres for a link without collision primitives).
struct LinkSpheres {
  std::vector<Sphere> spheres;
  Sphere bound;
};

/// Default overshoot of a cover (metres): how far, across a primitive's long sides, the spheres
/// may reach beyond it.
inline constexpr double kDefaultSphereOvershoot = 0.01;

/// Spheres whose union contains `shape` (posed in its link frame by shape.origin). A sphere is
/// itself. A cylinder gets spheres on its axis, a box spheres on the mid-plane of its thinnest
/// side, spaced so that each sphere reaches at most `overshoot` beyond the side faces (the caps
/// and edges overshoot more: a single row cannot follow a corner). Throws std::invalid_argument
/// naming `overshoot` unless it is finite and > 0.
std::vector<Sphere> sphere_cover(const Shape& shape, double overshoot = kDefaultSphereOvershoot);

/// The smallest-effort bounding sphere of `spheres` (centre of their bounding box, radius to the
/// farthest sphere's surface): contains every sphere.
Sphere bounding_sphere(const std::vector<Sphere>& spheres);

/// The cover of every link of `robot`, links() order. Built once per distinct link geometry and
/// overshoot (the in-process cache is keyed by the exact bytes of every link's shapes, so two
/// loads of the same URDF share it) and safe to call from several threads.
std::shared_ptr<const std::vector<LinkSpheres>> collision_spheres(
    const Robot& robot, double overshoot = kDefaultSphereOvershoot);

}  // namespace simpnet
