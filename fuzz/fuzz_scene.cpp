// libFuzzer harness: Scene::add_box/add_cylinder/add_sphere/add_mesh with arbitrary doubles (NaN,
// inf, zero, negative, huge) and mesh indices, then a checker of each backend over the scene. Bad values must raise
// std::invalid_argument; a scene that builds must be checkable (no crash, no sanitizer report).
#include <simpnet/collision_checker.h>
#include <simpnet/resources.h>
#include <simpnet/robot.h>
#include <simpnet/scene.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace {
/// Reads the next double from the input (zero once it runs out).
double next(const std::uint8_t*& data, std::size_t& size) {
  double value = 0.0;
  if (size >= sizeof value) {
    std::memcpy(&value, data, sizeof value);
    data += sizeof value, size -= sizeof value;
  }
  return value;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Few self-collision samples: the default 10,000 take tens of seconds under ASan, which
  // libFuzzer would report as a timeout of the first input.
  static const simpnet::Robot robot =
      simpnet::Robot::from_urdf(simpnet::find_data_file("robots/ur5e.urdf"), "", "", {200, 42});
  simpnet::Scene scene;
  for (int i = 0; i < 8 && size > 0; ++i) {
    const std::uint8_t kind = *data;
    ++data, --size;
    const Eigen::Vector3d center(next(data, size), next(data, size), next(data, size));
    try {
      // Kind bytes >= 0xF0 add a mesh; below, kind % 3 picks a primitive, as before meshes (the
      // corpus's regression inputs keep their meaning).
      switch (kind >= 0xF0 ? 3 : kind % 3) {
        case 0: {
          const Eigen::Vector3d extent(next(data, size), next(data, size), next(data, size));
          const Eigen::Quaterniond q(next(data, size), next(data, size), next(data, size), next(data, size));
          scene.add_box(center, extent, q);
          break;
        }
        case 1: {
          const double radius = next(data, size), length = next(data, size);
          scene.add_cylinder(center, radius, length);
          break;
        }
        case 2: scene.add_sphere(center, next(data, size)); break;
        default: {  // 4 vertices, 2 triangles with indices from the input (some out of range)
          simpnet::RowMatrix vertices(4, 3);
          for (int v = 0; v < 12; ++v) vertices(v / 3, v % 3) = next(data, size);
          simpnet::TriangleIndices triangles(2, 3);
          for (int t = 0; t < 6; ++t) {
            const double index = next(data, size);  // cast only what fits: no UB on NaN, 1e300
            triangles(t / 3, t % 3) = std::abs(index) < 1e18 ? static_cast<std::int64_t>(index) : -1;
          }
          scene.add_mesh(vertices, triangles, center);
        }
      }
    } catch (const std::invalid_argument&) {
      // The documented error for a bad obstacle.
    }
  }
  simpnet::Config q(6), r(6);
  q << 0.0, -1.2, 1.2, -1.57, -1.57, 0.0;
  r << 1.0, -1.0, 1.0, -1.5, -1.5, 0.5;
  for (const char* backend : {"spheres", "fcl"}) {
    const simpnet::CollisionChecker checker(robot, scene, backend);
    checker.is_valid(q);
    checker.check_motion(q, r, 0.1);
  }
  scene.boxes();
  return 0;
}
