#pragma once
// Per-joint node features of SPEC.md section 4: the one definition the planner (C++) and the
// training code (through simpnet._core.node_features) share.
#include <string>

#include "simpnet/robot.h"

namespace simpnet {

/// Which node features a sampler reads.
///  - Full (16 per node): x_t (3), x_goal (3), |x_goal - x_t| (3), ||x_goal - x_t|| (1),
///    sin q_t, cos q_t, sin q_goal, cos q_goal, |sin q_goal - sin q_t|, |cos q_goal - cos q_t|,
///    where x_i is the world position of joint i's origin (Robot::joint_positions) and node i's
///    angle terms use joint i's angle.
///  - Relaxed (6 per node, RelaxedFK-SIMPNet): the six angle terms only, no kinematics.
///  - None (0 per node): MPNet and KG-Planner read q and q_target directly.
enum class FeatureKind { Full, Relaxed, None };

constexpr int kFullFeatures = 16;
constexpr int kRelaxedFeatures = 6;

/// Values per node: 16, 6 or 0.
int feature_count(FeatureKind kind);
/// "full", "relaxed", "none".
const char* to_string(FeatureKind kind);
/// Inverse of to_string; throws std::invalid_argument naming `argument` for anything else.
FeatureKind parse_feature_kind(const std::string& name, const char* argument = "feature_kind");

/// Doubles of scratch node_features needs for a robot of `dof` joints.
inline int node_features_scratch_size(int dof) { return 6 * dof; }

/// Writes the (dof, feature_count(kind)) features of node state `q` towards `q_goal`, row-major,
/// into `out`. q and q_goal hold dof finite values. `scratch` must hold
/// node_features_scratch_size(dof) doubles. Allocates nothing; safe from several threads.
void node_features(const Robot& robot, FeatureKind kind, const double* q, const double* q_goal,
                   float* out, double* scratch);
/// Same, with stack scratch for dof <= 32 (a heap buffer beyond that).
void node_features(const Robot& robot, FeatureKind kind, const double* q, const double* q_goal,
                   float* out);

}  // namespace simpnet
