// Scene: obstacles are validated on the way in and read back as [cx, cy, cz, L, W, H].
#include <gtest/gtest.h>

#include <simpnet/scene.h>

#include <cmath>

#include "complex_workspace.h"

namespace simpnet {
namespace {

TEST(Scene, AddAndReadBack) {
  Scene scene;
  EXPECT_TRUE(scene.empty());
  EXPECT_EQ(scene.add_box({0.1, 0.2, 0.3}, {0.4, 0.5, 0.6}), 0);
  EXPECT_EQ(scene.add_sphere({1, 0, 0}, 0.1), 1);
  EXPECT_EQ(scene.add_cylinder({0, 1, 0}, 0.05, 0.3, Eigen::Quaterniond::Identity(), "pole"), 2);
  EXPECT_EQ(scene.add_box({-1, 0, 0.5}, {0.1, 0.1, 0.1}, Eigen::Quaterniond::Identity(), "crate"), 3);
  EXPECT_EQ(scene.size(), 4);
  EXPECT_FALSE(scene.empty());

  const auto& o = scene.obstacles();
  EXPECT_EQ(o[0].type, Obstacle::Type::Box);
  EXPECT_EQ(o[0].name, "box0");
  EXPECT_EQ(o[1].type, Obstacle::Type::Sphere);
  EXPECT_EQ(o[1].name, "sphere1");
  EXPECT_DOUBLE_EQ(o[1].radius, 0.1);
  EXPECT_EQ(o[2].type, Obstacle::Type::Cylinder);
  EXPECT_EQ(o[2].name, "pole");
  EXPECT_DOUBLE_EQ(o[2].length, 0.3);
  EXPECT_EQ(o[3].name, "crate");
  EXPECT_TRUE(o[0].axis_aligned());

  // boxes(): only the boxes, in insertion order.
  const RowMatrix boxes = scene.boxes();
  ASSERT_EQ(boxes.rows(), 2);
  ASSERT_EQ(boxes.cols(), 6);
  RowMatrix expected(2, 6);
  expected << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, -1, 0, 0.5, 0.1, 0.1, 0.1;
  EXPECT_EQ(boxes, expected);

  scene.clear();
  EXPECT_TRUE(scene.empty());
  EXPECT_EQ(scene.boxes().rows(), 0);
}

TEST(Scene, OrientationIsNormalised) {
  Scene scene;
  const Eigen::Quaterniond q(2.0, 0.0, 0.0, 2.0);  // 90 degrees about z, not unit
  scene.add_box({0, 0, 0}, {1, 2, 3}, q);
  const Obstacle& o = scene.obstacles()[0];
  EXPECT_NEAR(o.orientation.norm(), 1.0, 1e-12);
  EXPECT_FALSE(o.axis_aligned());
  EXPECT_NEAR(o.orientation.angularDistance(Eigen::Quaterniond(
                  Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))), 0.0, 1e-12);
}

TEST(Scene, RejectsBadInput) {
  Scene scene;
  const double nan = std::nan("");
  EXPECT_THROW(scene.add_box({0, 0, 0}, {0.1, 0.0, 0.1}), std::invalid_argument);
  EXPECT_THROW(scene.add_box({0, 0, 0}, {0.1, -1.0, 0.1}), std::invalid_argument);
  EXPECT_THROW(scene.add_box({0, 0, 0}, {0.1, nan, 0.1}), std::invalid_argument);
  EXPECT_THROW(scene.add_box({nan, 0, 0}, {0.1, 0.1, 0.1}), std::invalid_argument);
  EXPECT_THROW(scene.add_box({0, 0, 0}, {0.1, 0.1, 0.1}, Eigen::Quaterniond(0, 0, 0, 0)),
               std::invalid_argument);
  EXPECT_THROW(scene.add_sphere({0, 0, 0}, 0.0), std::invalid_argument);
  EXPECT_THROW(scene.add_sphere({0, 0, 0}, INFINITY), std::invalid_argument);
  EXPECT_THROW(scene.add_cylinder({0, 0, 0}, 0.1, -0.2), std::invalid_argument);
  EXPECT_THROW(scene.add_cylinder({0, 0, 0}, -0.1, 0.2), std::invalid_argument);
  EXPECT_TRUE(scene.empty());  // nothing half-added
}

TEST(Scene, ComplexWorkspaceMatchesSpec) {
  const Scene scene = bench::complex_workspace();
  EXPECT_EQ(scene.size(), 10);
  const RowMatrix boxes = scene.boxes();
  ASSERT_EQ(boxes.rows(), 10);
  // The wall behind the robot: 0.5 x 2.4 x 1.0 at (-0.8, 0, 0.4).
  RowMatrix wall(1, 6);
  wall << -0.8, 0, 0.4, 0.5, 2.4, 1.0;
  EXPECT_EQ(boxes.row(9), wall.row(0));
  // Every table object rests on the table top (z = H / 2).
  for (int i = 2; i < 6; ++i) EXPECT_DOUBLE_EQ(boxes(i, 2), boxes(i, 5) / 2) << i;
}

}  // namespace
}  // namespace simpnet
