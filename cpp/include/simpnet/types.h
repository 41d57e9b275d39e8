#pragma once
// Plain value types shared by every part of the core.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

namespace simpnet {

/// A configuration in radians (metres for prismatic joints), one entry per movable joint.
using Config = Eigen::VectorXd;
/// A row-major batch: one configuration (or one point) per row.
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// A path: waypoints as rows, start first.
using Path = RowMatrix;

inline constexpr double kPi = 3.14159265358979323846;

/// Raised for a file that does not exist (Python: FileNotFoundError).
class FileNotFoundError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace simpnet
