#pragma once
// A serial-chain robot loaded from a URDF: kinematics (KDL), planning bounds and the collision
// primitives of every link.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "simpnet/shape.h"

namespace simpnet {

/// A link of the chain (the base link first) and its collision primitives, posed in the link
/// frame.
struct Link {
  std::string name;
  std::vector<Shape> shapes;
};

/// Options for computing the self-collision pairs to skip.
struct SelfCollisionOptions {
  int samples = 10000;        ///< random configurations sampled
  unsigned int seed = 42;     ///< sampling seed (the result is deterministic)
};

/// Copies are cheap (the kinematics and geometry are shared and immutable); every const method
/// is safe to call from several threads at once.
class Robot {
 public:
  /// Loads the chain from `base_link` to `tip_link` of a URDF file. Empty names pick the root
  /// link and the deepest leaf. Throws FileNotFoundError or std::invalid_argument.
  static Robot from_urdf(const std::string& path, const std::string& base_link = "",
                         const std::string& tip_link = "",
                         const SelfCollisionOptions& self_collision = {});
  /// Same, from URDF text; `source` names it in errors.
  static Robot from_urdf_string(const std::string& xml, const std::string& base_link = "",
                                const std::string& tip_link = "",
                                const SelfCollisionOptions& self_collision = {},
                                const std::string& source = "<string>");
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
  /// Replace the planning bounds (each lower < upper, finite).
  void set_bounds(const Config& lower, const Config& upper);
  bool in_bounds(const Config& q) const;

  /// The links whose frames the chain moves, base link first: links()[0] is the base.
  const std::vector<Link>& links() const;
  /// Link index pairs (i < j) that the self-collision check skips: adjacent links, pairs that
  /// always touch and pairs that never touched in the sampled configurations.
  const std::vector<std::pair<int, int>>& self_collision_skip() const;

  /// World position of every movable joint's origin, base order: (dof, 3).
  RowMatrix joint_positions(const Config& q) const;
  /// Allocation-free form: `out` must hold dof x 3 doubles, row-major.
  void joint_positions(const double* q, double* out) const;
  RowMatrix joint_positions_batch(const RowMatrix& q) const;  ///< (N, dof*3)
  /// World position of the tip link's origin.
  Eigen::Vector3d ee_position(const Config& q) const;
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
