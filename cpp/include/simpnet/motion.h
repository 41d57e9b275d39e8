#pragma once
// Joint-space interpolation, distances and path cost: the one definition every planner uses.
#include "simpnet/types.h"

namespace simpnet {

/// Wraps an angle difference into [-pi, pi). Not used by distances or costs: the joints are
/// bounded, and every planner, check and interpolation moves along the unwrapped segment.
double wrap_angle(double delta);
/// Joint-space L2 distance of the straight segment a -> b (no wrapping: joints are bounded).
double distance(const Config& a, const Config& b);
/// Path cost as SPEC.md 5.6 defines it: sum over segments of the unwrapped joint-space L2 norm
/// ||q_{i+1} - q_i||, the segments the checker interpolated (a joint going from -2.48 to 2.48
/// travels 4.96 rad, not 2 pi - 4.96). Equal to path_length: the cost is the length.
double path_cost(const Path& path);
/// Sum of the straight-segment lengths (the distance actually travelled in joint space).
double path_length(const Path& path);
/// Number of equal steps a segment of length `length` needs so that no step exceeds
/// `resolution` (at least 1). Throws std::invalid_argument unless check_resolution passes.
int segment_steps(double length, double resolution);
/// The path with every segment subdivided so that no step exceeds `resolution`.
Path interpolate_path(const Path& path, double resolution);
/// Throws std::invalid_argument naming `argument` unless value is finite and > 0.
void check_positive(double value, const char* argument);
/// The finest motion-check step accepted anywhere (rad, joint-space L2). A finer step turns one
/// segment into millions of states (1e-9 rad: about 20 minutes for a 0.1 rad segment), so every
/// resolution argument is bounded below, not only the deadline.
constexpr double kMinResolution = 1e-4;
/// Throws std::invalid_argument naming `argument` unless value is finite and >= kMinResolution.
void check_resolution(double value, const char* argument);
/// Throws std::invalid_argument naming `argument` unless the path has >= 1 row of `dof`
/// finite columns.
void check_path_shape(const Path& path, int dof, const char* argument);

}  // namespace simpnet
