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
