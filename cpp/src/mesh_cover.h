#pragma once
// Private: the spheres covering a triangle mesh, for the spheres collision backend.
#include <vector>

#include "simpnet/mesh.h"
#include "simpnet/sphere_model.h"

namespace simpnet::detail {

/// A cover of the mesh's triangles, in the mesh frame.
struct MeshCover {
  std::vector<Sphere> spheres;
  double cell = 0;       ///< side of the voxel cells used (metres)
  double overshoot = 0;  ///< how far a sphere may reach beyond the triangles: cell * sqrt(3)
};

/// One sphere per cubic cell of a grid that a triangle touches (exact triangle-box overlap,
/// cells grown by a rounding margin), each the cell's circumscribed sphere: every point of every
/// triangle lies in some sphere, and no sphere reaches farther than cell * sqrt(3) from the
/// triangles. The cell is overshoot / sqrt(3), coarsened (x1.25 at a time) until at most
/// `max_spheres` cells are touched: the cover stays conservative, its reach beyond the mesh
/// grows (MeshCover::overshoot tells how far). The triangles, not the volume they close, are
/// covered: contacts are FCL's on the triangle soup (fcl_shapes.h), which sees nothing wholly
/// inside a closed mesh either.
MeshCover mesh_cover(const TriangleMesh& mesh, double overshoot, int max_spheres);

}  // namespace simpnet::detail
