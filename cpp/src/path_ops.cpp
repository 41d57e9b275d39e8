#include "simpnet/path_ops.h"

#include <stdexcept>

#include "simpnet/motion.h"

namespace simpnet {

Path to_path(const std::vector<Config>& waypoints) {
  if (waypoints.empty()) throw std::invalid_argument("path: expected at least one waypoint");
  const Eigen::Index dof = waypoints.front().size();
  Path out(static_cast<Eigen::Index>(waypoints.size()), dof);
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (waypoints[i].size() != dof)
      throw std::invalid_argument("path: waypoints of different sizes");
    out.row(static_cast<Eigen::Index>(i)) = waypoints[i].transpose();
  }
  return out;
}

std::vector<Config> to_waypoints(const Path& path) {
  std::vector<Config> out;
  out.reserve(static_cast<std::size_t>(path.rows()));
  for (Eigen::Index i = 0; i < path.rows(); ++i) out.emplace_back(path.row(i).transpose());
  return out;
}

std::vector<Config> contract_path(const CollisionChecker& checker, const std::vector<Config>& path,
                                  double resolution) {
  check_resolution(resolution, "resolution");
  const std::size_t n = path.size();
  if (n <= 2) return path;
  std::vector<Config> out;
  out.push_back(path.front());
  std::size_t i = 0;
  while (i + 1 < n) {
    std::size_t j = n - 1;
    while (j > i + 1 && !checker.check_motion(path[i], path[j], resolution)) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

Path contract_path(const CollisionChecker& checker, const Path& path, double resolution) {
  check_path_shape(path, checker.robot().dof(), "path");
  return to_path(contract_path(checker, to_waypoints(path), resolution));
}

std::vector<Config> cut_corners(const CollisionChecker& checker, const std::vector<Config>& path,
                                double resolution, int halvings, double verify_resolution,
                                std::vector<bool>* cut_segments) {
  check_resolution(resolution, "resolution");
  if (verify_resolution != 0) check_resolution(verify_resolution, "verify_resolution");
  if (halvings < 1 || halvings > kMaxCornerHalvings)
    throw std::invalid_argument("halvings: expected an integer in [1, " + std::to_string(kMaxCornerHalvings) +
                                "], got " + std::to_string(halvings));
  const bool verifies = verify_resolution > 0 && verify_resolution < resolution;
  if (cut_segments) cut_segments->clear();
  if (path.size() <= 2) {
    if (cut_segments) cut_segments->assign(path.size() > 1 ? 1 : 0, false);
    return path;
  }
  std::vector<Config> out;
  out.reserve(2 * path.size());
  out.push_back(path.front());
  Config cut_a, cut_b;
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    const Config& v = path[i];
    const Config& b = path[i + 1];
    bool cut = false;
    double t = 0.5;
    for (int step = 0; step < halvings && !cut; ++step, t *= 0.5) {
      const Config& a = out.back();  // the previous corner's b', or the state before v
      cut_a = v + t * (a - v);
      cut_b = v + t * (b - v);
      cut = checker.check_motion_conservative(cut_a, cut_b, resolution) &&
            (!verifies || checker.check_motion_conservative(cut_a, cut_b, verify_resolution));
    }
    if (!cut) {
      out.push_back(v);
      if (cut_segments) cut_segments->push_back(false);
      continue;
    }
    out.push_back(cut_a);
    out.push_back(cut_b);
    if (cut_segments) {
      cut_segments->push_back(false);  // ... -> a', on the old segment into v
      cut_segments->push_back(true);   // a' -> b', checked as it is
    }
  }
  out.push_back(path.back());
  if (cut_segments) cut_segments->push_back(false);
  return out;
}

Path cut_corners(const CollisionChecker& checker, const Path& path, double resolution, int halvings,
                 double verify_resolution) {
  check_path_shape(path, checker.robot().dof(), "path");
  return to_path(cut_corners(checker, to_waypoints(path), resolution, halvings, verify_resolution));
}

std::vector<Config> drop_invalid_states(const CollisionChecker& checker,
                                        const std::vector<Config>& path) {
  std::vector<Config> out;
  out.reserve(path.size());
  for (std::size_t i = 0; i < path.size(); ++i)
    if (i == 0 || i + 1 == path.size() || checker.is_valid(path[i])) out.push_back(path[i]);
  return out;
}

Path drop_invalid_states(const CollisionChecker& checker, const Path& path) {
  check_path_shape(path, checker.robot().dof(), "path");
  return to_path(drop_invalid_states(checker, to_waypoints(path)));
}

}  // namespace simpnet
