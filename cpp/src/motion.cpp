#include "simpnet/motion.h"

#include <cmath>
#include <string>

namespace simpnet {

double wrap_angle(double delta) {
  constexpr double kPi = 3.14159265358979323846;
  double w = std::fmod(delta + kPi, 2 * kPi);
  if (w < 0) w += 2 * kPi;
  return w - kPi;
}

double distance(const Config& a, const Config& b) { return (b - a).norm(); }

double path_cost(const Path& path) {
  double cost = 0;
  for (Eigen::Index i = 1; i < path.rows(); ++i) {
    double sq = 0;
    for (Eigen::Index j = 0; j < path.cols(); ++j) {
      const double d = wrap_angle(path(i, j) - path(i - 1, j));
      sq += d * d;
    }
    cost += std::sqrt(sq);
  }
  return cost;
}

double path_length(const Path& path) {
  double length = 0;
  for (Eigen::Index i = 1; i < path.rows(); ++i) length += (path.row(i) - path.row(i - 1)).norm();
  return length;
}

void check_positive(double value, const char* argument) {
  if (!(std::isfinite(value) && value > 0))
    throw std::invalid_argument(std::string(argument) + ": expected a finite value > 0, got " +
                                std::to_string(value));
}

int segment_steps(double length, double resolution) {
  check_positive(resolution, "resolution");
  return std::max(1, static_cast<int>(std::ceil(length / resolution - 1e-12)));
}

void check_path_shape(const Path& path, int dof, const char* argument) {
  if (path.rows() < 1 || path.cols() != dof)
    throw std::invalid_argument(std::string(argument) + ": expected shape (N >= 1, " +
                                std::to_string(dof) + "), got (" + std::to_string(path.rows()) +
                                ", " + std::to_string(path.cols()) + ")");
  if (!path.allFinite())
    throw std::invalid_argument(std::string(argument) + ": expected finite values (NaN or inf given)");
}

Path interpolate_path(const Path& path, double resolution) {
  check_positive(resolution, "resolution");
  if (path.rows() < 2) return path;
  std::vector<int> steps(path.rows() - 1);
  int total = 1;
  for (Eigen::Index i = 1; i < path.rows(); ++i)
    total += steps[i - 1] = segment_steps((path.row(i) - path.row(i - 1)).norm(), resolution);
  Path out(total, path.cols());
  int row = 0;
  out.row(row++) = path.row(0);
  for (Eigen::Index i = 1; i < path.rows(); ++i)
    for (int k = 1; k <= steps[i - 1]; ++k) {
      const double t = static_cast<double>(k) / steps[i - 1];
      out.row(row++) = path.row(i - 1) + t * (path.row(i) - path.row(i - 1));
    }
  return out;
}

}  // namespace simpnet
