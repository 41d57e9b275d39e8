// libFuzzer harness: Scene::add_box/add_cylinder/add_sphere with arbitrary doubles (NaN, inf,
// zero, negative, huge), then a checker over the scene. Bad values must raise
// std::invalid_argument; a scene that builds must be checkable (no crash, no sanitizer report).
#include <simpnet/collision_checker.h>
#include <simpnet/resources.h>
#include <simpnet/robot.h>
#include <simpnet/scene.h>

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
      switch (kind % 3) {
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
        default: scene.add_sphere(center, next(data, size));
      }
    } catch (const std::invalid_argument&) {
      // The documented error for a bad obstacle.
    }
  }
  const simpnet::CollisionChecker checker(robot, scene);
  simpnet::Config q(6), r(6);
  q << 0.0, -1.2, 1.2, -1.57, -1.57, 0.0;
  r << 1.0, -1.0, 1.0, -1.5, -1.5, 0.5;
  checker.is_valid(q);
  checker.check_motion(q, r, 0.1);
  scene.boxes();
  return 0;
}
