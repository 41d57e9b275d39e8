#include "simpnet/node_features.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace simpnet {

int feature_count(FeatureKind kind) {
  switch (kind) {
    case FeatureKind::Full: return kFullFeatures;
    case FeatureKind::Relaxed: return kRelaxedFeatures;
    case FeatureKind::None: return 0;
  }
  return 0;
}

const char* to_string(FeatureKind kind) {
  switch (kind) {
    case FeatureKind::Full: return "full";
    case FeatureKind::Relaxed: return "relaxed";
    case FeatureKind::None: return "none";
  }
  return "none";
}

FeatureKind parse_feature_kind(const std::string& name, const char* argument) {
  if (name == "full") return FeatureKind::Full;
  if (name == "relaxed") return FeatureKind::Relaxed;
  if (name == "none") return FeatureKind::None;
  throw std::invalid_argument(std::string(argument) +
                              ": expected 'full', 'relaxed' or 'none', got '" + name + "'");
}

namespace {
// The six angle terms of one joint, written at `out`.
inline void angle_terms(double q, double q_goal, float* out) {
  const double s = std::sin(q), c = std::cos(q);
  const double sg = std::sin(q_goal), cg = std::cos(q_goal);
  out[0] = static_cast<float>(s);
  out[1] = static_cast<float>(c);
  out[2] = static_cast<float>(sg);
  out[3] = static_cast<float>(cg);
  out[4] = static_cast<float>(std::abs(sg - s));
  out[5] = static_cast<float>(std::abs(cg - c));
}
}  // namespace

void node_features(const Robot& robot, FeatureKind kind, const double* q, const double* q_goal,
                   float* out, double* scratch) {
  const int dof = robot.dof();
  if (kind == FeatureKind::None) return;
  if (kind == FeatureKind::Relaxed) {
    for (int i = 0; i < dof; ++i) angle_terms(q[i], q_goal[i], out + kRelaxedFeatures * i);
    return;
  }
  double* x = scratch;             // (dof, 3)
  double* x_goal = scratch + 3 * dof;  // (dof, 3)
  robot.joint_positions(q, x);
  robot.joint_positions(q_goal, x_goal);
  for (int i = 0; i < dof; ++i) {
    float* f = out + kFullFeatures * i;
    double sq = 0;
    for (int k = 0; k < 3; ++k) {
      const double a = x[3 * i + k], b = x_goal[3 * i + k];
      f[k] = static_cast<float>(a);
      f[3 + k] = static_cast<float>(b);
      f[6 + k] = static_cast<float>(std::abs(b - a));
      sq += (b - a) * (b - a);
    }
    f[9] = static_cast<float>(std::sqrt(sq));
    angle_terms(q[i], q_goal[i], f + 10);
  }
}

void node_features(const Robot& robot, FeatureKind kind, const double* q, const double* q_goal,
                   float* out) {
  const int need = node_features_scratch_size(robot.dof());
  constexpr int kStack = 6 * 32;
  if (need <= kStack) {
    double scratch[kStack];
    node_features(robot, kind, q, q_goal, out, scratch);
  } else {
    std::vector<double> scratch(need);
    node_features(robot, kind, q, q_goal, out, scratch.data());
  }
}

}  // namespace simpnet
