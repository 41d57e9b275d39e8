#pragma once
// Collision checking of a Robot against a Scene (and itself), with one of two backends.
#include <cstdint>
#include <memory>
#include <string>

#include "simpnet/robot.h"
#include "simpnet/scene.h"

namespace simpnet {

/// Counters of the work a checker has done since construction or reset_counters().
struct CheckCounters {
  std::uint64_t state_checks = 0;   ///< configurations tested (including those inside motions)
  std::uint64_t motion_checks = 0;  ///< check_motion calls
  /// Of state_checks, the motion states decided valid by a clearance certificate of a state
  /// near them ("spheres" backend) rather than by a test of their own.
  std::uint64_t certified_states = 0;
};

/// A state is valid when it is inside the robot's planning bounds, no link primitive touches
/// an obstacle, and no pair of links outside Robot::self_collision_skip() touches.
///
/// Backends: "fcl" tests the URDF primitives with FCL (AABB-tree
/// broadphase, separation filters, GJK). "spheres" (the default) tests the robot's collision
/// spheres (sphere_model.h, a conservative cover) against the obstacles in float32 SIMD kernels,
/// screening the states of a motion 8 at a time; every state and link pair the cover clears is
/// free, and a contact the cover reports counts only when the primitives really touch (inner
/// spheres make it certain, or the separation filters and FCL decide it). So it answers as
/// "fcl" does, several times faster (README, "Collision backends"). "cover" is "spheres" with
/// no confirmation: every contact of the cover counts (conservative, about 2x faster again).
///
/// Thread safety: every method may be called from several threads at once. Each call borrows
/// a per-thread scratch context from a pool, so after warm-up a state check allocates nothing.
/// Motions are checked by discrete joint-space interpolation: a segment a -> b is split into
/// segment_steps(|b - a|, resolution) equal steps and every state, both ends included, is
/// decided, ends first and then coarse-to-fine so collisions are usually found early: bisection
/// order one state at a time (fcl); in batches of 8 (spheres), the first taking the ends and the
/// states that split the segment into equal parts, each later one the middles of the largest
/// runs of states not yet decided. The spheres backend also certifies: a state tested valid
/// whose spheres keep a clearance c from the obstacles (and each checked link pair from each
/// other, or a free table's cells around it) decides the states of the motion within c of it,
/// by a bound on how fast the motion moves any sphere, without a test of their own
/// (counters().certified_states); they are as valid as tested ones, since the cover is
/// conservative.
class CollisionChecker {
 public:
  /// `backend` is "spheres", "cover" or "fcl"; anything else throws std::invalid_argument naming
  /// it. "cover" is the spheres backend without its exact confirmations: every contact of the
  /// sphere cover counts (VAMP's model), so it never calls a state valid that "fcl" finds
  /// colliding, and it rejects some that "fcl" calls valid.
  CollisionChecker(const Robot& robot, const Scene& scene, const std::string& backend = "spheres");
  ~CollisionChecker();
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  const Robot& robot() const;
  const Scene& scene() const;
  const std::string& backend() const;

  bool is_valid(const Config& q) const;
  /// Raw form for hot loops: q holds dof doubles, assumed finite.
  bool is_valid(const double* q) const;
  /// True when no obstacle is touched (bounds and self-collision ignored).
  bool is_collision_free_with_scene(const Config& q) const;
  /// True when no non-skipped link pair touches (bounds and obstacles ignored).
  bool is_self_collision_free(const Config& q) const;
  std::vector<bool> is_valid_batch(const RowMatrix& qs) const;

  bool check_motion(const Config& a, const Config& b, double resolution = 0.05) const;
  /// check_motion with no exact confirmation: on "spheres", every contact of the sphere cover
  /// counts, as on "cover", so it is true only where check_motion is true and may be false where
  /// check_motion is true (a state whose spheres touch an obstacle its primitives do not).
  /// Cheaper near obstacles, where the exact test confirms contacts on the primitives (FCL). On
  /// "cover" and "fcl" it is check_motion.
  bool check_motion_conservative(const Config& a, const Config& b, double resolution = 0.05) const;
  /// Every waypoint and every segment at `resolution`.
  bool check_path(const Path& path, double resolution = 0.05) const;
  /// Index of the first segment of `path` that is not valid (waypoints included), or -1.
  int first_invalid_segment(const Path& path, double resolution = 0.05) const;

  CheckCounters counters() const;
  void reset_counters();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// The copy of the "spheres"/"cover" backends' SIMD kernels this process runs: "native" (a build
/// with SIMPNET_NATIVE_ARCH, -march=native), "x86-64-v3" (a portable build, such as a wheel, on a
/// CPU with AVX2, FMA and BMI2) or "baseline" (a portable build elsewhere, or with the environment
/// variable SIMPNET_SPHERE_KERNELS=baseline when the first check ran). Every copy gives the same
/// verdicts.
const char* sphere_kernels();

}  // namespace simpnet
