// The spheres backend's kernels. Written as plain loops over lanes (batched forward kinematics:
// the states of a batch; obstacle tests: the obstacles of one type) that GCC vectorises at -O3
// (AVX2 with -march=native on a CPU that has it, or in the x86-64-v3 copy, sphere_kernels_v3.cpp;
// SSE2 otherwise). Every test errs towards
// "touching": radii and sizes carry a rounding margin (sphere_backend.cpp), so float32
// rounding never makes a colliding state valid.
#include "sphere_kernels.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#if defined(__AVX__)
#include <immintrin.h>
#endif

// The copy this compilation makes (sphere_kernels.h): baseline, or v3 from sphere_kernels_v3.cpp.
#ifndef SIMPNET_SPHERE_KERNELS_ISA
#define SIMPNET_SPHERE_KERNELS_ISA baseline
#define SIMPNET_SPHERE_KERNELS_MEMBERS 1
#endif

namespace simpnet::detail::spheres::SIMPNET_SPHERE_KERNELS_ISA {
namespace {

constexpr double kTwoOverPi = 0.63661977236758134308;
constexpr double kPiOver2Hi = 1.57079632673412561417;  // pi/2 split for the reduction
constexpr double kPiOver2Lo = 6.07710050650619224932e-11;
/// Beyond this |q| the reduction below loses accuracy: the libm functions take over.
constexpr double kFastAngleLimit = 1e4;

/// sin and cos of x, |x| <= kFastAngleLimit, to about 1e-13 (`Float`: to about 2e-9, for
/// kinematics that run in float, whose rounding is 60 times that): range reduction to
/// [-pi/4, pi/4] and Taylor polynomials, branch-free and in doubles only (the quadrant too), so
/// that a loop over lanes vectorises.
template <bool Float = false>
inline void sincos_fast(double x, double& s, double& c) {
  const double k = std::floor(x * kTwoOverPi + 0.5);
  const double r = (x - k * kPiOver2Hi) - k * kPiOver2Lo;
  const double r2 = r * r;
  double sp, cp;
  if constexpr (Float) {  // the first terms left out: (pi/4)^11 / 11! < 2e-9, (pi/4)^12 / 12! < 2e-10
    sp = r + r * r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880))));
    cp = 1 + r2 * (-0.5 + r2 * (1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800)))));
  } else {
    sp = r + r * r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 +
             r2 * (-1.0 / 39916800 + r2 * (1.0 / 6227020800.0))))));
    cp = 1 + r2 * (-0.5 + r2 * (1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320 +
             r2 * (-1.0 / 3628800 + r2 * (1.0 / 479001600.0))))));
  }
  // The quadrant's bits as 0.0 or 1.0, and the selections as arithmetic: GCC vectorises
  // floor and fused multiply-adds, not a branch on the quadrant.
  const double quadrant = k - 4 * std::floor(k * 0.25);  // 0, 1, 2 or 3, exactly
  const double odd = quadrant - 2 * std::floor(quadrant * 0.5);
  const double next = quadrant + 1 - 4 * std::floor((quadrant + 1) * 0.25);
  const double ss = sp + odd * (cp - sp);
  const double cc = cp + odd * (sp - cp);
  s = ss * (1 - 2 * std::floor(quadrant * 0.5));
  c = cc * (1 - 2 * std::floor(next * 0.5));
}

/// Frames of W lanes: rotation row-major f[0..8][lane], translation f[9..11][lane].
template <int W, typename T = double>
struct Frames {
  T f[12][W];
};

/// Points [first, last) of `c` (3 per point, link frame) in the world frame of each lane of the
/// frames F (W lanes): point s of lane k at x[s * kBatch + k]. Restrict parameters (GCC honours
/// them on parameters, not on local pointers), so the loop has no run-time overlap checks.
template <int W>
inline void place_points(const float* __restrict F, const float* __restrict c, int first, int last,
                         float* __restrict px, float* __restrict py, float* __restrict pz) {
  for (int s = first; s < last; ++s) {
    const float c0 = c[3 * s], c1 = c[3 * s + 1], c2 = c[3 * s + 2];
    for (int k = 0; k < W; ++k) {
      const int at = s * kBatch + k;
      px[at] = F[0 * W + k] * c0 + F[1 * W + k] * c1 + F[2 * W + k] * c2 + F[9 * W + k];
      py[at] = F[3 * W + k] * c0 + F[4 * W + k] * c1 + F[5 * W + k] * c2 + F[10 * W + k];
      pz[at] = F[6 * W + k] * c0 + F[7 * W + k] * c1 + F[8 * W + k] * c2 + F[11 * W + k];
    }
  }
}

/// Points [first, last) of `local` (3 per point, link frame) in the world frame of each lane:
/// point s of lane k at x[s * kBatch + k]. All W lanes are written (lanes past the batch's
/// count hold a copy of its last state).
template <int W>
void place(const float (&f)[12][W], const std::vector<float>& local, int first, int last,
           std::vector<float>& x, std::vector<float>& y, std::vector<float>& z) {
  place_points<W>(&f[0][0], local.data(), first, last, x.data(), y.data(), z.data());
}

/// Places link `link`'s frame (`out.frames` when Model::keep_frames) and its bound and, unless
/// `lazy` (one state, links <= 64), its spheres: a lazy link's float frame waits in
/// out.frame_f, its bit set in out.unplaced, until place_link().
template <int W, typename T>
void emit(const Model& m, int link, const Frames<W, T>& F, Posed& out, bool lazy = false) {
  float f[12][W];  // the sphere centres are float: placed by a float frame (in the margin)
  for (int e = 0; e < 12; ++e)
    for (int k = 0; k < W; ++k) f[e][k] = static_cast<float>(F.f[e][k]);
  if constexpr (std::is_same_v<T, double>)
    if (m.keep_frames)
      for (int e = 0; e < 12; ++e)
        for (int k = 0; k < W; ++k) out.frames[(12 * link + e) * kBatch + k] = F.f[e][k];
  const T b[3] = {static_cast<T>(m.bound_local[3 * link]), static_cast<T>(m.bound_local[3 * link + 1]),
                  static_cast<T>(m.bound_local[3 * link + 2])};
  if constexpr (std::is_same_v<T, float> && W > 1) {  // the same sums, without overlap checks
    const int at = link * kBatch;
    place_points<W>(&f[0][0], b, 0, 1, out.lx.data() + at, out.ly.data() + at, out.lz.data() + at);
  } else {
    for (int k = 0; k < W; ++k) {
      const int at = link * kBatch + k;
      out.lx[at] = static_cast<float>(F.f[0][k] * b[0] + F.f[1][k] * b[1] + F.f[2][k] * b[2] + F.f[9][k]);
      out.ly[at] = static_cast<float>(F.f[3][k] * b[0] + F.f[4][k] * b[1] + F.f[5][k] * b[2] + F.f[10][k]);
      out.lz[at] = static_cast<float>(F.f[6][k] * b[0] + F.f[7][k] * b[1] + F.f[8][k] * b[2] + F.f[11][k]);
    }
  }
  if constexpr (W == 1) {
    if (lazy) {
      for (int e = 0; e < 12; ++e) out.frame_f[12 * link + e] = f[e][0];
      out.unplaced |= std::uint64_t{1} << link;
      return;
    }
  }
  place(f, m.local_f, m.first[link], m.first[link + 1], out.x, out.y, out.z);
  if constexpr (W > 1)
    place_points<W>(&f[0][0], m.group_local.data(), m.group_first[link], m.group_first[link + 1], out.gx.data(),
                    out.gy.data(), out.gz.data());
}

