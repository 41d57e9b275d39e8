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
  /// How far the spheres of the link's meshes reach beyond the large faces of each mesh's
  /// bounding box (0: no mesh): the overshoot asked, more where a mesh's cover was coarsened to
  /// stay within kMaxSpheresPerShape.
  double mesh_overshoot = 0;
};

/// Default overshoot of a cover (metres): how far, across a primitive's long sides, the spheres
/// may reach beyond it.
inline constexpr double kDefaultSphereOvershoot = 0.01;

/// Most spheres the cover of one shape gets; a larger shape gets coarser (still containing) ones.
inline constexpr int kMaxSpheresPerShape = 1024;

/// Spheres whose union contains `shape` (posed in its link frame by shape.origin). A sphere is
/// itself. A mesh's bounding box is covered as a box is, less the spheres whose cell no triangle
/// meets (the cover follows an L-shaped part, not its box; coarser cells when more than
/// kMaxSpheresPerShape would be kept). A cylinder gets spheres on its axis, a box spheres on the mid-plane of its thinnest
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
