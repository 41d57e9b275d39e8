// The separation filters in front of GJK (cpp/src/separation.h): "certainly apart" and
// "certainly touching" never contradict FCL, on random boxes, cylinders and spheres posed close
// enough that about half the pairs touch.
#include <gtest/gtest.h>

#include <fcl/fcl.h>

#include <random>

#include "fcl_shapes.h"
#include "separation.h"

namespace simpnet {
namespace {

struct Posed {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  Eigen::Isometry3d pose;
};

Posed random_primitive(std::mt19937& rng) {
  std::uniform_real_distribution<double> size(0.01, 0.3), u(-1, 1);
  std::shared_ptr<fcl::CollisionGeometryd> g;
  switch (std::uniform_int_distribution<int>(0, 2)(rng)) {
    case 0: g = std::make_shared<fcl::Boxd>(size(rng), size(rng), size(rng)); break;
    case 1: g = std::make_shared<fcl::Cylinderd>(size(rng) / 2, size(rng)); break;
    default: g = std::make_shared<fcl::Sphered>(size(rng) / 2); break;
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.15;
  return {g, pose};
}

bool fcl_touch(const Posed& x, const Posed& y) {
  fcl::CollisionObjectd a(x.geometry), b(y.geometry);
  a.setTransform(x.pose.linear(), x.pose.translation());
  b.setTransform(y.pose.linear(), y.pose.translation());
  a.computeAABB(), b.computeAABB();
  return detail::objects_touch_either(a, b);
}

TEST(Separation, FiltersNeverContradictFcl) {
  std::mt19937 rng(5);
  int touching = 0, certain = 0, apart = 0, filtered = 0;
  for (int n = 0; n < 40000; ++n) {
    const Posed x = random_primitive(rng), y = random_primitive(rng);
    const auto bx = detail::transformed(detail::local_bound(*x.geometry), x.pose);
    const auto by = detail::transformed(detail::local_bound(*y.geometry), y.pose);
    const bool touch = fcl_touch(x, y);
    touching += touch, apart += !touch;
    if (detail::certainly_touch(bx, by)) {
      ++certain;
      ASSERT_TRUE(touch) << "certain contact FCL denies, pair " << n;
    }
    if (!detail::may_touch(bx, by)) {
      ++filtered;
      ASSERT_FALSE(touch) << "filtered pair FCL finds touching, pair " << n;
    }
  }
  ASSERT_GT(touching, 5000);
  ASSERT_GT(apart, 5000);
  // Most contacts are decided without GJK, and most separations too.
  EXPECT_GT(certain, touching * 9 / 10);
  EXPECT_GT(filtered, apart * 9 / 10);
}

TEST(Separation, SegmentBoxDistanceIsAPointsDistanceAndNearTheMinimum) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int n = 0; n < 2000; ++n) {
    detail::Obb box;
    box.center = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.2;
    box.axes = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    box.half = Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseAbs() * 0.2 + Eigen::Vector3d::Constant(0.01);
    const Eigen::Vector3d a = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.5;
    const Eigen::Vector3d b = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.5;
    // The minimum over a dense sample of the segment.
    double sampled = 1e9;
    for (int k = 0; k <= 20000; ++k) {
      const Eigen::Vector3d p = box.axes.transpose() * (a + (b - a) * (k / 20000.0) - box.center);
      sampled = std::min(sampled, (p.cwiseAbs() - box.half).cwiseMax(0.0).norm());
    }
    const double d = detail::segment_box_distance(a, b, box);
    EXPECT_LE(d, sampled + 1e-4 * (b - a).norm()) << n;
    // Never below the true minimum, which the dense sample exceeds by at most its spacing.
    EXPECT_GE(d, sampled - (b - a).norm() / 20000.0 - 1e-12) << n;
  }
}

}  // namespace
}  // namespace simpnet