/// Link l's spheres of the one state pose_scene_free() posed, placed if they were not yet.
inline void place_link(const Model& m, Posed& p, int l) {
  if (!(p.unplaced >> l & 1u)) return;
  place_points<1>(&p.frame_f[12 * l], m.local_f.data(), m.first[l], m.first[l + 1], p.x.data(), p.y.data(), p.z.data());
  p.unplaced &= ~(std::uint64_t{1} << l);
}

/// Inner sphere t (of link l) of posed state i, world frame: placed on demand, since only the
/// confirmation of a reported contact reads inner spheres.
struct Point {
  float x, y, z;
};
inline Point inner_centre(const Model& m, const Posed& p, int i, int l, int t) {
  const double* c = &m.inner_local[3 * t];
  const auto f = [&p, i, l](int e) { return p.frames[(12 * l + e) * kBatch + i]; };
  return {static_cast<float>(f(0) * c[0] + f(1) * c[1] + f(2) * c[2] + f(9)),
          static_cast<float>(f(3) * c[0] + f(4) * c[1] + f(5) * c[2] + f(10)),
          static_cast<float>(f(6) * c[0] + f(7) * c[1] + f(8) * c[2] + f(11))};
}

/// Forward kinematics of `count` states in W lanes; each link's frame, spheres and bound go to
/// `out`, in chain order. After each link is placed, `stop(link)`: true ends the pass there
/// (false returned; the later links keep what they held), so a test of each link as it is
/// placed can end the kinematics at the first contact.
template <int W, typename T, typename Stop>
bool pose_lanes(const Model& m, const double* states, int count, Posed& out, Stop stop, bool lazy = false) {
  using Seg = SegmentOf<T>;
  const std::vector<Seg>* segments;
  if constexpr (std::is_same_v<T, double>)
    segments = &m.segments;
  else
    segments = &m.segments_f;
  Frames<W, T> frames[2];  // the current link frame and the next one, in turn (no copy)
  Frames<W, T>* Fp = &frames[0];
  Frames<W, T>* Gp = &frames[1];
  for (int e = 0; e < 12; ++e)
    for (int k = 0; k < W; ++k) Fp->f[e][k] = (e == 0 || e == 4 || e == 8) ? T(1) : T(0);
  out.unplaced = 0;
  if constexpr (W == 1) {
    // One state: every joint's sine and cosine first, in one pass vectorised over the joints, so
    // that no link's frame waits for its joint's polynomials (a long chain of dependent
    // operations). The same values as one joint at a time.
    double* q = out.joint_q.data();
    double* sine = out.joint_sin.data();
    double* cosine = out.joint_cos.data();
    const int padded = static_cast<int>(out.joint_q.size());  // a multiple of kBatch
    for (int j = 0; j < m.dof; ++j) q[j] = states[j];
    for (int j = 0; j < padded; ++j) sincos_fast<std::is_same_v<T, float>>(q[j], sine[j], cosine[j]);
    for (int j = 0; j < m.dof; ++j)
      if (!(std::abs(q[j]) <= kFastAngleLimit)) sine[j] = std::sin(q[j]), cosine[j] = std::cos(q[j]);
  }
  emit(m, 0, *Fp, out, lazy);
  if (stop(0)) return false;
  double q[W] = {}, sd[W] = {}, cd[W] = {};
  T s[W] = {}, c[W] = {}, qt[W] = {};
  T M[12][W];
  for (std::size_t seg_index = 0; seg_index < segments->size(); ++seg_index) {
    const Seg& seg = (*segments)[seg_index];
    if (W == 1 && seg.motion == Seg::kRevolute) {
      s[0] = static_cast<T>(out.joint_sin[seg.joint]), c[0] = static_cast<T>(out.joint_cos[seg.joint]);
    } else if (seg.motion != Seg::kFixed) {
      bool fast = true;
      for (int k = 0; k < W; ++k) {
        // Lanes past `count` repeat the last state: computed, never read.
        q[k] = states[(k < count ? k : count - 1) * m.dof + seg.joint];
        fast &= std::abs(q[k]) <= kFastAngleLimit;
      }
      if (seg.motion == Seg::kRevolute) {
        if (fast) {
          for (int k = 0; k < W; ++k) sincos_fast<std::is_same_v<T, float>>(q[k], sd[k], cd[k]);
        } else {
          for (int k = 0; k < W; ++k) sd[k] = std::sin(q[k]), cd[k] = std::cos(q[k]);
        }
        for (int k = 0; k < W; ++k) s[k] = static_cast<T>(sd[k]), c[k] = static_cast<T>(cd[k]);
      } else {
        for (int k = 0; k < W; ++k) qt[k] = static_cast<T>(q[k]);
      }
    }
    const Frames<W, T>& F = *Fp;
    Frames<W, T>& G = *Gp;
    if (seg.z_axis != 0) {
      // G = F * (O Rz(+-q)), translation F * t: F O first (O = p0), then its first two columns
      // turned by the joint angle.
      const T sign = static_cast<T>(seg.z_axis);
      for (int r = 0; r < 3; ++r) {
        T FO[3][W];
        if (W == 1 && seg.permuted) {
          for (int col = 0; col < 3; ++col) {
            const T* from = F.f[3 * r + seg.perm[col]];
            for (int k = 0; k < W; ++k) FO[col][k] = seg.perm_sign[col] * from[k];
          }
        } else {
          for (int col = 0; col < 3; ++col)
            for (int k = 0; k < W; ++k)
              FO[col][k] = F.f[3 * r][k] * seg.p0[col] + F.f[3 * r + 1][k] * seg.p0[3 + col] +
                           F.f[3 * r + 2][k] * seg.p0[6 + col];
        }
        for (int k = 0; k < W; ++k) {
          const T sk = sign * s[k];
          G.f[3 * r][k] = FO[0][k] * c[k] + FO[1][k] * sk;
          G.f[3 * r + 1][k] = FO[1][k] * c[k] - FO[0][k] * sk;
          G.f[3 * r + 2][k] = FO[2][k];
          G.f[9 + r][k] = F.f[3 * r][k] * seg.t[0] + F.f[3 * r + 1][k] * seg.t[1] +
                          F.f[3 * r + 2][k] * seg.t[2] + F.f[9 + r][k];
        }
      }
    } else {
      for (int e = 0; e < 9; ++e)
        for (int k = 0; k < W; ++k)
          M[e][k] = seg.motion == Seg::kRevolute
                        ? c[k] * seg.p0[e] + s[k] * seg.p1[e] + (1 - c[k]) * seg.p2[e]
                        : seg.p0[e];
      for (int e = 0; e < 3; ++e)
        for (int k = 0; k < W; ++k)
          M[9 + e][k] = seg.motion == Seg::kPrismatic ? seg.t[e] + qt[k] * seg.axis[e] : seg.t[e];
      for (int r = 0; r < 3; ++r) {
        for (int col = 0; col < 3; ++col)
          for (int k = 0; k < W; ++k)
            G.f[3 * r + col][k] = F.f[3 * r][k] * M[col][k] + F.f[3 * r + 1][k] * M[3 + col][k] +
                                  F.f[3 * r + 2][k] * M[6 + col][k];
        for (int k = 0; k < W; ++k)
          G.f[9 + r][k] = F.f[3 * r][k] * M[9][k] + F.f[3 * r + 1][k] * M[10][k] +
                          F.f[3 * r + 2][k] * M[11][k] + F.f[9 + r][k];
      }
    }
    std::swap(Fp, Gp);
    emit(m, static_cast<int>(seg_index) + 1, *Fp, out, lazy);
    if (stop(static_cast<int>(seg_index) + 1)) return false;
  }
  return true;
}

