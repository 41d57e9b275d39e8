#pragma once
// The SPEC's complex workspace with the authors' unseen table layout (SPEC.md section 2), shared
// by the micro-benchmarks and the tests.
#include <simpnet/scene.h>

#include <array>

namespace simpnet::bench {

/// 2 table slabs, 4 table objects, 3 raised boxes and the wall, as [cx, cy, cz, L, W, H]
/// (centre, full extents, axis-aligned).
inline constexpr std::array<std::array<double, 6>, 10> kComplexBoxes = {{
    {0.0, 0.6, -0.075, 2.0, 1.2, 0.1},   // table slab
    {0.0, -0.6, -0.075, 2.0, 1.2, 0.1},  // table slab
    {0.6, 0.6, 0.05, 0.30, 0.17, 0.10},  // monitor
    {0.25, -0.7, 0.09, 0.28, 0.28, 0.18},  // desktop
    {0.25, 0.6, 0.12, 0.28, 0.17, 0.24},   // screwdriver box
    {0.4, 0.0, 0.05, 0.30, 0.17, 0.10},    // disassembly container
    {0.15, -0.45, 0.55, 0.28, 0.28, 0.18},  // desktop I
    {0.15, 0.55, 0.55, 0.28, 0.28, 0.18},   // desktop II
    {0.0, 0.0, 0.8, 0.30, 0.17, 0.10},      // container II
    {-0.8, 0.0, 0.4, 0.5, 2.4, 1.0},        // wall behind the robot
}};

inline constexpr std::array<const char*, 10> kComplexNames = {
    "table_left", "table_right", "monitor", "desktop", "screwdriver_box", "container",
    "desktop_1", "desktop_2", "container_2", "wall"};

inline Scene complex_workspace() {
  Scene scene;
  for (std::size_t i = 0; i < kComplexBoxes.size(); ++i) {
    const auto& b = kComplexBoxes[i];
    scene.add_box({b[0], b[1], b[2]}, {b[3], b[4], b[5]}, Eigen::Quaterniond::Identity(),
                  kComplexNames[i]);
  }
  return scene;
}

}  // namespace simpnet::bench
