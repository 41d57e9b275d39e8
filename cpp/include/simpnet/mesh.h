#pragma once
// A triangle mesh read from a file (STL binary or ASCII, OBJ, COLLADA DAE): a robot link's
// collision geometry when its URDF names a <mesh>.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "simpnet/types.h"

namespace simpnet {

/// Most triangles (and most vertices) one mesh file may hold: a collision mesh has hundreds to
/// tens of thousands; far beyond that is a visual mesh or a malformed file.
inline constexpr int kMaxMeshTriangles = 2000000;

/// Triangles in the mesh's own frame, the file's scale already applied. Immutable once loaded and
/// shared (Shape holds it by shared_ptr): copies of a Shape share one mesh.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;   ///< metres, every coordinate finite
  std::vector<std::array<int, 3>> triangles;  ///< indices into vertices, at least one triangle
  std::string file;                        ///< the file it was read from (resolved path)
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  ///< the URDF's <mesh scale>, applied
};

/// Reads the triangles of every mesh in `path` (the file's node transforms and, for COLLADA, its
/// <unit> applied; its up-axis ignored, as ROS tools do: a URDF's meshes are z-up), each vertex
/// multiplied component-wise by `scale`. The format is told by the content (assimp's readers).
/// Throws std::invalid_argument, the message starting with `context` and naming the file: a
/// missing or unreadable file, one assimp cannot parse, no triangles, more than
/// kMaxMeshTriangles, a non-finite vertex or one beyond kMaxExtent, a scale that is not finite
/// and non-zero.
std::shared_ptr<const TriangleMesh> load_mesh(const std::string& path, const Eigen::Vector3d& scale,
                                              const std::string& context);

/// The mesh's axis-aligned bounds in its frame: lo, hi.
std::pair<Eigen::Vector3d, Eigen::Vector3d> mesh_bounds(const TriangleMesh& mesh);

}  // namespace simpnet