constexpr auto kNoStop = [](int) { return false; };

/// pose_lanes in the model's precision: double where the exact confirmations read the frames
/// (Model::keep_frames), float otherwise.
template <int W, typename Stop>
bool pose_lanes_of(const Model& m, const double* states, int count, Posed& out, Stop stop, bool lazy = false) {
  return m.keep_frames ? pose_lanes<W, double>(m, states, count, out, stop, lazy)
                       : pose_lanes<W, float>(m, states, count, out, stop, lazy);
}

inline float clamp0(float v) { return v > 0.f ? v : 0.f; }

/// Squared distance from (x, y, z) to box i (0 inside): the excess over the half extents along
/// each of its axes.
inline float box_excess2(const Obstacles& o, int i, float x, float y, float z) {
  const float dx = x - o.bx[i], dy = y - o.by[i], dz = z - o.bz[i];
  const float ex = clamp0(std::fabs(o.r00[i] * dx + o.r01[i] * dy + o.r02[i] * dz) - o.hx[i]);
  const float ey = clamp0(std::fabs(o.r10[i] * dx + o.r11[i] * dy + o.r12[i] * dz) - o.hy[i]);
  const float ez = clamp0(std::fabs(o.r20[i] * dx + o.r21[i] * dy + o.r22[i] * dz) - o.hz[i]);
  return ex * ex + ey * ey + ez * ez;
}

/// Squared distance from (x, y, z) to axis-aligned box i (0 inside).
inline float aabb_excess2(const Obstacles& o, int i, float x, float y, float z) {
  const float ex = clamp0(std::fabs(x - o.ux[i]) - o.uhx[i]);
  const float ey = clamp0(std::fabs(y - o.uy[i]) - o.uhy[i]);
  const float ez = clamp0(std::fabs(z - o.uz[i]) - o.uhz[i]);
  return ex * ex + ey * ey + ez * ez;
}

/// Squared distance from (x, y, z) to cylinder i (0 inside).
inline float cylinder_excess2(const Obstacles& o, int i, float x, float y, float z) {
  const float dx = x - o.cx[i], dy = y - o.cy[i], dz = z - o.cz[i];
  const float t = o.ax[i] * dx + o.ay[i] * dy + o.az[i] * dz;
  // The perpendicular part explicitly (not |d|^2 - t^2, which cancels badly).
  const float px = dx - t * o.ax[i], py = dy - t * o.ay[i], pz = dz - t * o.az[i];
  const float er = clamp0(std::sqrt(px * px + py * py + pz * pz) - o.cr[i]);
  const float et = clamp0(std::fabs(t) - o.chl[i]);
  return er * er + et * et;
}

inline bool ball_touch(const Obstacles& o, int i, float x, float y, float z, float r) {
  const float dx = x - o.sx[i], dy = y - o.sy[i], dz = z - o.sz[i];
  const float reach = r + o.sr[i];
  return dx * dx + dy * dy + dz * dz <= reach * reach;
}

inline float ball_distance(const Obstacles& o, int i, float x, float y, float z) {
  const float dx = x - o.sx[i], dy = y - o.sy[i], dz = z - o.sz[i];
  return clamp0(std::sqrt(dx * dx + dy * dy + dz * dz) - o.sr[i]);
}

/// The one place that lists the obstacle types: visit(n, index, solid, touch, distance) for each
/// type with entries, in the order axis-aligned boxes, boxes (mesh bounds among them), cylinders,
/// spheres, until a
/// visit returns true (then true). touch(k, x, y, z, r): whether the sphere (x, y, z, r) touches
/// entry k; distance(k, x, y, z): from the point to entry k, 0 inside; index: the scene index per
/// entry; solid: per entry, whether an inner sphere's contact with it is certain (nullptr: every
/// entry).
template <typename Visit>
bool any_type(const Obstacles& o, Visit visit) {
  const auto aabb = [&o](int k, float x, float y, float z, float r) { return aabb_excess2(o, k, x, y, z) <= r * r; };
  const auto aabb_d = [&o](int k, float x, float y, float z) { return std::sqrt(aabb_excess2(o, k, x, y, z)); };
  const auto box = [&o](int k, float x, float y, float z, float r) { return box_excess2(o, k, x, y, z) <= r * r; };
  const auto box_d = [&o](int k, float x, float y, float z) { return std::sqrt(box_excess2(o, k, x, y, z)); };
  const auto cylinder = [&o](int k, float x, float y, float z, float r) { return cylinder_excess2(o, k, x, y, z) <= r * r; };
  const auto cylinder_d = [&o](int k, float x, float y, float z) { return std::sqrt(cylinder_excess2(o, k, x, y, z)); };
  const auto ball = [&o](int k, float x, float y, float z, float r) { return ball_touch(o, k, x, y, z, r); };
  const auto ball_d = [&o](int k, float x, float y, float z) { return ball_distance(o, k, x, y, z); };
  return (o.aabbs() && visit(o.aabbs(), o.aabb_index, nullptr, aabb, aabb_d)) ||
         (o.boxes() && visit(o.boxes(), o.box_index, o.box_solid.data(), box, box_d)) ||
         (o.cylinders() && visit(o.cylinders(), o.cylinder_index, nullptr, cylinder, cylinder_d)) ||
         (o.spheres() && visit(o.spheres(), o.sphere_index, nullptr, ball, ball_d));
}

