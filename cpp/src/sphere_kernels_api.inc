// The spheres kernels' functions, declared once here and included by sphere_kernels.h three times:
// in namespace spheres (what the backend calls: sphere_dispatch.cpp), and, in a portable build, in
// spheres::baseline and spheres::v3 (the two copies sphere_kernels.cpp is compiled to). No include
// guard: it is meant to be included more than once, inside a namespace.
/// Poses `count` (1..kBatch) states, row-major, dof each. Allocation-free.
void pose(const Model& m, const double* states, int count, Posed& out);
/// The world frame of link l in posed state i, as pose() computed it: 12 doubles, the rotation
/// row-major then the translation.
void link_frame(const Posed& p, int i, int l, double* frame);
/// Whether posed state i touches no obstacle: each link's bound first, then its spheres.
bool scene_free(const Model& m, const Obstacles& o, Posed& p, int i, const Confirm& confirm);
/// pose() of one state and scene_free() of it, each link tested as soon as it is placed: a
/// contact ends the kinematics there (`out` then holds that state up to that link only; pose
/// again before any other test reads it). The same verdict, and the same confirmations in the
/// same order, as pose() then scene_free().
bool pose_scene_free(const Model& m, const Obstacles& o, const double* state, Posed& out, const Confirm& confirm);
/// Whether posed state i has no touching sphere pair on the checked link pairs.
bool self_free(const Model& m, Posed& p, int i, const Confirm& confirm);
/// The states of the posed batch (bit i: state i of `count`) in which some sphere touches an
/// obstacle or a sphere of a checked link pair: one pass over the whole batch, each link's bound
/// swept over the batch first (one ball against every obstacle, vectorised over the obstacles),
/// then, for the obstacles it touches, every test vectorised across the batch's states. A state
/// whose bit is clear is valid (the cover is conservative); one whose bit is set is decided by
/// scene_free and self_free. A link pair whose spheres touch in some state is put to `confirm.self`
/// (when set) at once: a contact it denies does not make the state a suspect (link pairs whose
/// covers overlap in most states, such as a wrist's first and last links, would otherwise send most
/// states to the per-state tests), and one it confirms sets the state's bit in `*invalid`, which
/// needs no more tests. Without `confirm` (both nullptr) the screen's contacts are the verdicts:
/// every state it finds one in is set in `*invalid`, and none is a suspect.
unsigned suspects(const Model& m, const Obstacles& o, Posed& p, int count, const Confirm& confirm,
                  unsigned* invalid);

/// Clearance certificates for a motion q(t) = a + t * delta whose posed batch (`count` states,
/// each valid) lies on it: on entry tau[i] is the radius in t wanted around state i, on return
/// one (no larger) such that every state of the motion with |t - t_i| <= tau[i] is valid too.
/// Each link's clearance from the obstacles and each checked pair's from each other, over the
/// speed bounds (Model::speed: no sphere centre moves farther than tau * sum_j speed_j |delta_j|);
/// a pair a free table certifies gets the arc or block of cells the table certifies around the
/// state, where that reaches farther. The cover is conservative and a certified state lies within
/// the clearance of a tested one, so it is as valid as a tested one. Vectorised over the batch;
/// allocation-free.
void certify(const Model& m, const Obstacles& o, Posed& p, int count, const double* delta, double* tau);

/// Free table n's lanes for the posed batch (bit i: the table certifies its pair apart in state
/// i), looked up on the first call after pose() (pair_free, table_cells), read back after.
unsigned table_free(const Model& m, Posed& p, int n);
