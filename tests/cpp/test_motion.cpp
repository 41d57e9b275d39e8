// Joint-space helpers: wrapping, cost (unwrapped), step counts and interpolation.
#include <gtest/gtest.h>

#include <simpnet/motion.h>

#include <cmath>

#include "test_support.h"

namespace simpnet {
namespace {

using namespace simpnet::test;

TEST(Motion, WrapAngleIntoHalfOpenRange) {
  EXPECT_DOUBLE_EQ(wrap_angle(0.0), 0.0);
  EXPECT_NEAR(wrap_angle(2 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(-2 * kPi - 0.1), -0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(kPi + 0.5), -kPi + 0.5, 1e-12);
  EXPECT_NEAR(wrap_angle(-kPi - 0.5), kPi - 0.5, 1e-12);
  EXPECT_NEAR(wrap_angle(kPi), -kPi, 1e-12);  // [-pi, pi): pi maps to -pi
  EXPECT_NEAR(wrap_angle(-kPi), -kPi, 1e-12);
  for (double x = -20; x < 20; x += 0.37) {
    const double w = wrap_angle(x);
    EXPECT_GE(w, -kPi);
    EXPECT_LT(w, kPi);
    EXPECT_NEAR(std::remainder(x - w, 2 * kPi), 0.0, 1e-9);
  }
}

TEST(Motion, PathCostIsTheUnwrappedLength) {
  Path path(2, 2);
  path << 3.0, 0.0, -3.0, 0.0;  // 6 rad apart: the checker interpolates all 6 (2 pi - 6 wrapped)
  EXPECT_NEAR(path_cost(path), 6.0, 1e-12);
  EXPECT_NEAR(path_length(path), 6.0, 1e-12);

  Path direct(2, 6);  // the example: a direct segment 4.96 rad long once scored 3.93
  direct.setZero();
  direct(0, 0) = -2.48, direct(1, 0) = 2.48;
  EXPECT_NEAR(path_cost(direct), 4.96, 1e-12);

  Path square(3, 2);
  square << 0, 0, 0.3, 0.4, 0.3, 0;  // 0.5 + 0.4
  EXPECT_NEAR(path_cost(square), 0.9, 1e-12);
  EXPECT_NEAR(path_length(square), 0.9, 1e-12);
  square(2, 1) = 4.4;  // 4 rad on joint 1 costs 4, not 2 pi - 4
  EXPECT_NEAR(path_cost(square), 0.5 + 4.0, 1e-12);

  Path single(1, 6);
  single.setZero();
  EXPECT_DOUBLE_EQ(path_cost(single), 0.0);
  EXPECT_DOUBLE_EQ(path_length(single), 0.0);
}

TEST(Motion, Distance) {
  Config a(3), b(3);
  a << 0, 0, 0;
  b << 1, 2, 2;
  EXPECT_DOUBLE_EQ(distance(a, b), 3.0);
}

TEST(Motion, SegmentSteps) {
  EXPECT_EQ(segment_steps(0.0, 0.05), 1);    // at least one step
  EXPECT_EQ(segment_steps(0.01, 0.05), 1);
  EXPECT_EQ(segment_steps(1.0, 0.05), 20);   // exact multiple: no extra step
  EXPECT_EQ(segment_steps(0.15, 0.05), 3);   // 0.15 / 0.05 is 2.9999999999999996 in doubles
  EXPECT_EQ(segment_steps(1.0001, 0.05), 21);
  EXPECT_EQ(segment_steps(1.0, 0.3), 4);
  EXPECT_THROW(segment_steps(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(segment_steps(1.0, -0.1), std::invalid_argument);
  EXPECT_THROW(segment_steps(1.0, std::nan("")), std::invalid_argument);
}

TEST(Motion, InterpolatePathBoundsEveryStep) {
  Path path(4, 3);
  path << 0, 0, 0, 1, 0.5, -0.3, 1, 0.5, -0.3, -2, 2, 1;  // includes a zero-length segment
  const double resolution = 0.07;
  const Path fine = interpolate_path(path, resolution);
  ASSERT_EQ(fine.cols(), 3);
  EXPECT_EQ(fine.row(0), path.row(0));
  EXPECT_EQ(fine.row(fine.rows() - 1), path.row(3));
  int expected_rows = 1;
  for (int i = 1; i < path.rows(); ++i)
    expected_rows += segment_steps((path.row(i) - path.row(i - 1)).norm(), resolution);
  EXPECT_EQ(fine.rows(), expected_rows);
  for (Eigen::Index i = 1; i < fine.rows(); ++i)
    EXPECT_LE((fine.row(i) - fine.row(i - 1)).norm(), resolution + 1e-12) << i;
  // The original waypoints are all kept, and the length is unchanged.
  EXPECT_NEAR(path_length(fine), path_length(path), 1e-9);
  int found = 0;
  for (int i = 0; i < path.rows(); ++i)
    for (Eigen::Index k = 0; k < fine.rows(); ++k)
      if ((fine.row(k) - path.row(i)).norm() < 1e-12) { ++found; break; }
  EXPECT_EQ(found, 4);

  EXPECT_EQ(interpolate_path(path.topRows(1), resolution), path.topRows(1));
  EXPECT_THROW(interpolate_path(path, 0.0), std::invalid_argument);
}

TEST(Motion, CheckHelpers) {
  EXPECT_NO_THROW(check_positive(0.1, "x"));
  EXPECT_THROW(check_positive(0.0, "x"), std::invalid_argument);
  EXPECT_THROW(check_positive(INFINITY, "x"), std::invalid_argument);
  try {
    check_positive(-1, "resolution");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("resolution"), std::string::npos);
  }
  Path ok = Path::Zero(2, 6);
  EXPECT_NO_THROW(check_path_shape(ok, 6, "path"));
  EXPECT_THROW(check_path_shape(ok, 7, "path"), std::invalid_argument);
  EXPECT_THROW(check_path_shape(Path(0, 6), 6, "path"), std::invalid_argument);
  ok(1, 3) = std::nan("");
  EXPECT_THROW(check_path_shape(ok, 6, "path"), std::invalid_argument);
}

}  // namespace
}  // namespace simpnet