/// Bit k of the result: hit[k] != 0 (hit holds 0 or -1 per lane).
inline unsigned pack(const int* hit) {
#if defined(__AVX__)
  static_assert(kBatch == 8, "one 256-bit vector of lanes");
  return static_cast<unsigned>(
      _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(hit)))));
#else
  unsigned mask = 0;
  for (int k = 0; k < kBatch; ++k) mask |= static_cast<unsigned>(hit[k] != 0) << k;
  return mask;
#endif
}

/// Link l's spheres against the obstacles of one type: the bound against all of them in one
/// vectorised pass (no early exit: a few vector steps), then, per block of kLanes obstacles the
/// bound touched, every sphere against the whole block in one vectorised step; a sphere contact
/// with obstacle k counts once an inner sphere makes it certain (solid entries only) or
/// `confirm` (if any) confirms it, obstacles in index order.
template <typename Touch>
bool link_touches(const Model& m, Posed& p, int i, int l, int n, std::vector<int>& hits_,
                  float r_bound, const std::vector<int>& index, const char* solid,
                  const Confirm& confirm, Touch touch) {
  const int at = l * kBatch + i;
  const float bx = p.lx[at], by = p.ly[at], bz = p.lz[at];
  int* __restrict hits = hits_.data();
  unsigned any = 0;
  for (int base = 0; base < n; base += kLanes) {  // n is a multiple of kLanes: whole vectors
    for (int k = 0; k < kLanes; ++k) hits[base + k] = -static_cast<int>(touch(base + k, bx, by, bz, r_bound));
    any |= pack(hits + base);
  }
  if (!any) return false;
  if (!confirm.scene && (p.unplaced >> l & 1u)) {
    // One state, the cover, a link whose spheres are not placed yet: kLanes of its spheres at a
    // time (Model::lane_x...), placed by its float frame (the sums place_points writes, sphere
    // for sphere) and tested against each obstacle the bound touches, vectorised over the
    // spheres. The first contact decides. The link stays unplaced: place_link() places it when
    // a test reads it.
    const float* f = &p.frame_f[12 * l];
    for (int b = m.lane_first[l]; b < m.lane_first[l + 1]; b += kLanes) {
      alignas(32) float x[kLanes], y[kLanes], z[kLanes];
      const float *sx = &m.lane_x[b], *sy = &m.lane_y[b], *sz = &m.lane_z[b], *sr = &m.lane_r[b];
      for (int k = 0; k < kLanes; ++k) {
        x[k] = f[0] * sx[k] + f[1] * sy[k] + f[2] * sz[k] + f[9];
        y[k] = f[3] * sx[k] + f[4] * sy[k] + f[5] * sz[k] + f[10];
        z[k] = f[6] * sx[k] + f[7] * sy[k] + f[8] * sz[k] + f[11];
      }
      for (int base = 0; base < n; base += kLanes)
        for (unsigned open = pack(hits + base); open; open &= open - 1) {
          const int k = base + __builtin_ctz(open);
          alignas(32) int touched[kLanes];
          for (int s = 0; s < kLanes; ++s) touched[s] = -static_cast<int>(touch(k, x[s], y[s], z[s], sr[s]));
          if (pack(touched)) return true;
        }
    }
    return false;
  }
  place_link(m, p, l);
  for (int base = 0; base < n; base += kLanes) {
    if (!pack(hits + base)) continue;
    alignas(32) int touched[kLanes] = {};
    for (int s = m.first[l]; s < m.first[l + 1]; ++s) {
      const int a = s * kBatch + i;
      const float x = p.x[a], y = p.y[a], z = p.z[a], r = m.radius[s];
      for (int k = 0; k < kLanes; ++k) touched[k] |= hits[base + k] & -static_cast<int>(touch(base + k, x, y, z, r));
      if (!confirm.scene && pack(touched)) return true;  // every contact counts: the first decides
    }
    const unsigned contacts = pack(touched);
    if (!contacts) continue;
    if (!confirm.scene) return true;
    for (unsigned open = contacts; open; open &= open - 1) {
      const int k = base + __builtin_ctz(open);
      for (int t = m.inner_first[l]; (!solid || solid[k]) && t < m.inner_first[l + 1]; ++t) {
        const Point c = inner_centre(m, p, i, l, t);
        if (touch(k, c.x, c.y, c.z, m.inner_radius[t])) return true;  // certain
      }
      if (confirm.scene(confirm.context, i, l, index[k])) return true;
    }
  }
  return false;
}

inline bool spheres_touch(float ax, float ay, float az, float ar, float bx, float by, float bz,
                          float br) {
  const float dx = ax - bx, dy = ay - by, dz = az - bz, reach = ar + br;
  return dx * dx + dy * dy + dz * dz <= reach * reach;
}

/// Bit k set when lane k's point (x[k], y[k], z[k]) with radius r touches: `touch` runs on all
/// kBatch lanes in one vectorised loop, then the verdicts are packed.
template <typename Touch>
inline unsigned lanes_touching(const float* x, const float* y, const float* z, float r, Touch touch) {
  alignas(32) int hit[kBatch];
  for (int k = 0; k < kBatch; ++k) hit[k] = -static_cast<int>(touch(x[k], y[k], z[k], r));
  return pack(hit);
}

/// Bit k set when lane k's sphere a (centre ax[k], ay[k], az[k], radius ar) touches lane k's
/// sphere b: one vectorised loop over the kBatch lanes, then the verdicts packed.
inline unsigned lanes_spheres_touch(const float* ax, const float* ay, const float* az, float ar,
                                    const float* bx, const float* by, const float* bz, float br) {
  alignas(32) int hit[kBatch];
  for (int k = 0; k < kBatch; ++k)
    hit[k] = -static_cast<int>(spheres_touch(ax[k], ay[k], az[k], ar, bx[k], by[k], bz[k], br));
  return pack(hit);
}

/// The sphere that holds link l's bound in every state of the batch: centred
/// in the box of the lanes' centres, radius the bound's plus the farthest lane centre, grown by a
/// few float roundings so that it never falls short of a lane's ball.
struct Ball {
  float x, y, z, r;
};
inline Ball swept_bound(const Model& m, const Posed& p, int l) {
  // Every lane: those past the batch's count repeat its last state (pose_lanes), so fixed-width
  // loops that vectorise cover exactly the batch's states.
  const float* x = &p.lx[l * kBatch];
  const float* y = &p.ly[l * kBatch];
  const float* z = &p.lz[l * kBatch];
  float lo[3] = {x[0], y[0], z[0]}, hi[3] = {x[0], y[0], z[0]};
  for (int k = 1; k < kBatch; ++k) {
    lo[0] = std::min(lo[0], x[k]), hi[0] = std::max(hi[0], x[k]);
    lo[1] = std::min(lo[1], y[k]), hi[1] = std::max(hi[1], y[k]);
    lo[2] = std::min(lo[2], z[k]), hi[2] = std::max(hi[2], z[k]);
  }
  const Ball c{(lo[0] + hi[0]) * 0.5f, (lo[1] + hi[1]) * 0.5f, (lo[2] + hi[2]) * 0.5f, 0.f};
  float far = 0.f;
  for (int k = 0; k < kBatch; ++k) {
    const float dx = x[k] - c.x, dy = y[k] - c.y, dz = z[k] - c.z;
    far = std::max(far, dx * dx + dy * dy + dz * dz);
  }
  const float extent = std::fabs(c.x) + std::fabs(c.y) + std::fabs(c.z) + m.bound_radius[l];
  return {c.x, c.y, c.z, m.bound_radius[l] + std::sqrt(far) * (1.f + 1e-5f) + 1e-6f * (1.f + extent)};
}

