#include "simpnet/motion.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

namespace simpnet {

double wrap_angle(double delta) {
  double w = std::fmod(delta + kPi, 2 * kPi);
  if (w < 0) w += 2 * kPi;
  return w - kPi;
}

double distance(const Config& a, const Config& b) { return (b - a).norm(); }

double path_length(const Path& path) {
  double length = 0;
  for (Eigen::Index i = 1; i < path.rows(); ++i) length += (path.row(i) - path.row(i - 1)).norm();
  return length;
}

double path_cost(const Path& path) { return path_length(path); }

namespace {
/// Six significant digits in the shortest notation (std::to_string prints 1e-300 as 0.000000).
std::string format_number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}
}  // namespace

void check_positive(double value, const char* argument) {
  if (!(std::isfinite(value) && value > 0))
    throw std::invalid_argument(std::string(argument) + ": expected a finite value > 0, got " +
                                format_number(value));
}

void check_resolution(double value, const char* argument) {
  if (!(std::isfinite(value) && value >= kMinResolution))
    throw std::invalid_argument(std::string(argument) + ": expected a finite value >= " +
                                format_number(kMinResolution) + " rad, got " + format_number(value));
}

int segment_steps(double length, double resolution) {
  check_resolution(resolution, "resolution");
  if (!(std::isfinite(length) && length >= 0))
    throw std::invalid_argument("length: expected a finite value >= 0, got " + format_number(length));
  // The cast below is undefined past INT_MAX (a tiny resolution or a huge segment): refuse it.
  const double steps = std::ceil(length / resolution - 1e-12);
  if (!(steps <= static_cast<double>(std::numeric_limits<int>::max())))
    throw std::invalid_argument("resolution: " + format_number(resolution) + " needs more than " +
                                std::to_string(std::numeric_limits<int>::max()) +
                                " steps for a segment of length " + format_number(length));
  return std::max(1, static_cast<int>(steps));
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
  check_resolution(resolution, "resolution");
  if (path.rows() < 2) return path;
  std::vector<int> steps(path.rows() - 1);
  std::int64_t total = 1;  // a sum of per-segment counts can pass INT_MAX
  for (Eigen::Index i = 1; i < path.rows(); ++i)
    total += steps[i - 1] = segment_steps((path.row(i) - path.row(i - 1)).norm(), resolution);
  if (total > std::numeric_limits<int>::max())
    throw std::invalid_argument("resolution: " + format_number(resolution) +
                                " makes the interpolated path longer than " +
                                std::to_string(std::numeric_limits<int>::max()) + " rows");
  Path out(static_cast<Eigen::Index>(total), path.cols());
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
