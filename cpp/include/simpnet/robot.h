#pragma once
// A serial-chain robot loaded from a URDF tree: the chain of moving joints from a base link to a
// tip link, every link on a fixed joint riding on its nearest moving ancestor; kinematics,
// planning bounds and the collision primitives of every link.
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "simpnet/shape.h"

namespace simpnet {

/// Largest planning bound accepted (radians or metres): beyond any real joint (UR's +-2 pi, a
/// 10 m gantry), and small enough that a span over a motion-check resolution stays a countable
/// number of steps and OMPL's bounds arithmetic stays finite (+-1e300 was accepted, and
/// planning then failed).
inline constexpr double kMaxBound = 1e3;

/// A moving link of the chain (or the base) and every collision primitive checked with it, posed
/// in its frame: its own and those of the links riding on it through fixed joints.
struct Link {
  std::string name;
  std::vector<Shape> shapes;
  std::vector<std::string> shape_links;  ///< the URDF link each of `shapes` belongs to
};

/// One checked collision shape: the link it moves with (links() index), the URDF link it
/// belongs to and the shape posed in links()[link]'s frame.
struct CollisionShape {
  int link;
  std::string source_link;
  Shape shape;
};

/// Options for computing the self-collision pairs to skip.
struct SelfCollisionOptions {
  int samples = 10000;        ///< random configurations sampled
  unsigned int seed = 42;     ///< sampling seed (the result is deterministic)
};

/// package:// resolution for mesh filenames: package name -> its folder
/// (package://NAME/REST reads <folder>/REST; REST may not lead outside the folder).
using PackageDirs = std::map<std::string, std::string>;

/// Copies are cheap (the kinematics and geometry are shared and immutable); every const method
/// is safe to call from several threads at once.
class Robot {
 public:
  /// Loads the robot below `base_link` of a URDF file: the chain of moving (revolute, continuous,
  /// prismatic) joints from `base_link` to `tip_link`, the links on fixed joints riding on their
  /// nearest moving ancestor. An empty base picks the root link; an empty tip the end of the
  /// chain the moving joints form (below the last one, down any unbranched fixed joints).
  ///
  /// Self-collision: with an `srdf` (a MoveIt SRDF file path, or SRDF text when its first
  /// non-blank character is '<'), exactly the pairs it disables are skipped (disable_collisions,
  /// disable_default_collisions, less enable_collisions), as MoveIt does: links merged onto a
  /// moving link count as it, links above base_link are not part of the robot and are ignored,
  /// a link the URDF does not have is an error naming it. Without one, the pairs are computed
  /// by sampling (see self_collision_skip()) and cached on disk, keyed by a hash of the URDF
  /// text, base, tip and `self_collision` (folder: $SIMPNET_CACHE_DIR, else
  /// $XDG_CACHE_HOME/simpnet, else ~/.cache/simpnet; a file that does not check out is
  /// recomputed and rewritten).
  ///
  /// Meshes (<mesh filename scale>, STL, OBJ or DAE, read by load_mesh in mesh.h): a relative
  /// filename is read relative to the URDF file's folder, an absolute one (or file:///...) as
  /// is, package://NAME/REST from package_dirs[NAME]. Only the links of the robot (base_link's
  /// subtree) have their meshes read.
  ///
  /// Throws FileNotFoundError, or std::invalid_argument naming the offence: a graph that is not
  /// a tree (loops, two parents, dangling joints, duplicate names), a floating or planar joint,
  /// a moving joint off the chain, an ambiguous default tip, bad sizes or limits, a malformed
  /// SRDF or one naming an unknown link, a bad package_dirs entry; for a mesh (naming the link
  /// and the file) an unknown package, a missing, unreadable or malformed file, one without
  /// triangles or with non-finite vertices.
  static Robot from_urdf(const std::string& path, const std::string& base_link = "",
                         const std::string& tip_link = "",
                         const SelfCollisionOptions& self_collision = {},
                         const std::string& srdf = "", const PackageDirs& package_dirs = {});
  /// Same, from URDF text; `source` names it in errors. Text reads no mesh file unless told
  /// where: relative and absolute mesh paths need `base_dir` (relative ones are read from it),
  /// package:// paths need package_dirs; without them a <mesh> is an error naming it.
  static Robot from_urdf_string(const std::string& xml, const std::string& base_link = "",
                                const std::string& tip_link = "",
                                const SelfCollisionOptions& self_collision = {},
                                const std::string& source = "<string>",
                                const std::string& srdf = "", const PackageDirs& package_dirs = {},
                                const std::string& base_dir = "");
  /// The shipped UR5e (robots/ur5e.urdf, see data_dir()).
  static Robot ur5e();

  const std::string& name() const;
  int dof() const;
  const std::vector<std::string>& joint_names() const;
  const std::string& base_link() const;
  const std::string& tip_link() const;
  const std::string& urdf_path() const;  ///< empty when loaded from a string
  const Config& lower() const;           ///< planning bounds
  const Config& upper() const;
  /// The URDF's joint velocity limits (rad/s or m/s), NaN for a joint it gives none.
  const Config& max_velocity() const;
  /// Replace the planning bounds (each lower < upper, finite, within +-kMaxBound).
  void set_bounds(const Config& lower, const Config& upper);
  bool in_bounds(const Config& q) const;

  /// The base and one link per moving joint, base first: links()[s + 1] is moved by joint s.
  /// Links on fixed joints are not listed: their shapes are in their moving ancestor's.
  const std::vector<Link>& links() const;
  /// Every checked collision shape, links() order (the same shapes as links()[i].shapes).
  std::vector<CollisionShape> collision_shapes() const;
  /// Link index pairs (i < j) that the self-collision check skips: those the SRDF disables, or
  /// (computed) adjacent links, pairs that always touch and pairs that never touched in the
  /// sampled configurations; with either, pairs where one side has no shapes. Shapes of one
  /// link (fixed-joint riders included) are never checked against each other.
  const std::vector<std::pair<int, int>>& self_collision_skip() const;

  /// World position of every movable joint's origin, base order: (dof, 3).
  RowMatrix joint_positions(const Config& q) const;
  /// Allocation-free form: `out` must hold dof x 3 doubles, row-major.
  void joint_positions(const double* q, double* out) const;
  RowMatrix joint_positions_batch(const RowMatrix& q) const;  ///< (N, dof*3)
  /// World position of the tip link's origin (tip_link(), not links().back()).
  Eigen::Vector3d ee_position(const Config& q) const;
  /// World frame of the tip link.
  Eigen::Isometry3d ee_pose(const Config& q) const;
  /// Where the skip pairs came from: "srdf", "computed" or "cache" (read from the disk cache).
  const std::string& self_collision_source() const;
  /// World frame of every link in links() order; `frames` must hold links().size() entries.
  void link_frames(const double* q, Eigen::Isometry3d* frames) const;

  /// Throws std::invalid_argument naming `argument` unless q has dof finite entries.
  void check_config(const Config& q, const char* argument) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  explicit Robot(std::shared_ptr<const Impl> impl);
  std::shared_ptr<const Impl> impl_;
  Config lower_, upper_;
};

}  // namespace simpnet