/// The lanes of `open` in which a sphere of link l touches one of the n obstacles of one type
/// (padding entries, index < 0, skipped). First the link's swept bound (`ball`) against all n in
/// one pass vectorised over the obstacles, then, per obstacle it touches, the lanes' bounds and
/// then the link's spheres, vectorised over the lanes.
template <typename Touch>
unsigned link_lanes(const Model& m, const Posed& p, int l, int n, const std::vector<int>& index,
                    unsigned open, const Ball& ball, int* hits, Touch touch) {
  unsigned any = 0;
  for (int base = 0; base < n; base += kLanes) {  // n is a multiple of kLanes: whole vectors
    for (int k = 0; k < kLanes; ++k) hits[base + k] = -static_cast<int>(touch(base + k, ball.x, ball.y, ball.z, ball.r));
    any |= pack(hits + base);
  }
  if (!any) return 0;
  unsigned bad = 0;
  const int at = l * kBatch;
  for (int k = 0; k < n && (open & ~bad); ++k) {
    if (!hits[k] || index[k] < 0) continue;
    const auto t = [&touch, k](float x, float y, float z, float r) { return touch(k, x, y, z, r); };
    const unsigned near = lanes_touching(&p.lx[at], &p.ly[at], &p.lz[at], m.bound_radius[l], t) & open & ~bad;
    if (m.group_first[l] < m.group_first[l + 1]) {  // a group's spheres where its bound touches
      for (int g = m.group_first[l]; g < m.group_first[l + 1] && near & ~bad; ++g) {
        const int kg = g * kBatch;
        const unsigned lanes = lanes_touching(&p.gx[kg], &p.gy[kg], &p.gz[kg], m.group_radius[g], t) & near & ~bad;
        for (int s = m.group_begin[g]; s < m.group_end[g] && lanes & ~bad; ++s)
          bad |= lanes_touching(&p.x[s * kBatch], &p.y[s * kBatch], &p.z[s * kBatch], m.radius[s], t) & lanes;
      }
    } else {
      for (int s = m.first[l]; s < m.first[l + 1] && near & ~bad; ++s)
        bad |= lanes_touching(&p.x[s * kBatch], &p.y[s * kBatch], &p.z[s * kBatch], m.radius[s], t) & near;
    }
  }
  return bad;
}

}  // namespace

namespace {
/// The cell of angle q in a grid of kTurnCells over one turn, or -1 for |q| too large to place
/// (its fraction of a turn no longer exact to well inside a cell's slack, see pair_tables.cpp)
/// or NaN.
inline int fine_cell(double q) {
  const bool placeable = std::abs(q) <= 1e6;  // false for NaN; branch-free, so lanes vectorise
  double t = (placeable ? q : 0.0) * 0.15915494309189533577;  // 1 / (2 pi)
  t -= std::floor(t);
  const int c = std::min(static_cast<int>(t * kTurnCells), kTurnCells - 1);
  return placeable ? c : -1;
}

/// Table t's bit index for the fine cells c0 and c1 of its axes (0 for an axis it lacks), or a
/// negative value when either is -1. A table's grid divides kTurnCells: its cell is the fine one
/// shifted down.
inline int table_index(const FreeTable& t, int c0, int c1) {
  // Both powers of two: the shift is the difference of their logs (no division).
  const int s0 = __builtin_ctz(kTurnCells) - __builtin_ctz(t.cells[0]);
  const int s1 = __builtin_ctz(kTurnCells) - __builtin_ctz(t.cells[1]);
  // Shifts on unsigned values (a negative cell must not be shifted left); either cell negative
  // makes the index -1.
  const unsigned index = (static_cast<unsigned>(c0) >> s0) | ((static_cast<unsigned>(c1) >> s1) << __builtin_ctz(t.cells[0]));
  return (c0 | c1) < 0 ? -1 : static_cast<int>(index);
}

inline bool table_bit(const FreeTable& t, int index) {
  return index >= 0 && (t.bits[static_cast<unsigned>(index) >> 6] >> (index & 63) & 1u);
}
}  // namespace

namespace {
/// The joint cells of the posed batch (Posed::cells) for the free tables, whose lookups wait
/// until a test asks for them (table_free).
void table_cells_of(const Model& m, const double* states, int count, Posed& out) {
  out.posed_count = count;
  if (m.tables().empty()) return;
  // Joint j of state k in a grid of kTurnCells per turn at cells[j * kBatch + k] (-1: not
  // placeable); row dof is all 0, the second axis of a one-joint table.
  int* cells = out.cells.data();
  for (int j = 0; j < m.dof; ++j)
    for (int k = 0; k < count; ++k) cells[j * kBatch + k] = fine_cell(states[k * m.dof + j]);
  std::fill(out.table_pending.begin(), out.table_pending.end(), 1);
}
}  // namespace

unsigned table_free(const Model& m, Posed& p, int n) {
  const FreeTable& t = m.tables()[n];
  if (!p.table_pending[n]) return p.pair_free[t.pair];
  const int* cells = p.cells.data();
  const int* c0 = cells + (t.dims > 0 ? t.joint[0] : m.dof) * kBatch;
  const int* c1 = cells + (t.dims > 1 ? t.joint[1] : m.dof) * kBatch;
  int* index = p.table_cells.data() + n * kBatch;
  unsigned lanes = 0;
  if (p.posed_count == 1) {  // one state (is_valid): no lanes to vectorise over
    index[0] = table_index(t, c0[0], c1[0]);
    lanes = table_bit(t, index[0]);
  } else {
    for (int k = 0; k < kBatch; ++k) index[k] = table_index(t, c0[k], c1[k]);
    for (int k = 0; k < p.posed_count; ++k) lanes |= static_cast<unsigned>(table_bit(t, index[k])) << k;
  }
  p.table_pending[n] = 0;
  return p.pair_free[t.pair] = lanes;
}

namespace {

/// Whether a sphere of link l of posed state i touches a scene obstacle (confirmed).
bool link_in_contact(const Model& m, const Obstacles& o, Posed& p, int i, int l, const Confirm& confirm) {
  if (m.bound_radius[l] < 0 || !m.moves[l]) return false;
  const float rb = m.bound_radius[l];
  const auto touches = [&](int n, const std::vector<int>& index, const char* solid, auto touch, auto) {
    return link_touches(m, p, i, l, n, p.hits, rb, index, solid, confirm, touch);
  };
  return any_type(o, touches);
}
}  // namespace

