#pragma once
// Private: the spheres covering a triangle mesh, for the spheres collision backend.
#include <vector>

#include "simpnet/mesh.h"
#include "simpnet/sphere_model.h"

namespace simpnet::detail {

/// A cover of the mesh's triangles, in the mesh frame.
struct MeshCover {
  std::vector<Sphere> spheres;
  /// How far the spheres reach beyond the two large faces of the box the columns cut (the
  /// overshoot asked, more once coarsened); beyond its edges, and beyond a mesh that does not
  /// fill its box, they reach farther.
  double overshoot = 0;
};

/// The mesh's bounding box (the tighter of its own frame's and its principal axes') is cut into
/// columns across its thinnest extent, sized as sphere_cover's box cells (each column's sphere
/// reaches at most `overshoot` beyond the box's large faces); a column that some triangle meets
/// (exact triangle-box test, columns grown by a rounding margin) gets its circumscribed sphere,
/// the others none. Every point of every triangle lies in some sphere. Columns coarsen (x1.25 a
/// side at a time) until at most `max_spheres` are kept. Columns, not cubes: as few spheres as a
/// primitive's cover gets, which the spheres kernels' all-pairs self-collision test needs (a
/// 1 cm voxel cover of the UR5e's links as meshes took 12 ms a state). The triangles, not the
/// volume they close, decide what is kept: contacts are FCL's on the triangle soup
/// (fcl_shapes.h), which sees nothing wholly inside a closed mesh either.
MeshCover mesh_cover(const TriangleMesh& mesh, double overshoot, int max_spheres);

}  // namespace simpnet::detail
