// libFuzzer harness: Robot::from_urdf_string on arbitrary bytes. A malformed URDF must raise
// std::invalid_argument (any other exception escapes and libFuzzer reports it as a crash); a
// robot that loads must give finite kinematics and answer the checker without crashing.
#include <simpnet/collision_checker.h>
#include <simpnet/robot.h>
#include <simpnet/scene.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  simpnet::SelfCollisionOptions few;
  few.samples = 20;  // the pairs sampling is the costly part of a load; keep iterations fast
  try {
    const simpnet::Robot robot = simpnet::Robot::from_urdf_string(xml, "", "", few, "fuzz");
    if (robot.dof() < 1) std::abort();
    simpnet::Scene scene;
    scene.add_box({0.3, 0.0, 0.2}, {0.2, 0.2, 0.2});
    const simpnet::CollisionChecker checker(robot, scene);
    const simpnet::Config mid = (robot.lower() + robot.upper()) / 2;
    if (!robot.lower().allFinite() || !robot.upper().allFinite()) std::abort();
    // NaN poses collide with nothing (e.g. a zero joint axis, which the loader now refuses);
    // offsets of 1e308 m may still overflow to inf, which is absurd but not undefined.
    if (robot.joint_positions(mid).array().isNaN().any()) std::abort();
    checker.is_valid(mid);
    checker.check_motion(robot.lower(), robot.upper(), 0.5);
  } catch (const std::invalid_argument&) {
    // The documented error for a malformed URDF.
  }
  return 0;
}