void pose(const Model& m, const double* states, int count, Posed& out) {
  if (count == 1)
    pose_lanes_of<1>(m, states, 1, out, kNoStop);
  else
    pose_lanes_of<kBatch>(m, states, count, out, kNoStop);
  table_cells_of(m, states, count, out);
}

bool pose_scene_free(const Model& m, const Obstacles& o, const double* state, Posed& out, const Confirm& confirm) {
  if (m.static_scene_hit) return false;
  const auto contact = [&](int l) { return link_in_contact(m, o, out, 0, l, confirm); };
  const bool lazy = m.links <= 64;
  if (!pose_lanes_of<1>(m, state, 1, out, contact, lazy)) return false;
  table_cells_of(m, state, 1, out);
  return true;
}

void link_frame(const Posed& p, int i, int l, double* frame) {
  for (int e = 0; e < 12; ++e) frame[e] = p.frames[(12 * l + e) * kBatch + i];
}

bool scene_free(const Model& m, const Obstacles& o, Posed& p, int i, const Confirm& confirm) {
  if (m.static_scene_hit) return false;
  for (int l = 0; l < m.links; ++l)
    if (link_in_contact(m, o, p, i, l, confirm)) return false;
  return true;
}

bool self_free(const Model& m, Posed& p, int i, const Confirm& confirm) {
  for (std::size_t pair = 0; pair < m.pair_a.size(); ++pair) {
    const int a = m.pair_a[pair], b = m.pair_b[pair];
    const int la = a * kBatch + i, lb = b * kBatch + i;
    if (!spheres_touch(p.lx[la], p.ly[la], p.lz[la], m.bound_radius[a], p.lx[lb], p.ly[lb],
                       p.lz[lb], m.bound_radius[b]))
      continue;
    if (m.pair_table[pair] >= 0 && (SIMPNET_SPHERE_KERNELS_ISA::table_free(m, p, m.pair_table[pair]) >> i & 1u)) continue;  // certified apart
    place_link(m, p, a), place_link(m, p, b);
    bool touch = false;
    for (int sa = m.first[a]; sa < m.first[a + 1] && !touch; ++sa) {
      const int ka = sa * kBatch + i;
      for (int sb = m.first[b]; sb < m.first[b + 1] && !touch; ++sb) {
        const int kb = sb * kBatch + i;
        touch = spheres_touch(p.x[ka], p.y[ka], p.z[ka], m.radius[sa], p.x[kb], p.y[kb], p.z[kb],
                              m.radius[sb]);
      }
    }
    if (!touch) continue;
    if (!confirm.self) return false;
    for (int ta = m.inner_first[a]; ta < m.inner_first[a + 1]; ++ta) {
      const Point ca = inner_centre(m, p, i, a, ta);
      for (int tb = m.inner_first[b]; tb < m.inner_first[b + 1]; ++tb) {
        const Point cb = inner_centre(m, p, i, b, tb);
        if (spheres_touch(ca.x, ca.y, ca.z, m.inner_radius[ta], cb.x, cb.y, cb.z, m.inner_radius[tb]))
          return false;  // certain
      }
    }
    if (confirm.self(confirm.context, i, a, b)) return false;
  }
  return true;
}

unsigned suspects(const Model& m, const Obstacles& o, Posed& p, int count, const Confirm& confirm,
                  unsigned* invalid) {
  const unsigned all = (1u << count) - 1;  // count <= kBatch < 32
  *invalid = 0;
  if (m.static_scene_hit) return *invalid = all;
  unsigned bad = 0;
  for (int l = 0; l < m.links && bad != all; ++l) {
    if (m.bound_radius[l] < 0 || !m.moves[l]) continue;
    // A conservative screen: a mesh's bound counts as the box it is (suspects are decided exactly).
    const Ball ball = swept_bound(m, p, l);
    any_type(o, [&](int n, const std::vector<int>& index, const char* /*solid*/, auto touch, auto) {
      bad |= link_lanes(m, p, l, n, index, all & ~bad, ball, p.hits.data(), touch);
      return bad == all;
    });
  }
  for (std::size_t pair = 0; pair < m.pair_a.size() && bad != all; ++pair) {
    const int a = m.pair_a[pair], b = m.pair_b[pair];
    const int la = a * kBatch, lb = b * kBatch;
    unsigned near = lanes_spheres_touch(&p.lx[la], &p.ly[la], &p.lz[la], m.bound_radius[a], &p.lx[lb],
                                        &p.ly[lb], &p.lz[lb], m.bound_radius[b]) & all & ~bad;
    if (near && m.pair_table[pair] >= 0) near &= ~SIMPNET_SPHERE_KERNELS_ISA::table_free(m, p, m.pair_table[pair]);
    for (int sa = m.first[a]; sa < m.first[a + 1] && near; ++sa)
      for (int sb = m.first[b]; sb < m.first[b + 1] && near; ++sb) {
        const int ka = sa * kBatch, kb = sb * kBatch;
        const unsigned touching = lanes_spheres_touch(&p.x[ka], &p.y[ka], &p.z[ka], m.radius[sa], &p.x[kb],
                                                      &p.y[kb], &p.z[kb], m.radius[sb]) & near;
        near &= ~touching;  // this pair is decided in those states, one way or the other
        if (!confirm.self) {
          bad |= touching;
          continue;
        }
        for (unsigned open = touching; open; open &= open - 1) {
          const int i = __builtin_ctz(open);
          if (confirm.self(confirm.context, i, a, b)) *invalid |= 1u << i;
        }
        bad |= *invalid;
      }
  }
  if (!confirm.scene && !confirm.self) {  // every sphere contact counts: a contact is the verdict
    *invalid = bad & all;
    return 0;
  }
  return bad & ~*invalid & all;
}

