#pragma once
// A seeded generator of MotionBenchMaker-like scenes (a UR5-sized arm among 10-25 oriented boxes
// and cylinders: shelves, posts and clutter within reach), shared by the spheres benchmarks.
#include <simpnet/scene.h>

#include <cmath>
#include <random>

namespace simpnet::bench {

/// 10-25 obstacles, 2/3 boxes and 1/3 cylinders, randomly oriented, centred 0.35-0.95 m from the
/// base (z in 0-1.1 m), none within 0.25 m of the base axis below 0.3 m (the arm's mount). The
/// same seed gives the same scene.
inline Scene mbm_like_scene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1), angle(-M_PI, M_PI);
  Scene scene;
  const int n = 10 + static_cast<int>(unit(rng) * 16);
  while (scene.size() < n) {
    const double r = 0.35 + 0.6 * unit(rng), phi = angle(rng), z = 1.1 * unit(rng);
    const Eigen::Vector3d c(r * std::cos(phi), r * std::sin(phi), z);
    const Eigen::Vector3d axis = Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5).normalized();
    const Eigen::Quaterniond o(Eigen::AngleAxisd(angle(rng), axis));
    if (unit(rng) < 2.0 / 3) {
      const Eigen::Vector3d size(0.04 + 0.3 * unit(rng), 0.04 + 0.3 * unit(rng), 0.02 + 0.15 * unit(rng));
      if (std::hypot(c.x(), c.y()) - size.norm() / 2 < 0.25 && c.z() - size.norm() / 2 < 0.3) continue;
      scene.add_box(c, size, o);
    } else {
      const double radius = 0.02 + 0.06 * unit(rng), length = 0.1 + 0.4 * unit(rng);
      if (std::hypot(c.x(), c.y()) - length / 2 - radius < 0.25 && c.z() - length / 2 < 0.3) continue;
      scene.add_cylinder(c, radius, length, o);
    }
  }
  return scene;
}

}  // namespace simpnet::bench
