#pragma once
// Private: what a collision backend provides to CollisionChecker. The checker owns bounds,
// counters, the scratch pool and the order in which motion states are tested; a backend poses
// states and answers whether a posed state touches the scene or itself.
#include <memory>
#include <string>

#include "simpnet/robot.h"
#include "simpnet/scene.h"

namespace simpnet::detail {

/// Scratch space of one check in flight; each backend derives its own. Used by one thread at a
/// time (the checker's pool hands it out).
struct BackendScratch {
  virtual ~BackendScratch() = default;
};

class CollisionBackend {
 public:
  virtual ~CollisionBackend() = default;
  /// Most states pose() takes at once. 1: motions are tested in bisection order, one state at a
  /// time; more: in rake order, that many states per batch.
  virtual int batch_width() const = 0;
  virtual std::unique_ptr<BackendScratch> make_scratch() const = 0;
  /// Poses `count` (1..batch_width()) states, row-major, dof doubles each, finite. Allocates
  /// nothing.
  virtual void pose(BackendScratch& scratch, const double* states, int count) const = 0;
  /// Whether posed state `i` touches no obstacle / no non-skipped link pair.
  virtual bool scene_free(BackendScratch& scratch, int i) const = 0;
  virtual bool self_free(BackendScratch& scratch, int i) const = 0;
  /// pose() of the one state `q` (finite), then scene_free() of it; a backend may stop posing at
  /// the first contact, so after false only another pose() makes the scratch usable.
  virtual bool pose_scene_free(BackendScratch& scratch, const double* q) const {
    pose(scratch, q, 1);
    return scene_free(scratch, 0);
  }
  /// A screen of the posed batch (bit i: state i of `count`): `invalid`, the states already
  /// proven in collision; `suspects`, those scene_free and self_free must decide; every other
  /// state is valid. A backend with a cheap conservative screen of the whole batch overrides
  /// this; the default sends every state to the full tests.
  struct Screen {
    unsigned suspects = 0;
    unsigned invalid = 0;
  };
  virtual Screen screen(BackendScratch& /*scratch*/, int count) const {
    return {count >= 32 ? ~0u : (1u << count) - 1, 0u};
  }
  /// Whether the backend confirms the contacts of a conservative cover on the exact geometry
  /// (the spheres backend) and may be asked not to for a while (set_confirmations).
  virtual bool confirms() const { return false; }
  /// With `on` false, the scratch's later tests count every contact of the cover as a collision
  /// (no confirmation: conservative, never valid where the exact test is not) until it is set
  /// back on. Backends whose tests are exact or whose cover is the verdict ignore it.
  virtual void set_confirmations(BackendScratch& /*scratch*/, bool /*on*/) const {}
  /// Whether certify() gives clearance certificates (the default gives none).
  virtual bool certifies() const { return false; }
  /// For the posed batch (pose()'s last `count` states, each valid) on the motion
  /// q(t) = a + t * delta: on entry tau[i] is the radius in t wanted around state i, on return
  /// one (no larger) within which every state of the motion is valid as well.
  virtual void certify(BackendScratch& /*scratch*/, int count, const double* /*delta*/, double* tau) const {
    for (int i = 0; i < count; ++i) tau[i] = 0;
  }
};

/// The exact backend: FCL against the URDF primitives, with a dynamic AABB tree broadphase.
std::unique_ptr<CollisionBackend> make_fcl_backend(const Robot& robot, const Scene& scene);
/// The fast backends: the robot's collision spheres (sphere_model.h) in float32 SIMD kernels.
/// `exact`: their contacts confirmed on the URDF primitives ("spheres", FCL's verdicts); else
/// the cover alone decides ("cover": conservative, never valid where FCL collides).
std::unique_ptr<CollisionBackend> make_sphere_backend(const Robot& robot, const Scene& scene, bool exact);

}  // namespace simpnet::detail