namespace {

/// How far in t (q(t) = q + t * delta, either way) a state may move with table t's pair still
/// certified apart, up to `want`; `index`: the state's cell of t (Posed::table_cells, -1 for
/// one not placeable). 0 when its cell is not certified; else
/// to the nearer edge of the certified arc (one joint) or block (two) around its cell, less the
/// part of the state's own cell (so pose()'s whole cells suffice). `slowness[j]`: units of t per
/// fine cell (of kTurnCells) of joint j's motion; inf for a joint the motion does not move.
double table_reach(const FreeTable& t, int index, const double* slowness, double want) {
  if (t.dims == 0) return t.bit(0) ? want : 0.0;
  if (!table_bit(t, index)) return 0.0;  // not certified, or not placeable (index < 0)
  double reach = want;
  for (int d = 0; d < t.dims; ++d) {
    const double slow = slowness[t.joint[d]];
    if (std::isinf(slow)) continue;  // the motion does not move this joint
    int cells;  // whole table cells to the arc's or block's edge, beyond the state's own
    if (t.dims == 1) {
      if (t.ahead[index] == t.cells[0] - 1) continue;  // the whole turn
      cells = std::min(t.ahead[index], t.behind[index]);
    } else {
      cells = t.margin[index];
    }
    // A table cell is kTurnCells / cells[d] fine cells, a power of two.
    reach = std::min(reach, static_cast<double>(cells << (__builtin_ctz(kTurnCells) - __builtin_ctz(t.cells[d]))) * slow);
  }
  return reach;
}

/// Sum over the joints of bound[j] * |delta[j]|: how far (m) a unit of t can move a sphere centre
/// with speed bounds `bound` (inf when a bound is).
double speed_along(const double* bound, const double* delta, int dof) {
  double v = 0;
  for (int j = 0; j < dof; ++j) v += bound[j] * std::abs(delta[j]);
  return v;
}

/// clear[k] = min(clear[k], |a_k - b_k| - r) over the kBatch lanes: one sphere pair's gap.
/// Not inlined: inlined into certify's loops, GCC keeps clear[] in scalar registers and no
/// longer vectorises the lanes.
__attribute__((noinline)) void lanes_min_gap(const float* __restrict ax, const float* __restrict ay,
                                             const float* __restrict az, const float* __restrict bx,
                                             const float* __restrict by, const float* __restrict bz, float r,
                                             float* __restrict clear) {
  for (int k = 0; k < kBatch; ++k) {
    const float dx = ax[k] - bx[k], dy = ay[k] - by[k], dz = az[k] - bz[k];
    clear[k] = std::min(clear[k], std::sqrt(dx * dx + dy * dy + dz * dz) - r);
  }
}

/// clear[k] = min(clear[k], distance(x_k, y_k, z_k) - r) over the kBatch lanes: one sphere's gap
/// to one obstacle (noinline as lanes_min_gap).
template <typename Distance>
__attribute__((noinline)) void lanes_min_distance(const float* __restrict x, const float* __restrict y,
                                                  const float* __restrict z, float r, Distance distance,
                                                  float* __restrict clear) {
  for (int k = 0; k < kBatch; ++k) clear[k] = std::min(clear[k], distance(x[k], y[k], z[k]) - r);
}

/// What a float32 clearance gives up to its own rounding (the centres' and the obstacles' are in
/// the radii and sizes already): a few roundings of the magnitudes involved.
inline float clearance_slack(float x, float y, float z, float r) {
  return 1e-5f * (1.f + std::fabs(x) + std::fabs(y) + std::fabs(z) + r);
}

}  // namespace

void certify(const Model& m, const Obstacles& o, Posed& p, int count, const double* delta, double* tau) {
  if (m.static_scene_hit || m.dof > 64) {  // the second: beyond slowness[]; no such robot is loaded
    std::fill(tau, tau + count, 0.0);
    return;
  }
  const auto last = [count](int k) { return k < count ? k : count - 1; };  // lanes past count
  double slowness[64];  // table_reach's: t per fine cell of each joint
  for (int j = 0; j < m.dof; ++j)
    slowness[j] = 1 / (std::abs(delta[j]) * (kTurnCells / 6.28318530717958647692));
  alignas(32) float clear[kBatch];
  // Each link's bound's rounding slack per lane, for the scene's and the pairs' clearances.
  float* __restrict slacks = p.slack.data();
  for (int l = 0; l < m.links; ++l)
    for (int k = 0; k < kBatch; ++k)
      slacks[l * kBatch + k] = clearance_slack(p.lx[l * kBatch + k], p.ly[l * kBatch + k], p.lz[l * kBatch + k], m.bound_radius[l]);
  // Link vs scene: clearance over speed, the distal links first (the fastest: they lower tau
  // most, so the slower links' searches skip more). clear[] starts at the clearance tau already
  // asks for (no farther one can lower tau), so obstacles far from a link's bound are skipped.
  for (int l = m.links - 1; l >= 0; --l) {
    if (m.bound_radius[l] < 0 || !m.moves[l]) continue;
    const double v = speed_along(&m.speed[static_cast<std::size_t>(l) * m.dof], delta, m.dof);
    if (v == 0) continue;  // this motion moves no sphere of the link: as valid as the state
    if (!std::isfinite(v)) {
      std::fill(tau, tau + count, 0.0);
      return;
    }
    const int at = l * kBatch;
    const float rb = m.bound_radius[l];
    for (int k = 0; k < kBatch; ++k) clear[k] = static_cast<float>(tau[last(k)] * v);
    const float* slack = slacks + at;
    any_type(o, [&](int n, const std::vector<int>& index, const char*, auto touch, auto distance) {
      for (int e = 0; e < n; ++e) {
        if (index[e] < 0) continue;
        int near = 0;
        for (int k = 0; k < kBatch; ++k) near |= touch(e, p.lx[at + k], p.ly[at + k], p.lz[at + k], rb + clear[k]);
        if (!near) continue;
        const auto to_e = [&distance, e](float x, float y, float z) { return distance(e, x, y, z); };
        const auto spheres = [&](int from, int to) {  // spheres [from, to)
          for (int s = from; s < to; ++s)
            lanes_min_distance(&p.x[s * kBatch], &p.y[s * kBatch], &p.z[s * kBatch], m.radius[s], to_e, clear);
        };
        if (m.group_first[l] < m.group_first[l + 1]) {
          // A group's bound holds its spheres: where it stays farther from the obstacle than every
          // lane's clearance so far, none of them can lower it.
          for (int g = m.group_first[l]; g < m.group_first[l + 1]; ++g) {
            const int kg = g * kBatch;
            int closer = 0;
            for (int k = 0; k < kBatch; ++k)
              closer |= distance(e, p.gx[kg + k], p.gy[kg + k], p.gz[kg + k]) - m.group_radius[g] < clear[k];
            if (closer) spheres(m.group_begin[g], m.group_end[g]);
          }
        } else {
          spheres(m.first[l], m.first[l + 1]);
        }
      }
      return false;
    });
    const double inverse = 1 / v;
    for (int i = 0; i < count; ++i)
      tau[i] = std::min(tau[i], std::max(static_cast<double>(clear[i] - slack[i]), 0.0) * inverse);
  }
  // Link pairs: a pair whose bounds stay farther apart than tau asks (with the rounding's slack)
  // cannot lower it; else the arc a pair's free table certifies or, where that falls short, the
  // sphere clearance over the relative speed.
  for (std::size_t pair = 0; pair < m.pair_a.size(); ++pair) {
    const double v = speed_along(&m.pair_speed[pair * m.dof], delta, m.dof);
    if (v == 0) continue;  // the pair keeps its relative pose along the motion
    const int a = m.pair_a[pair], b = m.pair_b[pair];
    const int la = a * kBatch, lb = b * kBatch;
    const int table = m.pair_table[pair];
    const float* slack = slacks + lb;
    if (std::isfinite(v)) {
      for (int k = 0; k < kBatch; ++k) clear[k] = static_cast<float>(tau[last(k)] * v);
      const float bounds = m.bound_radius[a] + m.bound_radius[b];
      int near = 0;
      for (int k = 0; k < kBatch; ++k) {
        const float dx = p.lx[la + k] - p.lx[lb + k], dy = p.ly[la + k] - p.ly[lb + k], dz = p.lz[la + k] - p.lz[lb + k];
        const float reach = clear[k] + bounds + slack[k];
        near |= dx * dx + dy * dy + dz * dz < reach * reach;
      }
      if (!near) continue;  // every lane's spheres are farther apart than its tau asks
    }
    // The table next (0 without one): where it certifies every state's whole tau, the spheres
    // cannot add to it; with no finite speed bound, it is all there is.
    double from_table[kBatch] = {};
    bool table_enough = table >= 0;
    if (table >= 0) SIMPNET_SPHERE_KERNELS_ISA::table_free(m, p, table);  // looks the batch's cells up (table_cells)
    for (int i = 0; table >= 0 && i < count; ++i) {
      from_table[i] = table_reach(m.tables()[table], p.table_cells[table * kBatch + i], slowness, tau[i]);
      table_enough &= from_table[i] >= tau[i];
    }
    if (table_enough) continue;
    if (!std::isfinite(v)) {
      for (int i = 0; i < count; ++i) tau[i] = std::min(tau[i], from_table[i]);
      continue;
    }
    for (int sa = m.first[a]; sa < m.first[a + 1]; ++sa)
      for (int sb = m.first[b]; sb < m.first[b + 1]; ++sb) {
        const int ka = sa * kBatch, kb = sb * kBatch;
        lanes_min_gap(&p.x[ka], &p.y[ka], &p.z[ka], &p.x[kb], &p.y[kb], &p.z[kb], m.radius[sa] + m.radius[sb], clear);
      }
    const double inverse = 1 / v;
    for (int i = 0; i < count; ++i) {
      double certified = std::max(static_cast<double>(clear[i] - slack[i]), 0.0) * inverse;
      if (certified < tau[i]) certified = std::max(certified, from_table[i]);
      tau[i] = std::min(tau[i], certified);
    }
  }
}

}  // namespace simpnet::detail::spheres::SIMPNET_SPHERE_KERNELS_ISA

