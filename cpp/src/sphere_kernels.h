#pragma once
// Private: the spheres backend's data, structure-of-arrays, and its kernels (batched forward
// kinematics of sphere centres, float32 sphere-vs-obstacle and sphere-vs-sphere tests). Plain
// arrays only, no Eigen: sphere_kernels.cpp alone may be built with -march=native
// (SIMPNET_NATIVE_ARCH), and Eigen's alignment must agree across the library's other files.
#include <cstdint>
#include <memory>
#include <vector>

namespace simpnet::detail::spheres {

/// Most states posed at once (the motion check's batch).
inline constexpr int kBatch = 8;
/// Obstacle arrays are padded to a multiple of this with entries far away.
inline constexpr int kLanes = 8;
/// A link of more spheres than this has its spheres grouped, kGroupSize to a group (Model).
inline constexpr int kGroupedSpheres = 4;
inline constexpr int kGroupSize = 3;

/// One chain segment: frame(link s+1) = frame(link s) * M(q), M's rotation
/// c * p0 + s * p1 + (1 - c) * p2 (revolute: Rodrigues with p0 = O, p1 = O [a]x, p2 = O a a^T for
/// the origin rotation O and unit axis a; fixed and prismatic: p0 = O), its translation t (plus
/// q * axis for a prismatic joint, axis = O a). Matrices row-major. T: the kinematics' precision
/// (double; float for the "cover" backend, whose frames only place its float spheres).
template <typename T>
struct SegmentOf {
  enum Motion { kFixed, kRevolute, kPrismatic };
  int motion = kFixed;
  int joint = -1;
  /// Revolute about +z (1) or -z (-1) of the joint frame exactly, else 0: then M's rotation is
  /// O Rz(+-q), two columns of O mixed, and pose() takes that shorter way.
  int z_axis = 0;
  /// With z_axis: whether O is a signed permutation (each entry 0 or +-1 to within 1e-12, as the
  /// quarter turns of most URDF origins are); then column c of F O is perm_sign[c] times column
  /// perm[c] of F, and pose() takes that shorter way still.
  bool permuted = false;
  int perm[3] = {0, 1, 2};
  T perm_sign[3] = {1, 1, 1};
  T p0[9] = {}, p1[9] = {}, p2[9] = {}, t[3] = {}, axis[3] = {};
  template <typename U>
  SegmentOf<U> as() const {
    SegmentOf<U> out;
    out.motion = motion, out.joint = joint, out.z_axis = z_axis, out.permuted = permuted;
    for (int e = 0; e < 3; ++e) out.perm[e] = perm[e], out.perm_sign[e] = static_cast<U>(perm_sign[e]);
    for (int e = 0; e < 9; ++e)
      out.p0[e] = static_cast<U>(p0[e]), out.p1[e] = static_cast<U>(p1[e]), out.p2[e] = static_cast<U>(p2[e]);
    for (int e = 0; e < 3; ++e) out.t[e] = static_cast<U>(t[e]), out.axis[e] = static_cast<U>(axis[e]);
    return out;
  }
};
using Segment = SegmentOf<double>;

/// Cells per turn of the finest table grid; every FreeTable's cells divide it (powers of two).
inline constexpr int kTurnCells = 4096;

/// A checked link pair whose relative pose depends on at most two joints once the joints that
/// leave its primitives where they are (a cylinder turning about its own axis) are set aside:
/// a grid over those joints, periodic in 2 pi, whose set bits are the cells in which the pair's
/// primitives are certainly apart (pair_tables.cpp proves it per cell from an exact distance
/// and a Lipschitz bound). A certified state needs no sphere test of the pair.
struct FreeTable {
  int pair = -1;           ///< index into Model::pair_a / pair_b
  int dims = 0;            ///< 0 (the pose never changes), 1 or 2
  int joint[2] = {-1, -1};  ///< state columns of the grid's axes
  int cells[2] = {1, 1};
  std::vector<std::uint64_t> bits;  ///< cell (i, j) at bit i + cells[0] * j
  /// One-joint tables: per cell, how many cells after it (ahead) and before it (behind), turning
  /// round the grid, are certified too without a gap (cells - 1 when all are). Two-joint tables:
  /// per cell, the largest r (at most 255) for which the block of (2 r + 1)^2 cells centred on it,
  /// turning round both axes, is certified (0 for a cell that is not). index_runs() fills them
  /// (free_tables() does, once per robot): certify() reads a whole arc or block from one lookup.
  std::vector<std::uint16_t> ahead, behind;
  std::vector<std::uint8_t> margin;
  /// Whether the pair is certified apart in `state` (dof values).
  bool free_at(const double* state) const;
  bool bit(int cell) const { return bits[static_cast<unsigned>(cell) >> 6] >> (cell & 63) & 1u; }
  void index_runs();
};

/// The robot: kinematics, spheres grouped by link (link l owns [first[l], first[l + 1])), radii
/// already grown by the rounding margin, and the link pairs checked for self-collision.
struct Model {
  int dof = 0;
  int links = 0;
  std::vector<Segment> segments;  ///< links - 1 of them
  std::vector<SegmentOf<float>> segments_f;  ///< the same in float; built only without keep_frames
  std::vector<int> first;         ///< links + 1
  std::vector<double> local;      ///< 3 per sphere, link frame
  std::vector<float> local_f;     ///< the same in float, as pose() places them
  std::vector<float> radius;      ///< per sphere
  std::vector<double> bound_local;  ///< 3 per link
  std::vector<float> bound_radius;  ///< per link; < 0: the link has no spheres
  /// Groups of a link's consecutive spheres (a link of more than kGroupedSpheres spheres has
  /// groups of kGroupSize; any other has none): link l's groups are [group_first[l],
  /// group_first[l + 1]), group g's spheres [group_begin[g], group_end[g]), its bound
  /// (link frame, float) group_local[3 g..] and group_radius[g], grown by twice the rounding
  /// margin so that it holds its spheres as placed in float. The batch screen tests a group's
  /// spheres only where its bound touches an obstacle, and the certificates skip the groups
  /// whose bound stays clear (the cover's one-state test takes a link's spheres in lanes
  /// instead: lane_first).
  std::vector<int> group_first, group_begin, group_end;
  std::vector<float> group_local, group_radius;
  /// The same spheres by link in lanes (structure of arrays, link frame, float): link l's at
  /// [lane_first[l], lane_first[l + 1]), padded to a multiple of kLanes with repeats of its last
  /// sphere (a repeat changes no verdict). The cover's one-state test places and tests a link's
  /// spheres kLanes at a time against each obstacle its bound touches.
  std::vector<int> lane_first;
  std::vector<float> lane_x, lane_y, lane_z, lane_r;
  std::vector<int> pair_a, pair_b;  ///< link pairs tested for self-collision
  /// For some of those pairs; one copy per robot, shared (pair_tables.h's cache).
  std::shared_ptr<const std::vector<FreeTable>> free_tables = std::make_shared<const std::vector<FreeTable>>();
  const std::vector<FreeTable>& tables() const { return *free_tables; }
  /// Inner spheres, grouped by link as the cover (inner_first): contained in the link's
  /// primitives, radii shrunk by the rounding margin, so a contact of one of them is certain
  /// and needs no exact confirmation.
  std::vector<int> inner_first;
  std::vector<double> inner_local;
  std::vector<float> inner_radius;
  /// Per link: 0 for the links no joint moves (the base and what is fixed to it). Their contact
  /// with the scene is the same in every state, so it is decided once, exactly, at build time
  /// (static_scene_hit): their cover is not tested against obstacles, only for self-collision.
  std::vector<char> moves;
  bool static_scene_hit = false;
  /// Motion bounds for certify(): speed[l * dof + j] bounds how fast (m/rad, m/m for a prismatic
  /// joint) joint j can move any sphere centre of link l, in every state: the chain's lengths from
  /// the joint's axis to the farthest centre. pair_speed[p * dof + j]: the same for link pair p's
  /// second link relative to its first (only the joints between them).
  std::vector<double> speed, pair_speed;
  /// Whether pose() stores the link frames (Posed::frames): only the exact confirmations read
  /// them (link_frame, inner spheres), so a backend without them leaves this false, and then
  /// pose() runs the kinematics in float (segments_f; the rounding margin covers it).
  bool keep_frames = true;
  /// Per checked link pair: its index in tables(), or -1.
  std::vector<int> pair_table;
  int spheres() const { return first.empty() ? 0 : first.back(); }
};

/// Obstacles by type, one float array per field, each padded to a multiple of kLanes; sizes
/// already grown by their rounding margin. A mesh obstacle is screened as its bounding box
/// (oriented, in the mesh frame) among the boxes, marked not solid: a sphere inside that box
/// may miss every triangle, so each of its contacts goes to the exact confirmation.
struct Obstacles {
  // axis-aligned boxes (a box whose axes are the world's, in some order): centre, half extents
  // along the world axes. Tested without the rotation, so most scenes' boxes cost a third.
  std::vector<float> ux, uy, uz, uhx, uhy, uhz;
  // boxes: centre, world->box rotation rows, half extents
  std::vector<float> bx, by, bz, r00, r01, r02, r10, r11, r12, r20, r21, r22, hx, hy, hz;
  /// Per box entry: 1 a box (an inner sphere touching it makes a contact certain), 0 a mesh's
  /// bound (never certain). Padding: 1.
  std::vector<char> box_solid;
  // cylinders: centre, unit axis, half length, radius
  std::vector<float> cx, cy, cz, ax, ay, az, chl, cr;
  // spheres: centre, radius
  std::vector<float> sx, sy, sz, sr;
  /// The scene index of each entry, per type (padding: -1).
  std::vector<int> aabb_index, box_index, cylinder_index, sphere_index;
  int aabbs() const { return static_cast<int>(ux.size()); }
  int boxes() const { return static_cast<int>(bx.size()); }
  int cylinders() const { return static_cast<int>(cx.size()); }
  int spheres() const { return static_cast<int>(sx.size()); }
};

/// Sphere and link-bound centres of a posed batch, world frame, lane-major: x[s * kBatch + i]
/// for sphere s of state i (lx[l * kBatch + i] for link l's bound), so that one sphere of every
/// state of a batch sits in one vector.
struct Posed {
  std::vector<float> x, y, z;     ///< kBatch x spheres
  std::vector<float> lx, ly, lz;  ///< kBatch x links (the link bounds)
  std::vector<float> gx, gy, gz;  ///< kBatch x groups (the group bounds; batches of more than one state)
  /// Link frames of the batch, double: frames[(12 * l + e) * kBatch + i] is element e (the
  /// rotation row-major, then the translation) of link l's frame in state i (when
  /// Model::keep_frames).
  std::vector<double> frames;
  std::vector<int> hits;          ///< per obstacle of one type: touched by the link bound
  /// Per checked link pair: bit i when its FreeTable certifies the pair apart in state i (0 for
  /// a pair without a table; a table's pair only once table_free() looked it up for the batch).
  std::vector<unsigned> pair_free;
  std::vector<int> cells;  ///< scratch of pose(): each joint's cell of kTurnCells, per state
  /// Scratch of the one-state kinematics: the joint values, padded with zeros to a multiple of
  /// kBatch, and their sines and cosines.
  std::vector<double> joint_q, joint_sin, joint_cos;
  /// Per free table (Model::tables() order), per state: its cell index (-1: not placeable), as
  /// table_free() looked it up for pair_free; certify() reads it again.
  std::vector<int> table_cells;
  /// Per free table: 1 while the posed batch's lookup waits (pose() sets it, table_free() clears it).
  std::vector<char> table_pending;
  int posed_count = 0;  ///< how many states pose() posed
  std::vector<float> slack;  ///< scratch of certify(): kBatch x links, each link bound's rounding slack
  /// pose_scene_free() places a link's spheres only when a test reads them: bit l set while
  /// link l's are not placed yet (its float frame waits in `frame_f`); 0 after pose().
  std::uint64_t unplaced = 0;
  std::vector<float> frame_f;  ///< 12 per link: one state's link frames, float
  void resize(const Model& m, const Obstacles& o);
};

/// Exact confirmation of the contacts the spheres report (both nullptr: every sphere contact
/// counts). `scene`: whether link `link` of posed state `state` really touches scene obstacle
/// `obstacle`; `self`: whether links a and b really touch. A contact they deny is skipped and
/// the search goes on, so a state is invalid only if some contact is confirmed.
struct Confirm {
  bool (*scene)(void* context, int state, int link, int obstacle) = nullptr;
  bool (*self)(void* context, int state, int a, int b) = nullptr;
  void* context = nullptr;
};

#include "sphere_kernels_api.inc"

/// The kernels as the build compiled them: sphere_kernels.cpp once for the build's target
/// (baseline x86-64 in a wheel, -march=native in a source build with SIMPNET_NATIVE_ARCH), and in
/// a portable GCC build on x86-64 again for x86-64-v3 (AVX2, FMA, BMI2). The functions above pick
/// one per call (sphere_dispatch.cpp): v3 where the CPU has it, unless SIMPNET_SPHERE_KERNELS=
/// baseline is set in the environment when the first check runs.
namespace baseline {
#include "sphere_kernels_api.inc"
}  // namespace baseline
namespace v3 {
#include "sphere_kernels_api.inc"
}  // namespace v3

/// The copy the checks run: "baseline", "x86-64-v3", or "native" (SIMPNET_NATIVE_ARCH builds).
const char* kernels_in_use();

}  // namespace simpnet::detail::spheres