// The header's types' members: defined once, in the baseline copy (the v3 copy must not define
// them again), from the baseline copy's helpers.
#if SIMPNET_SPHERE_KERNELS_MEMBERS
namespace simpnet::detail::spheres {

void Posed::resize(const Model& m, const Obstacles& o) {
  const std::size_t n = static_cast<std::size_t>(kBatch) * m.spheres();  // lane-major
  const std::size_t l = static_cast<std::size_t>(kBatch) * m.links;
  x.assign(n, 0.f), y.assign(n, 0.f), z.assign(n, 0.f);
  lx.assign(l, 0.f), ly.assign(l, 0.f), lz.assign(l, 0.f);
  const std::size_t g = static_cast<std::size_t>(kBatch) * m.group_radius.size();
  gx.assign(g, 0.f), gy.assign(g, 0.f), gz.assign(g, 0.f);
  frames.assign(static_cast<std::size_t>(12) * l, 0.0);
  frame_f.assign(static_cast<std::size_t>(12) * m.links, 0.f);
  unplaced = 0;
  hits.assign(std::max({o.aabbs(), o.boxes(), o.cylinders(), o.spheres(), 1}), 0);
  pair_free.assign(m.pair_a.size(), 0u);
  cells.assign(static_cast<std::size_t>(kBatch) * (m.dof + 1), 0);
  const std::size_t padded = static_cast<std::size_t>((m.dof + kBatch - 1) / kBatch * kBatch);
  joint_q.assign(padded, 0.0), joint_sin.assign(padded, 0.0), joint_cos.assign(padded, 0.0);
  table_cells.assign(static_cast<std::size_t>(kBatch) * m.tables().size(), -1);
  table_pending.assign(m.tables().size(), 1);
  slack.assign(l, 0.f);
  posed_count = 0;
}

bool FreeTable::free_at(const double* state) const {
  const int c0 = dims > 0 ? baseline::fine_cell(state[joint[0]]) : 0;
  const int c1 = dims > 1 ? baseline::fine_cell(state[joint[1]]) : 0;
  return baseline::table_bit(*this, baseline::table_index(*this, c0, c1));
}

void FreeTable::index_runs() {
  ahead.clear(), behind.clear(), margin.clear();
  if (dims == 2) {
    // Chebyshev distance (8-neighbour steps, round both axes) from each cell to the nearest
    // cell not certified, by a breadth-first search from all of those: r = distance - 1.
    const int n0 = cells[0], n1 = cells[1], total = n0 * n1;
    std::vector<int> distance(total, -1), queue;
    queue.reserve(total);
    for (int c = 0; c < total; ++c)
      if (!bit(c)) distance[c] = 0, queue.push_back(c);
    margin.assign(total, 255);
    if (queue.empty()) return;  // every cell
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int c = queue[head], i = c % n0, j = c / n0;
      const int is[3] = {i == 0 ? n0 - 1 : i - 1, i, i == n0 - 1 ? 0 : i + 1};
      const int js[3] = {j == 0 ? n1 - 1 : j - 1, j, j == n1 - 1 ? 0 : j + 1};
      for (const int nj : js)
        for (const int ni : is) {
          const int next = ni + n0 * nj;
          if (distance[next] < 0) distance[next] = distance[c] + 1, queue.push_back(next);
        }
    }
    for (int c = 0; c < total; ++c) margin[c] = static_cast<std::uint8_t>(std::min(std::max(distance[c] - 1, 0), 255));
    return;
  }
  if (dims != 1) return;
  const int n = cells[0];
  int gap = -1;  // a cell not certified, where the runs start
  for (int c = 0; c < n && gap < 0; ++c)
    if (!bit(c)) gap = c;
  ahead.assign(n, static_cast<std::uint16_t>(n - 1));
  behind.assign(n, static_cast<std::uint16_t>(n - 1));
  if (gap < 0) return;  // every cell: the whole turn
  // Backwards from the gap for `ahead`, forwards for `behind`, once round the turn each.
  for (int step = 1; step <= n; ++step) {
    const int c = ((gap - step) % n + n) % n, next = (c + 1) % n;
    ahead[c] = bit(next) ? static_cast<std::uint16_t>(ahead[next] + 1) : 0;  // the gap's bit is clear
  }
  for (int step = 1; step <= n; ++step) {
    const int c = (gap + step) % n, previous = (c + n - 1) % n;
    behind[c] = bit(previous) ? static_cast<std::uint16_t>(behind[previous] + 1) : 0;
  }
}

}  // namespace simpnet::detail::spheres
#endif
